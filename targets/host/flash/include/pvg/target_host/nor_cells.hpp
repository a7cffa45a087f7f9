// The cells of a NOR flash and its rules, shared by the simulated and the file-backed
// flash: sectors erase to the erased value, programming only clears bits, each cell is
// programmed at most once per erase, programs are whole program units.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "pvg/hal/flash.hpp"

namespace pvg::target_host {

class NorCells {
 public:
  // Empty string when the geometry is usable, else what is wrong with it.
  static std::string check_geometry(const hal::FlashGeometry& g);

  explicit NorCells(const hal::FlashGeometry& g);  // all erased; g must pass check_geometry

  const hal::FlashGeometry& geometry() const noexcept { return geometry_; }
  std::span<const std::uint8_t> bytes() const noexcept { return cells_; }

  // Refusals, checked before anything changes.
  hal::FlashStatus check_read(std::uint32_t address, std::size_t length) const noexcept;
  hal::FlashStatus check_erase(std::uint32_t sector) const noexcept;
  hal::FlashStatus check_program(std::uint32_t address, std::span<const std::uint8_t> data) const noexcept;

  void read(std::uint32_t address, std::span<std::uint8_t> out) const noexcept;
  // Erases the first `bytes` bytes of the sector (all of it unless a power cut interrupts).
  void erase(std::uint32_t sector, std::uint32_t bytes) noexcept;
  // Programs data[0, count) at address: each cell becomes cell AND data, and is marked programmed.
  void program(std::uint32_t address, std::span<const std::uint8_t> data, std::size_t count) noexcept;

  // Takes contents from storage; a cell that is not erased counts as programmed.
  void load(std::span<const std::uint8_t> contents) noexcept;
  // Flips bits without the NOR rules (bit rot, for tests).
  void flip_bits(std::uint32_t address, std::uint8_t mask) noexcept;

 private:
  hal::FlashGeometry geometry_;
  std::vector<std::uint8_t> cells_;
  std::vector<bool> programmed_;  // since the last erase
};

}  // namespace pvg::target_host
