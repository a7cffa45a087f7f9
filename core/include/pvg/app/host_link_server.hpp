// The app's end of the host link (pvg/can/host_link.hpp): host commands in, acks,
// telemetry, events and counters out.
//
//   accept()   decodes a host command, refusing a corrupt one and a repetition of the
//              last sequence number (both counted as host_command_rejected, never acked)
//   plan()     what a fresh command asks of the app in its present state (a pure
//              function: the app carries the action out)
//   answer()   the ack, after the command was acted on
// Every frame goes out with the next value of one running counter, in the order sent.
// A full counter dump goes out two frames per poll, so it never floods the transmit queue.
#pragma once

#include <cstdint>

#include "pvg/app/app_status.hpp"
#include "pvg/app/bus_port.hpp"
#include "pvg/app/counters.hpp"
#include "pvg/app/drive_bus.hpp"
#include "pvg/can/host_link.hpp"
#include "pvg/guide/mode.hpp"

namespace pvg::app {

// What a host command asks the app to do.
struct HostAction {
  enum class Kind : std::uint8_t {
    none,           // nothing (refused, or already so)
    set_mode,       // take `mode` at the next tick
    enable,         // clear the latched fault, bring the drives to Operation Enabled
    disable,        // drives to Switched On
    send_counter,   // one counter frame (`counter`) before the ack
    dump_counters,  // every counter, two frames per poll
  };
  Kind kind = Kind::none;
  can::HostResult result = can::HostResult::accepted;
  GuideMode mode = GuideMode::zero;
  std::uint8_t counter = 0;
};

// The app's state as a host command sees it.
struct HostView {
  AppState state = AppState::booting;
  bool cyclic_running = false;   // SYNC is running (the drives were configured)
  bool fault_recoverable = false;  // the latched fault may be cleared by enable
};

HostAction plan(const can::HostCommand& command, const HostView& app) noexcept;

// The status telemetry frame's content.
can::HostStatus host_status(const AppStatus& status, GuideMode mode, int guides, const DriveBus& bus, bool degraded,
                            bool error_passive) noexcept;

class HostLinkServer {
 public:
  HostLinkServer(BusPort& port, Counters& counters, can::BusProfile profile) noexcept
      : port_(&port), counters_(&counters), profile_(profile) {}

  enum class Accept : std::uint8_t { not_mine, refused, fresh };
  // A frame from the bus: `fresh` (and the command) for a new host command.
  Accept accept(const hal::CanFrame& f, can::HostCommand& command) noexcept;
  void answer(const can::HostCommand& command, can::HostResult result) noexcept;

  void send_counter(std::uint8_t kind) noexcept;
  void start_counter_dump() noexcept { dump_next_ = 0; }
  void continue_counter_dump() noexcept {  // once per poll
    if (dump_next_ < kCounterCount) send_counter_pair();
  }

  void send_status(const can::HostStatus& s) noexcept { port_->send(can::encode_host_status(profile_, tx_counter_++, s)); }
  void send_force(const can::HostForce& f) noexcept { port_->send(can::encode_host_force(profile_, tx_counter_++, f)); }
  void send_guide(const can::HostGuide& g) noexcept { port_->send(can::encode_host_guide(profile_, tx_counter_++, g)); }
  void send_tool_position(const can::HostToolPosition& m) noexcept {
    port_->send(can::encode_host_tool_position(profile_, tx_counter_++, m));
  }
  void send_tool_velocity(const can::HostToolVelocity& m) noexcept {
    port_->send(can::encode_host_tool_velocity(profile_, tx_counter_++, m));
  }
  void send_event(const can::HostEventMessage& e) noexcept {
    port_->send(can::encode_host_event(profile_, tx_counter_++, e));
  }

 private:
  void send_counter_pair() noexcept;

  BusPort* port_;
  Counters* counters_;
  can::BusProfile profile_;
  bool have_sequence_ = false;
  std::uint8_t last_sequence_ = 0;
  std::uint8_t tx_counter_ = 0;
  int dump_next_ = kCounterCount;
};

}  // namespace pvg::app
