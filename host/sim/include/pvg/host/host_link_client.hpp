// The PC end of the host link (pvg/can/host_link.hpp) on a SocketCAN interface: sends
// commands with fresh sequence numbers and matches the app's acks, and keeps the
// latest telemetry (status, F_res, each guide's phase and weight). Its own socket,
// filtered to the app's host-link frames, as a separate device on the bus would be.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "pvg/can/host_link.hpp"
#include "pvg/limits.hpp"
#include "pvg/target_host/socketcan.hpp"

namespace pvg::host {

struct HostTelemetry {
  std::optional<can::HostStatus> status;       // none until the first status frame
  std::array<double, 3> force_n{};             // F_res [N]
  std::array<double, config::kMaxGuides> phase{}, weight{};
  std::uint64_t status_frames = 0;
  std::uint64_t bad_frames = 0;                // host-link frames that fail the E2E check or format
  std::uint64_t task_complete_events = 0;
};

class HostLinkClient {
 public:
  // Returns "" or why the interface cannot be used.
  std::string open(const std::string& iface, can::BusProfile profile);

  // Reads every waiting frame (non-blocking).
  void poll();

  // Sends a command with the next sequence number; its ack arrives later (last_ack).
  // Returns false if the socket refused the frame.
  bool send(can::HostCommandKind kind, std::uint8_t argument);
  // The app's answer to the last command sent, once it has arrived.
  std::optional<can::HostResult> last_ack() const { return last_ack_; }

  const HostTelemetry& telemetry() const { return telemetry_; }
  int native_handle() const { return socket_.native_handle(); }

 private:
  void handle(const hal::CanFrame& f);

  target_host::SocketCanPort socket_;
  can::BusProfile profile_ = can::BusProfile::fd;
  std::uint8_t sequence_ = 0;
  std::optional<can::HostResult> last_ack_;
  HostTelemetry telemetry_;
};

}  // namespace pvg::host
