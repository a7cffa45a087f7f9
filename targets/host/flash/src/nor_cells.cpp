#include "pvg/target_host/nor_cells.hpp"

#include <algorithm>

namespace pvg::target_host {

std::string NorCells::check_geometry(const hal::FlashGeometry& g) {
  if (g.sector_size_bytes == 0 || g.sector_count == 0) return "flash geometry: no sectors";
  if (g.program_unit_bytes == 0 || g.sector_size_bytes % g.program_unit_bytes != 0) {
    return "flash geometry: the sector size must be a multiple of the program unit";
  }
  if (std::uint64_t{g.sector_size_bytes} * g.sector_count > 0xFFFFFFFFu) return "flash geometry: beyond 4 GiB";
  return {};
}

NorCells::NorCells(const hal::FlashGeometry& g)
    : geometry_(g), cells_(g.size_bytes(), g.erased_value), programmed_(g.size_bytes(), false) {}

hal::FlashStatus NorCells::check_read(std::uint32_t address, std::size_t length) const noexcept {
  if (address > cells_.size() || length > cells_.size() - address) return hal::FlashStatus::out_of_range;
  return hal::FlashStatus::ok;
}

hal::FlashStatus NorCells::check_erase(std::uint32_t sector) const noexcept {
  return sector < geometry_.sector_count ? hal::FlashStatus::ok : hal::FlashStatus::bad_sector;
}

hal::FlashStatus NorCells::check_program(std::uint32_t address, std::span<const std::uint8_t> data) const noexcept {
  if (const auto s = check_read(address, data.size()); s != hal::FlashStatus::ok) return s;
  const std::uint32_t unit = geometry_.program_unit_bytes;
  if (address % unit != 0 || data.size() % unit != 0) return hal::FlashStatus::misaligned;
  const auto first = programmed_.begin() + address;
  if (std::any_of(first, first + static_cast<std::ptrdiff_t>(data.size()), [](bool p) { return p; })) {
    return hal::FlashStatus::not_erased;
  }
  return hal::FlashStatus::ok;
}

void NorCells::read(std::uint32_t address, std::span<std::uint8_t> out) const noexcept {
  std::copy_n(cells_.begin() + address, out.size(), out.begin());
}

void NorCells::erase(std::uint32_t sector, std::uint32_t bytes) noexcept {
  const std::size_t begin = std::size_t{sector} * geometry_.sector_size_bytes;
  const std::size_t n = std::min<std::size_t>(bytes, geometry_.sector_size_bytes);
  std::fill_n(cells_.begin() + static_cast<std::ptrdiff_t>(begin), n, geometry_.erased_value);
  std::fill_n(programmed_.begin() + static_cast<std::ptrdiff_t>(begin), n, false);
}

void NorCells::program(std::uint32_t address, std::span<const std::uint8_t> data, std::size_t count) noexcept {
  for (std::size_t i = 0; i < count && i < data.size(); ++i) {
    cells_[address + i] &= data[i];
    programmed_[address + i] = true;
  }
}

void NorCells::load(std::span<const std::uint8_t> contents) noexcept {
  const std::size_t n = std::min(contents.size(), cells_.size());
  for (std::size_t i = 0; i < n; ++i) {
    cells_[i] = contents[i];
    programmed_[i] = contents[i] != geometry_.erased_value;
  }
}

void NorCells::flip_bits(std::uint32_t address, std::uint8_t mask) noexcept {
  if (address < cells_.size()) cells_[address] ^= mask;
}

}  // namespace pvg::target_host
