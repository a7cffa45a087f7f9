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
#include "pvg/keys/key_area.hpp"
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
  // With a MAC key, set mode, enable and disable go authenticated under the next
  // freshness value (request_freshness() first: freshness_known()). Returns false if the
  // socket refused the frame.
  bool send(can::HostCommandKind kind, std::uint8_t argument);

  // Authenticated commands (docs/can-protocol.md, "Authenticated commands"): the board's key.
  void set_mac_key(const keys::MacKey& key) { mac_key_ = key; }
  bool authenticated() const { return mac_key_.has_value(); }
  // Asks the app for its last accepted host-command freshness (read_freshness, plain).
  bool request_freshness();
  bool freshness_known() const { return next_freshness_.has_value(); }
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
  std::optional<keys::MacKey> mac_key_;
  std::optional<std::uint32_t> next_freshness_;  // from the app's 0x699 answer
};

}  // namespace pvg::host
