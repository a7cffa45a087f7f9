// A NOR flash in memory, for tests: the NOR rules of hal/flash.hpp enforced strictly,
// and power cuts injectable after any operation.
//
// A power cut is scheduled N operations ahead. With PowerCut::clean the Nth operation
// completes and the supply fails right after it. With PowerCut::torn the Nth operation
// is interrupted: a program leaves all but its last byte programmed, an erase leaves
// the second half of its sector as it was, a read returns nothing. Either way every
// later operation fails with power_lost until power_on() (the board restarting).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "pvg/hal/flash.hpp"
#include "pvg/target_host/nor_cells.hpp"

namespace pvg::target_host {

enum class PowerCut : std::uint8_t { clean, torn };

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

  NorCells cells_;
  std::vector<std::uint32_t> erase_counts_;
  std::vector<FlashOperation> log_;
  bool powered_ = true;
  std::uint64_t operations_ = 0;
  std::optional<std::uint64_t> cut_at_;  // value of operations_ at the last powered operation
  PowerCut cut_kind_ = PowerCut::clean;
};

}  // namespace pvg::target_host
