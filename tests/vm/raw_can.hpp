// Thin RAII over the kernel's raw CAN socket API for the programs that run inside the
// test VM. Deliberately not the project's SocketCAN backend: these programs check the
// kernel's own behaviour (and the harness), so they talk to it directly.
#pragma once

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

namespace pvg::vmtest {

// How long a receive that should succeed may wait [ms]: vcan delivers in the sender's
// system call, so this only bounds a hang; it is never what a test waits for.
inline constexpr int kReceiveTimeoutMs = 2000;

class RawSocket {
 public:
  RawSocket() = default;
  RawSocket(const RawSocket&) = delete;
  RawSocket& operator=(const RawSocket&) = delete;
  RawSocket(RawSocket&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }
  ~RawSocket() {
    if (fd_ >= 0) ::close(fd_);
  }

  // Opens a CAN_RAW socket bound to `iface` ("" binds to every CAN interface). Returns
  // an empty string or what failed, with errno's text.
  std::string open(const std::string& iface, int extra_type_flags = 0) {
    fd_ = ::socket(PF_CAN, SOCK_RAW | extra_type_flags, CAN_RAW);
    if (fd_ < 0) return "socket(PF_CAN, SOCK_RAW, CAN_RAW): " + std::string(std::strerror(errno));
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    if (!iface.empty()) {
      addr.can_ifindex = static_cast<int>(::if_nametoindex(iface.c_str()));
      if (addr.can_ifindex == 0) return "no interface " + iface + ": " + std::string(std::strerror(errno));
    }
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
      return "bind to " + iface + ": " + std::string(std::strerror(errno));
    }
    return {};
  }

  int fd() const noexcept { return fd_; }

  template <typename T>
  bool set(int option, const T& value) const noexcept {
    return ::setsockopt(fd_, SOL_CAN_RAW, option, &value, sizeof value) == 0;
  }
  bool set_filters(const can_filter* filters, std::size_t count) const noexcept {
    return ::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, filters,
                        static_cast<socklen_t>(count * sizeof(can_filter))) == 0;
  }

  // Writes one classic (can_frame) or FD (canfd_frame) frame; returns the bytes
  // written or -1 with errno set.
  ssize_t send(const can_frame& f) const noexcept { return ::write(fd_, &f, sizeof f); }
  ssize_t send(const canfd_frame& f) const noexcept { return ::write(fd_, &f, sizeof f); }

  // Waits up to timeout_ms for a frame; returns the bytes read (CAN_MTU or CANFD_MTU),
  // 0 on timeout, -1 on error. `flags` gets recvmsg's msg_flags, `ifindex` the
  // interface the frame came from.
  ssize_t receive(canfd_frame& out, int timeout_ms = kReceiveTimeoutMs, int* flags = nullptr,
                  int* ifindex = nullptr) const noexcept {
    pollfd p{fd_, POLLIN, 0};
    int ready = ::poll(&p, 1, timeout_ms);
    if (ready <= 0) return ready;
    sockaddr_can from{};
    iovec iov{&out, sizeof out};
    msghdr msg{};
    msg.msg_name = &from;
    msg.msg_namelen = sizeof from;
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    ssize_t n = ::recvmsg(fd_, &msg, 0);
    if (flags) *flags = msg.msg_flags;
    if (ifindex) *ifindex = from.can_ifindex;
    return n;
  }

 private:
  int fd_ = -1;
};

// Sets an interface administratively up or down (SIOCSIFFLAGS); empty string or why not.
inline std::string set_link_up(const std::string& iface, bool up) {
  int s = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (s < 0) s = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (s < 0) return "no socket for ioctl: " + std::string(std::strerror(errno));
  ifreq req{};
  std::strncpy(req.ifr_name, iface.c_str(), IFNAMSIZ - 1);
  std::string error;
  if (::ioctl(s, SIOCGIFFLAGS, &req) != 0) {
    error = "SIOCGIFFLAGS " + iface + ": " + std::strerror(errno);
  } else {
    req.ifr_flags = static_cast<short>(up ? (req.ifr_flags | IFF_UP) : (req.ifr_flags & ~IFF_UP));
    if (::ioctl(s, SIOCSIFFLAGS, &req) != 0) error = "SIOCSIFFLAGS " + iface + ": " + std::strerror(errno);
  }
  ::close(s);
  return error;
}

}  // namespace pvg::vmtest
