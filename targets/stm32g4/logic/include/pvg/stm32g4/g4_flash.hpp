// hal::Flash over bank 2 of the STM32G474's dual-bank flash (RM0440 chapter 5), where the
// A/B guide-image slots live: 128 pages of 2 KiB at 0x0804 0000 (DBANK = 1), programmed
// a double word (8 bytes, with 8 ECC bits) at a time. The firmware runs from bank 1, so
// erasing and programming bank 2 does not stall it (5.3.10, read-while-write between
// banks); only a read of bank 2 itself waits for the operation, so read() answers busy
// while one is pending instead.
//
// The register logic is here, over a `Bus` (the board's MMIO, or the host's register
// model in tests/stm32g4):
//   std::uint32_t reg(std::uint32_t address);  void set_reg(std::uint32_t address, std::uint32_t v);
//   std::uint32_t mem(std::uint32_t address);  void set_mem(std::uint32_t address, std::uint32_t v);
//   bool take_ecc_fault(std::uint32_t& address);  // a double ECC error was detected (the NMI saw it)
//
// ECC and power cuts. A double word cut off while programming holds a pattern its ECC
// bits do not match: reading it is a detected double error (ECCD, an NMI), not a bit
// pattern. The board's NMI handler clears the flag and records the address, and read()
// returns hardware_fault for a range that held one, so the slots see an unreadable slot
// (image::ImageSlots treats it as invalid and boots the other).
#pragma once

#include <cstdint>
#include <cstring>
#include <span>

#include "pvg/hal/flash.hpp"
#include "pvg/stm32g4/registers_flash.hpp"

namespace pvg::stm32g4 {

inline constexpr std::uint32_t kBank2Address = 0x0804'0000;
inline constexpr hal::FlashGeometry kBank2Geometry{2048, 128, 8, 0xFF};
// Register reads an erase or program may take (RM0440 datasheet: page erase ≤ 40 ms, a
// double word ≤ 90 µs; a register read is ~10 ns): a stuck controller is a fault.
inline constexpr std::uint32_t kMaxBusyReads = 20'000'000;

template <typename Bus>
class G4Flash final : public hal::Flash {
 public:
  explicit G4Flash(Bus& bus) noexcept : bus_(&bus) {}

  hal::FlashGeometry geometry() const noexcept override { return kBank2Geometry; }

  hal::FlashStatus read(std::uint32_t address, std::span<std::uint8_t> out) noexcept override {
    if (!in_range(address, out.size())) return hal::FlashStatus::out_of_range;
    if (op_ != Op::idle) return hal::FlashStatus::busy;
    for (std::size_t i = 0; i < out.size(); ++i) {
      const std::uint32_t a = kBank2Address + address + static_cast<std::uint32_t>(i);
      const std::uint32_t word = bus_->mem(a & ~3u);
      out[i] = static_cast<std::uint8_t>(word >> (8 * (a & 3u)));
    }
    std::uint32_t ecc_at = 0;
    if (bus_->take_ecc_fault(ecc_at)) return hal::FlashStatus::hardware_fault;
    return hal::FlashStatus::ok;
  }

  hal::FlashStatus erase_sector(std::uint32_t sector) noexcept override {
    if (const hal::FlashStatus s = start_erase(sector, 0); s != hal::FlashStatus::ok) return s;
    return finish();
  }

  hal::FlashStatus program(std::uint32_t address, std::span<const std::uint8_t> data) noexcept override {
    if (const hal::FlashStatus s = start_program(address, data, 0); s != hal::FlashStatus::ok) return s;
    return finish();
  }

  hal::FlashStatus start_erase(std::uint32_t sector, hal::Micros) noexcept override {
    if (op_ != Op::idle) return hal::FlashStatus::busy;
    if (sector >= kBank2Geometry.sector_count) return hal::FlashStatus::bad_sector;
    if (const hal::FlashStatus s = prepare(); s != hal::FlashStatus::ok) return s;
    // RM0440 5.3.7 page erase: PER, BKER for bank 2, the page number, then STRT.
    bus_->set_reg(flash::kCr, flash::kPer | flash::kBker | flash::pnb(sector));
    bus_->set_reg(flash::kCr, flash::kPer | flash::kBker | flash::pnb(sector) | flash::kStrt);
    op_ = Op::erase;
    return hal::FlashStatus::ok;
  }

  hal::FlashStatus start_program(std::uint32_t address, std::span<const std::uint8_t> data, hal::Micros) noexcept override {
    if (op_ != Op::idle) return hal::FlashStatus::busy;
    if (!in_range(address, data.size())) return hal::FlashStatus::out_of_range;
    if (address % 8 != 0 || data.size() % 8 != 0) return hal::FlashStatus::misaligned;
    if (data.empty()) return hal::FlashStatus::ok;
    if (const hal::FlashStatus s = prepare(); s != hal::FlashStatus::ok) return s;
    bus_->set_reg(flash::kCr, flash::kPg);
    data_ = data;
    next_ = address;
    written_ = 0;
    op_ = Op::program;
    write_double_word();
    return hal::FlashStatus::ok;
  }

  // busy while BSY is set; then the next double word of a program, or the result.
  hal::FlashStatus poll_operation(hal::Micros) noexcept override {
    if (op_ == Op::idle) return hal::FlashStatus::ok;
    const std::uint32_t sr = bus_->reg(flash::kSr);
    if ((sr & flash::kBsy) != 0) {
      if (++busy_reads_ > kMaxBusyReads) return end(hal::FlashStatus::hardware_fault);
      return hal::FlashStatus::busy;
    }
    busy_reads_ = 0;
    if ((sr & flash::kErrors) != 0) {
      bus_->set_reg(flash::kSr, sr & flash::kErrors);  // write 1 to clear
      return end((sr & flash::kProgerr) != 0 ? hal::FlashStatus::not_erased : hal::FlashStatus::hardware_fault);
    }
    if (op_ == Op::program && written_ < data_.size()) {
      write_double_word();
      return hal::FlashStatus::busy;
    }
    return end(hal::FlashStatus::ok);
  }

 private:
  enum class Op : std::uint8_t { idle, erase, program };

  static bool in_range(std::uint32_t address, std::size_t length) noexcept {
    return address <= kBank2Geometry.size_bytes() && length <= kBank2Geometry.size_bytes() - address;
  }

  // Unlocked, not busy, no stale error flags.
  hal::FlashStatus prepare() noexcept {
    if ((bus_->reg(flash::kCr) & flash::kLock) != 0) {
      bus_->set_reg(flash::kKeyr, flash::kKey1);
      bus_->set_reg(flash::kKeyr, flash::kKey2);
      if ((bus_->reg(flash::kCr) & flash::kLock) != 0) return hal::FlashStatus::hardware_fault;  // locked until reset
    }
    for (std::uint32_t i = 0; (bus_->reg(flash::kSr) & flash::kBsy) != 0; ++i) {
      if (i > kMaxBusyReads) return hal::FlashStatus::hardware_fault;
    }
    bus_->set_reg(flash::kSr, flash::kErrors | flash::kEop);
    return hal::FlashStatus::ok;
  }

  // RM0440 5.3.8: with PG set, the low word, then the high word, starts the double word.
  void write_double_word() noexcept {
    std::uint32_t w[2];
    std::memcpy(w, data_.data() + written_, 8);
    bus_->set_mem(kBank2Address + next_, w[0]);
    bus_->set_mem(kBank2Address + next_ + 4, w[1]);
    next_ += 8;
    written_ += 8;
  }

  hal::FlashStatus end(hal::FlashStatus s) noexcept {
    bus_->set_reg(flash::kCr, 0);  // PG/PER off; LOCK stays clear until reset
    op_ = Op::idle;
    data_ = {};
    return s;
  }

  hal::FlashStatus finish() noexcept {
    for (;;) {
      const hal::FlashStatus s = poll_operation(0);
      if (s != hal::FlashStatus::busy) return s;
    }
  }

  Bus* bus_;
  Op op_ = Op::idle;
  std::span<const std::uint8_t> data_{};
  std::uint32_t next_ = 0;
  std::size_t written_ = 0;
  std::uint32_t busy_reads_ = 0;
};

}  // namespace pvg::stm32g4
