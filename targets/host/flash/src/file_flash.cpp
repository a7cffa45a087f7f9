#include "pvg/target_host/file_flash.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

namespace pvg::target_host {

namespace {
bool write_all(int fd, const std::uint8_t* data, std::size_t length, off_t offset) {
  std::size_t done = 0;
  while (done < length) {
    const ssize_t n = ::pwrite(fd, data + done, length - done, offset + static_cast<off_t>(done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}
bool read_all(int fd, std::uint8_t* data, std::size_t length) {
  std::size_t done = 0;
  while (done < length) {
    const ssize_t n = ::pread(fd, data + done, length - done, static_cast<off_t>(done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}
}  // namespace

std::unique_ptr<FileFlash> FileFlash::open(const std::string& path, const hal::FlashGeometry& geometry,
                                           std::string& error) {
  if (std::string why = NorCells::check_geometry(geometry); !why.empty()) {
    error = path + ": " + why;
    return nullptr;
  }
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) {
    error = path + ": cannot open flash file: " + std::strerror(errno);
    return nullptr;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    error = path + ": cannot stat flash file: " + std::strerror(errno);
    ::close(fd);
    return nullptr;
  }
  const std::size_t size = geometry.size_bytes();
  std::unique_ptr<FileFlash> flash(new FileFlash(path, fd, geometry));
  if (st.st_size == 0) {  // new: erased
    const std::vector<std::uint8_t> erased(size, geometry.erased_value);
    if (!write_all(fd, erased.data(), size, 0) || ::fdatasync(fd) != 0) {
      error = path + ": cannot initialise flash file: " + std::strerror(errno);
      return nullptr;
    }
    return flash;
  }
  if (static_cast<std::uint64_t>(st.st_size) != size) {
    error = path + ": flash file holds " + std::to_string(st.st_size) + " bytes, the geometry needs " +
            std::to_string(size);
    return nullptr;
  }
  std::vector<std::uint8_t> contents(size);
  if (!read_all(fd, contents.data(), size)) {
    error = path + ": cannot read flash file: " + std::strerror(errno);
    return nullptr;
  }
  flash->cells_.load(contents);
  return flash;
}

FileFlash::FileFlash(std::string path, int fd, const hal::FlashGeometry& geometry)
    : path_(std::move(path)), fd_(fd), cells_(geometry) {}

FileFlash::~FileFlash() { ::close(fd_); }

hal::FlashStatus FileFlash::persist(std::uint32_t address, std::size_t length) noexcept {
  const std::uint8_t* data = cells_.bytes().data() + address;
  if (!write_all(fd_, data, length, static_cast<off_t>(address)) || ::fdatasync(fd_) != 0) {
    return hal::FlashStatus::hardware_fault;
  }
  return hal::FlashStatus::ok;
}

hal::FlashStatus FileFlash::read(std::uint32_t address, std::span<std::uint8_t> out) noexcept {
  const hal::FlashStatus s = cells_.check_read(address, out.size());
  if (s == hal::FlashStatus::ok) cells_.read(address, out);
  return s;
}

hal::FlashStatus FileFlash::erase_sector(std::uint32_t sector) noexcept {
  if (const auto s = cells_.check_erase(sector); s != hal::FlashStatus::ok) return s;
  const std::uint32_t size = cells_.geometry().sector_size_bytes;
  cells_.erase(sector, size);
  return persist(sector * size, size);
}

hal::FlashStatus FileFlash::program(std::uint32_t address, std::span<const std::uint8_t> data) noexcept {
  if (const auto s = cells_.check_program(address, data); s != hal::FlashStatus::ok) return s;
  cells_.program(address, data, data.size());
  return persist(address, data.size());
}

}  // namespace pvg::target_host
