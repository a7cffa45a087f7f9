// A NOR flash in memory, for tests: the NOR rules of hal/flash.hpp enforced strictly,
// and power cuts injectable after any operation.
//
// A power cut is scheduled N operations ahead. With PowerCut::clean the Nth operation
// completes and the supply fails right after it. With PowerCut::torn the Nth operation
// is interrupted: a program leaves all but its last byte programmed, an erase leaves
// the second half of its sector as it was, a read returns nothing. Either way every
// later operation fails with power_lost until power_on() (the board restarting).
//
// ECC mode (set_ecc(true)): as a part whose flash stores check bits per program unit (the
// STM32G4: 8 ECC bits per 8-byte double word). A torn program leaves the unit holding its
// last byte inconsistent with its check bits, a torn erase every unit of its sector; a read
// over such a unit returns hardware_fault (the part's detected double error) instead of
// the bits. A clean erase or program makes its units consistent again.
//
// Timing (the non-blocking form of hal/flash.hpp): with a NorTiming set, a started erase
// takes `sector_erase_us` and a program `program_unit_us` per program unit; until then
// poll_operation answers busy, the cells are unchanged, and read() and the blocking calls
// answer busy too (the bank is busy, as on a single-bank part). The operation takes effect
// when a poll finds it due, and counts then (so a scheduled power cut can tear it). The
// blocking calls take no time: they stand for boot and the slot commits, which wait anyway.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "pvg/hal/flash.hpp"
#include "pvg/target_host/nor_cells.hpp"

namespace pvg::target_host {

enum class PowerCut : std::uint8_t { clean, torn };

// How long a started operation takes [µs].
struct NorTiming {
  std::uint32_t sector_erase_us = 0;
  std::uint32_t program_unit_us = 0;
};
// Figures of the order an MCU's internal flash takes (chosen for the simulator, not any one
// datasheet's): 25 ms per 4 KiB sector erase, 90 µs per 8-byte program unit.
inline constexpr NorTiming kMcuFlashTiming{25'000, 90};

// One operation that ran with power, as the log records it.
struct FlashOperation {
  enum class Kind : std::uint8_t { read, erase, program } kind;
  std::uint32_t address;  // bytes; for an erase, the sector's first byte
  std::uint32_t length;   // bytes
};

class SimulatedNorFlash final : public hal::Flash {
 public:
  // Starts erased. Throws std::invalid_argument for an unusable geometry.
  explicit SimulatedNorFlash(const hal::FlashGeometry& geometry);

  hal::FlashGeometry geometry() const noexcept override { return cells_.geometry(); }
  hal::FlashStatus read(std::uint32_t address, std::span<std::uint8_t> out) noexcept override;
  hal::FlashStatus erase_sector(std::uint32_t sector) noexcept override;
  hal::FlashStatus program(std::uint32_t address, std::span<const std::uint8_t> data) noexcept override;
  hal::FlashStatus start_erase(std::uint32_t sector, hal::Micros now_us) noexcept override;
  hal::FlashStatus start_program(std::uint32_t address, std::span<const std::uint8_t> data,
                                 hal::Micros now_us) noexcept override;
  hal::FlashStatus poll_operation(hal::Micros now_us) noexcept override;

  void set_timing(const NorTiming& timing) noexcept { timing_ = timing; }
  void set_ecc(bool on) { ecc_bad_.assign(on ? cells_.geometry().size_bytes() / cells_.geometry().program_unit_bytes : 0, false); }
  bool ecc() const noexcept { return !ecc_bad_.empty(); }
  const NorTiming& timing() const noexcept { return timing_; }
  bool operation_pending() const noexcept { return pending_.has_value(); }

  // The `operations`-th operation from now (1 = the next) is the last one with power.
  void cut_power_after(std::uint64_t operations, PowerCut kind);
  // The board restarts: power returns, no cut is pending, the contents stay as they are.
  void power_on() noexcept;
  bool powered() const noexcept { return powered_; }

  // Operations that ran with power since construction (refused ones included).
  std::uint64_t operation_count() const noexcept { return operations_; }
  std::uint32_t erase_count(std::uint32_t sector) const noexcept;
  // Every operation that ran with power, in order (log()[k] is operation k + 1).
  const std::vector<FlashOperation>& log() const noexcept { return log_; }
  std::span<const std::uint8_t> contents() const noexcept { return cells_.bytes(); }
  // Flips bits in place, outside the NOR rules (bit rot, for tests).
  void flip_bits(std::uint32_t address, std::uint8_t mask) noexcept { cells_.flip_bits(address, mask); }

 private:
  // Counts and logs the operation; true when it is the one the scheduled cut interrupts or ends.
  bool count_and_check_cut(FlashOperation op) noexcept;
  hal::FlashStatus erase_now(std::uint32_t sector) noexcept;
  hal::FlashStatus program_now(std::uint32_t address, std::span<const std::uint8_t> data) noexcept;
  // ECC mode: mark the program units of [address, address + length) bad or good.
  void mark_units(std::uint32_t address, std::uint32_t length, bool bad) noexcept;

  struct Pending {
    FlashOperation::Kind kind;
    std::uint32_t sector_or_address;
    std::span<const std::uint8_t> data;  // program: the caller's bytes
    hal::Micros done_us;
  };
  NorTiming timing_{};
  std::optional<Pending> pending_;

  NorCells cells_;
  std::vector<std::uint32_t> erase_counts_;
  std::vector<bool> ecc_bad_;  // per program unit; empty: ECC mode off
  std::vector<FlashOperation> log_;
  bool powered_ = true;
  std::uint64_t operations_ = 0;
  std::optional<std::uint64_t> cut_at_;  // value of operations_ at the last powered operation
  PowerCut cut_kind_ = PowerCut::clean;
};

}  // namespace pvg::target_host
