// The image flash of the MPS2 boards: a memory region (the linker's .pvg_image_flash,
// in code memory) behind the HAL flash interface with NOR rules: erase sets a sector to
// 0xFF, program only writes cells that read erased and refuses the rest (not_erased),
// as an STM32F4 refuses to program a non-erased flash word. On QEMU the code memory is
// RAM, so programming is a store; a real part's flash controller goes behind the same
// three calls.
#pragma once

#include <cstdint>
#include <span>

#include "pvg/hal/flash.hpp"

namespace pvg::cortexm {

class MemoryFlash final : public hal::Flash {
 public:
  // `region` must hold geometry.size_bytes() bytes.
  MemoryFlash(std::span<std::uint8_t> region, const hal::FlashGeometry& geometry) noexcept
      : region_(region), geometry_(geometry) {}

  hal::FlashGeometry geometry() const noexcept override { return geometry_; }
  hal::FlashStatus read(std::uint32_t address, std::span<std::uint8_t> out) noexcept override;
  hal::FlashStatus erase_sector(std::uint32_t sector) noexcept override;
  hal::FlashStatus program(std::uint32_t address, std::span<const std::uint8_t> data) noexcept override;

  // True when the region is large enough for the geometry (checked by the board at start).
  bool fits() const noexcept { return region_.size() >= geometry_.size_bytes(); }
  std::uint32_t erases() const noexcept { return erases_; }
  std::uint32_t programmed_bytes() const noexcept { return programmed_; }

 private:
  bool in_range(std::uint32_t address, std::size_t length) const noexcept;

  std::span<std::uint8_t> region_;
  hal::FlashGeometry geometry_;
  std::uint32_t erases_ = 0;
  std::uint32_t programmed_ = 0;
};

// The board's image-flash region and its geometry (8 KiB sectors; the linker script
// sizes the region, images/common places the packed image in slot 0 at build time).
inline constexpr hal::FlashGeometry kImageFlashGeometry{8 * 1024, 16, 4, 0xFF};
std::span<std::uint8_t> image_flash_region() noexcept;

}  // namespace pvg::cortexm
