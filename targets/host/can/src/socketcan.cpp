#include "pvg/target_host/socketcan.hpp"

#include <fcntl.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

namespace pvg::target_host {

bool to_linux(const hal::CanFrame& in, canfd_frame& out, std::size_t& bytes) noexcept {
  if (!hal::is_valid(in)) return false;
  std::memset(&out, 0, sizeof out);
  out.can_id = in.extended ? ((in.id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (in.id & CAN_SFF_MASK);
  out.len = in.length;
  if (in.fd) {
    out.flags = static_cast<__u8>(CANFD_FDF | (in.bit_rate_switch ? CANFD_BRS : 0));
    bytes = CANFD_MTU;
  } else {
    bytes = CAN_MTU;
  }
  std::memcpy(out.data, in.data.data(), in.length);
  return true;
}

LinuxFrameKind from_linux(const canfd_frame& in, std::size_t bytes, hal::CanFrame& out) noexcept {
  if (bytes != CAN_MTU && bytes != CANFD_MTU) return LinuxFrameKind::invalid;
  if (in.can_id & CAN_ERR_FLAG) return LinuxFrameKind::error;
  if (in.can_id & CAN_RTR_FLAG) return LinuxFrameKind::remote;
  hal::CanFrame f;
  f.extended = (in.can_id & CAN_EFF_FLAG) != 0;
  f.id = f.extended ? (in.can_id & CAN_EFF_MASK) : (in.can_id & CAN_SFF_MASK);
  f.fd = bytes == CANFD_MTU;
  f.bit_rate_switch = f.fd && (in.flags & CANFD_BRS) != 0;
  f.length = in.len;
  if (!hal::is_valid(f)) return LinuxFrameKind::invalid;
  std::memcpy(f.data.data(), in.data, f.length);
  out = f;
  return LinuxFrameKind::data;
}

hal::ErrorState next_error_state(hal::ErrorState now, const canfd_frame& e) noexcept {
  if (!(e.can_id & CAN_ERR_FLAG)) return now;
  if (e.can_id & CAN_ERR_BUSOFF) return hal::ErrorState::bus_off;
  if (e.can_id & CAN_ERR_RESTARTED) return hal::ErrorState::error_active;
  if (e.can_id & CAN_ERR_CRTL) {
    const __u8 c = e.data[1];
    if (c & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) return hal::ErrorState::error_passive;
    if (c & CAN_ERR_CRTL_ACTIVE) return hal::ErrorState::error_active;
  }
  return now;
}

hal::CanErrorCounters next_error_counters(hal::CanErrorCounters now, const canfd_frame& e) noexcept {
  if (!(e.can_id & CAN_ERR_FLAG)) return now;
  if (e.can_id & CAN_ERR_CNT) {
    now.known = true;
    now.transmit_errors = e.data[6];
    now.receive_errors = e.data[7];
  }
  if ((e.can_id & CAN_ERR_CRTL) && (e.data[1] & CAN_ERR_CRTL_RX_OVERFLOW)) ++now.rx_lost;
  return now;
}

SocketCanPort::SocketCanPort(SocketCanPort&& o) noexcept { *this = std::move(o); }

SocketCanPort& SocketCanPort::operator=(SocketCanPort&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(o.fd_, -1);
    errno_ = o.errno_;
    fd_enabled_ = o.fd_enabled_;
    state_ = o.state_;
    counters_ = o.counters_;
    error_frames_ = o.error_frames_;
    dropped_ = o.dropped_;
  }
  return *this;
}

SocketCanPort::~SocketCanPort() {
  if (fd_ >= 0) ::close(fd_);
}

std::string SocketCanPort::open(const std::string& interface, bool enable_fd) {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  const auto fail = [&](const std::string& what) {
    errno_ = errno;
    const std::string msg = "SocketCAN " + interface + ": " + what + ": " + std::strerror(errno_);
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    return msg;
  };
  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd_ < 0) return fail(errno == EAFNOSUPPORT ? "the kernel has no CAN sockets (AF_CAN)" : "socket");
  if (interface.size() >= IFNAMSIZ) {
    errno = ENAMETOOLONG;
    return fail("interface name");
  }
  const unsigned index = ::if_nametoindex(interface.c_str());
  if (index == 0) return fail("no such interface");
  if (enable_fd) {
    const int on = 1;
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) != 0) return fail("CAN FD not supported");
  }
  const can_err_mask_t errors = CAN_ERR_MASK;
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &errors, sizeof errors) != 0) return fail("error filter");
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(index);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) return fail("bind");
  fd_enabled_ = enable_fd;
  errno_ = 0;
  state_ = hal::ErrorState::error_active;
  return {};
}

std::string SocketCanPort::set_receive_filters(std::span<const can_filter> filters) {
  if (fd_ < 0) return "SocketCAN: receive filters on a closed socket";
  const auto bytes = static_cast<socklen_t>(filters.size() * sizeof(can_filter));
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(), bytes) != 0) {
    errno_ = errno;
    return std::string("SocketCAN: receive filters: ") + std::strerror(errno_);
  }
  return {};
}

hal::SendResult SocketCanPort::send(const hal::CanFrame& frame) noexcept {
  canfd_frame out;
  std::size_t bytes = 0;
  if (!to_linux(frame, out, bytes)) return hal::SendResult::invalid_frame;
  if (frame.fd && !fd_enabled_) return hal::SendResult::fd_not_enabled;
  if (fd_ < 0) return hal::SendResult::io_error;
  if (state_ == hal::ErrorState::bus_off) return hal::SendResult::bus_off;
  const ssize_t n = ::write(fd_, &out, bytes);
  if (n == static_cast<ssize_t>(bytes)) return hal::SendResult::ok;
  if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS)) return hal::SendResult::queue_full;
  return hal::SendResult::io_error;
}

bool SocketCanPort::receive(hal::CanFrame& frame) noexcept {
  if (fd_ < 0) return false;
  while (true) {
    canfd_frame in;
    const ssize_t n = ::read(fd_, &in, sizeof in);
    if (n < 0) return false;  // EAGAIN: nothing waiting (or a read error: nothing usable)
    switch (from_linux(in, static_cast<std::size_t>(n), frame)) {
      case LinuxFrameKind::data: return true;
      case LinuxFrameKind::error:
        ++error_frames_;
        state_ = next_error_state(state_, in);
        counters_ = next_error_counters(counters_, in);
        break;
      case LinuxFrameKind::remote:
      case LinuxFrameKind::invalid: ++dropped_; break;
    }
  }
}

}  // namespace pvg::target_host
