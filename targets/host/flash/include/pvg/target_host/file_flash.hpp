// A flash region kept in a file, so the host target's image slots survive restarts.
// Same NOR rules as the simulated flash; every erase and program is written through to
// the file and flushed (fdatasync) before it returns. After reopening, a cell holding
// the erased value counts as erased (a file cannot tell it from one programmed to 0xFF).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "pvg/hal/flash.hpp"
#include "pvg/target_host/nor_cells.hpp"

namespace pvg::target_host {

class FileFlash final : public hal::Flash {
 public:
  // Opens `path`, creating it erased if missing. Returns null and fills `error` (naming the
  // file) when it cannot be opened or created, or an existing file's size differs from the
  // geometry's.
  static std::unique_ptr<FileFlash> open(const std::string& path, const hal::FlashGeometry& geometry,
                                         std::string& error);
  ~FileFlash();
  FileFlash(const FileFlash&) = delete;
  FileFlash& operator=(const FileFlash&) = delete;

  hal::FlashGeometry geometry() const noexcept override { return cells_.geometry(); }
  hal::FlashStatus read(std::uint32_t address, std::span<std::uint8_t> out) noexcept override;
  hal::FlashStatus erase_sector(std::uint32_t sector) noexcept override;
  hal::FlashStatus program(std::uint32_t address, std::span<const std::uint8_t> data) noexcept override;

  const std::string& path() const noexcept { return path_; }

 private:
  FileFlash(std::string path, int fd, const hal::FlashGeometry& geometry);
  hal::FlashStatus persist(std::uint32_t address, std::size_t length) noexcept;

  std::string path_;
  int fd_;
  NorCells cells_;
};

}  // namespace pvg::target_host
