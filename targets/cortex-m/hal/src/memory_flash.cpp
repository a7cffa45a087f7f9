#include "pvg/cortexm/memory_flash.hpp"

#include <cstring>

extern "C" std::uint8_t __pvg_image_flash_start[];
extern "C" std::uint8_t __pvg_image_flash_end[];

namespace pvg::cortexm {

std::span<std::uint8_t> image_flash_region() noexcept {
  return {__pvg_image_flash_start, static_cast<std::size_t>(__pvg_image_flash_end - __pvg_image_flash_start)};
}

bool MemoryFlash::in_range(std::uint32_t address, std::size_t length) const noexcept {
  const std::uint32_t size = geometry_.size_bytes();
  return fits() && address <= size && length <= size - address;
}

hal::FlashStatus MemoryFlash::read(std::uint32_t address, std::span<std::uint8_t> out) noexcept {
  if (!in_range(address, out.size())) return hal::FlashStatus::out_of_range;
  if (!out.empty()) std::memcpy(out.data(), region_.data() + address, out.size());
  return hal::FlashStatus::ok;
}

hal::FlashStatus MemoryFlash::erase_sector(std::uint32_t sector) noexcept {
  if (sector >= geometry_.sector_count) return hal::FlashStatus::bad_sector;
  if (!fits()) return hal::FlashStatus::out_of_range;
  std::memset(region_.data() + std::size_t{sector} * geometry_.sector_size_bytes, geometry_.erased_value,
              geometry_.sector_size_bytes);
  ++erases_;
  return hal::FlashStatus::ok;
}

hal::FlashStatus MemoryFlash::program(std::uint32_t address, std::span<const std::uint8_t> data) noexcept {
  if (!in_range(address, data.size())) return hal::FlashStatus::out_of_range;
  const std::uint32_t unit = geometry_.program_unit_bytes;
  if (address % unit != 0 || data.size() % unit != 0) return hal::FlashStatus::misaligned;
  std::uint8_t* cells = region_.data() + address;
  for (std::size_t i = 0; i < data.size(); ++i) {
    if (cells[i] != geometry_.erased_value) return hal::FlashStatus::not_erased;  // nothing written
  }
  std::memcpy(cells, data.data(), data.size());
  programmed_ += static_cast<std::uint32_t>(data.size());
  return hal::FlashStatus::ok;
}

}  // namespace pvg::cortexm
