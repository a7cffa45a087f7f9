// The SocketCAN backend of hal::Can: a raw CAN socket on a Linux interface
// (can0, vcan0, ...), non-blocking, CAN FD when asked, with the controller's error
// frames turned into the error state. The frame conversions are free functions so
// they can be tested where the kernel has no CAN support.
#pragma once

#include <linux/can.h>

#include <cstddef>
#include <span>
#include <string>

#include "pvg/hal/can.hpp"

namespace pvg::target_host {

// hal frame → kernel frame; `bytes` is how much to write (CAN_MTU or CANFD_MTU).
// False for a frame hal::is_valid refuses.
bool to_linux(const hal::CanFrame& in, canfd_frame& out, std::size_t& bytes) noexcept;

enum class LinuxFrameKind : unsigned char {
  data,         // a data frame, converted
  error,        // an error frame (CAN_ERR_FLAG): feed it to next_error_state
  remote,       // a remote (RTR) frame: the protocol uses none
  invalid,      // wrong size or length for its kind
};

// A receive filter passing standard data frames with exactly this identifier (not
// extended, not remote): what a node's acceptance filter for one message is.
constexpr can_filter exact_standard_id(canid_t id) noexcept {
  return {id, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG};
}

// Kernel frame (as read: `bytes` is CAN_MTU or CANFD_MTU) → hal frame.
LinuxFrameKind from_linux(const canfd_frame& in, std::size_t bytes, hal::CanFrame& out) noexcept;

// The controller state after an error frame (linux/can/error.h): bus-off, error-passive
// on either counter, back to error-active on CAN_ERR_CRTL_ACTIVE or a restart.
hal::ErrorState next_error_state(hal::ErrorState now, const canfd_frame& error_frame) noexcept;
// The controller's counters after an error frame: TEC and REC where the driver reports
// them (CAN_ERR_CNT, data[6] and data[7]), a lost frame on CAN_ERR_CRTL_RX_OVERFLOW.
hal::CanErrorCounters next_error_counters(hal::CanErrorCounters now, const canfd_frame& error_frame) noexcept;

class SocketCanPort final : public hal::Can {
 public:
  SocketCanPort() = default;
  SocketCanPort(SocketCanPort&& other) noexcept;
  SocketCanPort& operator=(SocketCanPort&& other) noexcept;
  SocketCanPort(const SocketCanPort&) = delete;
  SocketCanPort& operator=(const SocketCanPort&) = delete;
  ~SocketCanPort();

  // Opens a raw socket bound to `interface`. Returns an empty string, or what failed;
  // errno_value() then tells the cause (EAFNOSUPPORT: the kernel has no CAN sockets).
  std::string open(const std::string& interface, bool enable_fd);
  bool is_open() const { return fd_ >= 0; }
  int errno_value() const { return errno_; }
  bool fd_enabled() const { return fd_enabled_; }
  // Receive only data frames matching one of these filters (CAN_RAW_FILTER: a frame
  // passes when (id & mask) == (filter id & mask)), as a CAN node's acceptance filters
  // would; error frames still arrive. Returns an empty string, or what failed.
  std::string set_receive_filters(std::span<const can_filter> filters);
  // The socket, for a program's own poll()/select() loop (-1 when closed).
  int native_handle() const { return fd_; }

  hal::SendResult send(const hal::CanFrame& frame) noexcept override;
  bool receive(hal::CanFrame& frame) noexcept override;
  hal::ErrorState error_state() noexcept override { return state_; }
  hal::CanErrorCounters error_counters() noexcept override { return counters_; }

  std::uint64_t error_frames() const { return error_frames_; }
  std::uint64_t dropped_frames() const { return dropped_; }  // remote or malformed frames read

 private:
  int fd_ = -1;
  int errno_ = 0;
  bool fd_enabled_ = false;
  hal::ErrorState state_ = hal::ErrorState::error_active;
  hal::CanErrorCounters counters_{};
  std::uint64_t error_frames_ = 0;
  std::uint64_t dropped_ = 0;
};

}  // namespace pvg::target_host
