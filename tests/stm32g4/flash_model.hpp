// A register-level MODEL of the STM32G474's flash interface for bank 2 (RM0440 chapter 5),
// to run the G4Flash driver's logic on the host. Not the hardware. It follows the
// manual's rules the driver relies on:
//   - FLASH_CR is locked after reset; KEY1 then KEY2 in FLASH_KEYR unlock it, a wrong key
//     locks it until reset;
//   - page erase: PER + BKER + PNB, then STRT; programming: PG, then the double word's low
//     and high words; BSY while an operation runs (for `busy_reads` reads of FLASH_SR);
//   - programming a double word that is not erased sets PROGERR and changes nothing;
//     a write to flash without PG sets PGSERR; an erase without BKER (bank 1, where the
//     firmware runs) is counted as a violation;
//   - ECC: every double word has its check bits; a power cut during a program or erase
//     leaves the double words it touched inconsistent, and reading one is a detected
//     double error (ECCD), reported through take_ecc_fault() as the board's NMI handler does.
// Not modelled: timing in µs, option bytes and DBANK itself, bank 1, fast programming,
// read protection, single-bit (corrected) errors, the data/instruction caches.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "pvg/stm32g4/g4_flash.hpp"

namespace pvg::stm32g4::test {

class FlashModel {
 public:
  static constexpr std::uint32_t kBytes = kBank2Geometry.size_bytes();

  FlashModel() : mem_(kBytes, 0xFF), ecc_bad_(kBytes / 8, false) {}

  // --- the Bus the driver uses
  std::uint32_t reg(std::uint32_t address) {
    if (address == flash::kCr) return cr_;
    if (address == flash::kSr) {
      if (busy_ > 0 && --busy_ == 0) complete();
      return sr_ | (busy_ > 0 ? flash::kBsy : 0u);
    }
    return 0;
  }
  void set_reg(std::uint32_t address, std::uint32_t v) {
    if (address == flash::kKeyr) {
      if (hard_locked_) return;
      if (key_step_ == 0 && v == flash::kKey1) {
        key_step_ = 1;
      } else if (key_step_ == 1 && v == flash::kKey2) {
        cr_ &= ~flash::kLock;
        key_step_ = 0;
      } else {
        hard_locked_ = true;
      }
      return;
    }
    if (address == flash::kSr) {
      sr_ &= ~(v & (flash::kErrors | flash::kEop));
      return;
    }
    if (address != flash::kCr || (cr_ & flash::kLock) != 0 || powered_off_) return;
    cr_ = v & ~flash::kStrt;
    if ((v & flash::kStrt) != 0 && (v & flash::kPer) != 0) {
      if ((v & flash::kBker) == 0) ++bank1_erases;
      start({Pending::erase, ((v >> 3) & 0x7Fu) * kBank2Geometry.sector_size_bytes, {}});
    }
  }
  std::uint32_t mem(std::uint32_t address) {
    const std::uint32_t at = address - kBank2Address;
    if (ecc_bad_.at(at / 8)) ecc_fault_ = true;
    return mem_[at] | (mem_[at + 1] << 8) | (mem_[at + 2] << 16) | (std::uint32_t{mem_[at + 3]} << 24);
  }
  void set_mem(std::uint32_t address, std::uint32_t v) {
    if (powered_off_) return;
    const std::uint32_t at = address - kBank2Address;
    if ((cr_ & flash::kPg) == 0) {
      sr_ |= flash::kPgserr;
      return;
    }
    if (at % 8 == 0) {
      low_ = v;
      low_at_ = at;
      have_low_ = true;
      return;
    }
    if (!have_low_ || at != low_at_ + 4) {
      sr_ |= flash::kPgserr;
      have_low_ = false;
      return;
    }
    have_low_ = false;
    for (std::uint32_t i = 0; i < 8; ++i) {
      if (mem_[low_at_ + i] != 0xFF) {
        sr_ |= flash::kProgerr;
        return;
      }
    }
    start({Pending::program, low_at_, {low_, v}});
  }
  bool take_ecc_fault(std::uint32_t& address) {
    address = 0;
    const bool f = ecc_fault_;
    ecc_fault_ = false;
    return f;
  }

  // --- the test's side
  // The supply fails at operation `operations` (counted from the model's start): a clean
  // cut after it completed, or a torn one during it.
  void cut_power_after(std::uint64_t operations, bool torn = true) {
    cut_after_ = operations;
    torn_ = torn;
  }
  // The supply is back: a reset (locks the flash again), the memory as the cut left it.
  void power_on() {
    powered_off_ = false;
    cut_after_ = 0;
    busy_ = 0;
    cr_ = flash::kLock;
    sr_ = 0;
    key_step_ = 0;
    hard_locked_ = false;
  }
  std::uint64_t operations() const { return operations_; }
  bool ecc_bad_at(std::uint32_t offset) const { return ecc_bad_.at(offset / 8); }

  std::uint32_t busy_reads = 3;
  int bank1_erases = 0;

 private:
  struct Pending {
    enum Kind { none, erase, program } kind = none;
    std::uint32_t at = 0;
    std::array<std::uint32_t, 2> words{};
  };
  void start(const Pending& p) {
    pending_ = p;
    busy_ = busy_reads;
    if (busy_ == 0) complete();
  }
  void complete() {
    ++operations_;
    const bool off = cut_after_ != 0 && operations_ == cut_after_;
    const bool cut = off && torn_;
    if (pending_.kind == Pending::erase) {
      for (std::uint32_t i = 0; i < kBank2Geometry.sector_size_bytes; ++i) mem_[pending_.at + i] = cut && i % 3 ? 0x00 : 0xFF;
      for (std::uint32_t d = 0; d < kBank2Geometry.sector_size_bytes / 8; ++d) ecc_bad_[pending_.at / 8 + d] = cut;
    } else if (pending_.kind == Pending::program) {
      for (std::uint32_t i = 0; i < 8; ++i) {
        const std::uint32_t w = pending_.words[i / 4];
        mem_[pending_.at + i] = static_cast<std::uint8_t>(cut && i >= 4 ? 0xFF : w >> (8 * (i % 4)));
      }
      ecc_bad_[pending_.at / 8] = cut;
    }
    pending_ = {};
    if (off) {
      powered_off_ = true;  // nothing more happens until power_on()
      sr_ |= flash::kOperr;
    } else {
      sr_ |= flash::kEop;
    }
  }

  std::vector<std::uint8_t> mem_;
  std::vector<bool> ecc_bad_;
  std::uint32_t cr_ = flash::kLock, sr_ = 0, busy_ = 0;
  int key_step_ = 0;
  bool hard_locked_ = false, powered_off_ = false, ecc_fault_ = false, have_low_ = false, torn_ = true;
  std::uint32_t low_ = 0, low_at_ = 0;
  Pending pending_{};
  std::uint64_t operations_ = 0, cut_after_ = 0;
};

}  // namespace pvg::stm32g4::test
