// The app's fault counters, as numbered on the host link (docs/can-protocol.md lists the
// same values), with its states and fault causes (pvg/app_state.hpp), and the one set of
// counters the app's parts share.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "pvg/app/torque_output.hpp"
#include "pvg/app_state.hpp"
#include "pvg/safety/faults.hpp"

namespace pvg::app {

enum class Counter : std::uint8_t {
  feedback_missing = 0,     // cycles with at least one drive's feedback missing at the deadline
  feedback_late,            // valid feedback that arrived after its cycle was closed
  e2e_crc_error,            // protected frame whose CRC did not match (corrupt, masquerade, misaddressed)
  e2e_repeated,             // protected frame with a counter already received
  e2e_wrong_sequence,       // protected frame with a counter of another cycle
  wrong_format,             // known identifier, wrong length or frame format
  unknown_frame,            // identifier the protocol does not define
  hold_ticks,               // cycles on which the last command was held
  ramp_ticks,               // cycles after the hold, until the latch: guide force ramping down or zero
  fault_latched,            // faults latched
  bus_off,                  // entries into bus-off
  error_passive,            // entries into error-passive
  emergency,                // EMCY messages with a non-zero code
  heartbeat_lost,           // heartbeat consumer timeouts
  non_finite,               // ticks where the engine saw or made a NaN/inf and zeroed the force
  force_capped,             // ticks where |F_res| was capped
  torque_rate_limited,      // ticks where a torque step was clipped to the rate limit
  torque_saturated,         // ticks where a joint torque was clipped to its limit
  overrun,                  // cycles processed late or skipped (app not polled in time)
  tx_failed,                // frames the port refused (queue full, bus-off)
  host_command_rejected,    // host commands refused (bad CRC, repeated, unknown, wrong state)
  sdo_abort,                // SDO aborts received
  sdo_timeout,              // SDO requests unanswered
  mode_changes,             // guide mode changes applied
  task_complete,            // "task complete" events sent
  drive_fault,              // drive fault states seen
  joint_limit_ticks,        // joint-ticks inside a position limit's band or past it (joint_envelope.hpp)
  duplicate_feedback,       // a drive's feedback for a cycle received twice with different values
  foreign_frame,            // frames on identifiers only the app sends
  command_unauthenticated,  // with a MAC key: a command that needs a MAC came without one (command_auth.hpp)
  command_replayed,         // with a MAC key: a copy of the last accepted command
  command_stale,            // with a MAC key: a correct MAC on an old freshness value, or another boot's
  command_bad_mac,          // with a MAC key: a MAC that is not the key's
  rx_lost,                  // received frames the controller or its port dropped (FIFO or queue full)
  tec_peak,                 // not a count: the highest transmit error counter (TEC) read, 0..255
  rec_peak,                 // not a count: the highest receive error counter (REC) read, 0..128
  count_                    // number of counters (not a counter)
};

inline constexpr int kCounterCount = static_cast<int>(Counter::count_);

constexpr const char* to_string(Counter c) noexcept {
  switch (c) {
    case Counter::feedback_missing: return "feedback_missing";
    case Counter::feedback_late: return "feedback_late";
    case Counter::e2e_crc_error: return "e2e_crc_error";
    case Counter::e2e_repeated: return "e2e_repeated";
    case Counter::e2e_wrong_sequence: return "e2e_wrong_sequence";
    case Counter::wrong_format: return "wrong_format";
    case Counter::unknown_frame: return "unknown_frame";
    case Counter::hold_ticks: return "hold_ticks";
    case Counter::ramp_ticks: return "ramp_ticks";
    case Counter::fault_latched: return "fault_latched";
    case Counter::bus_off: return "bus_off";
    case Counter::error_passive: return "error_passive";
    case Counter::emergency: return "emergency";
    case Counter::heartbeat_lost: return "heartbeat_lost";
    case Counter::non_finite: return "non_finite";
    case Counter::force_capped: return "force_capped";
    case Counter::torque_rate_limited: return "torque_rate_limited";
    case Counter::torque_saturated: return "torque_saturated";
    case Counter::overrun: return "overrun";
    case Counter::tx_failed: return "tx_failed";
    case Counter::host_command_rejected: return "host_command_rejected";
    case Counter::sdo_abort: return "sdo_abort";
    case Counter::sdo_timeout: return "sdo_timeout";
    case Counter::mode_changes: return "mode_changes";
    case Counter::task_complete: return "task_complete";
    case Counter::drive_fault: return "drive_fault";
    case Counter::joint_limit_ticks: return "joint_limit_ticks";
    case Counter::duplicate_feedback: return "duplicate_feedback";
    case Counter::foreign_frame: return "foreign_frame";
    case Counter::command_unauthenticated: return "command_unauthenticated";
    case Counter::command_replayed: return "command_replayed";
    case Counter::command_stale: return "command_stale";
    case Counter::command_bad_mac: return "command_bad_mac";
    case Counter::rx_lost: return "rx_lost";
    case Counter::tec_peak: return "tec_peak";
    case Counter::rec_peak: return "rec_peak";
    case Counter::count_: break;
  }
  return "?";
}

// Every counter, counted by whichever part of the app sees the event; read by the host
// link (on request) and by tests and tools. Counts wrap at 2³².
class Counters {
 public:
  void count(Counter c) noexcept { ++values_[static_cast<std::size_t>(c)]; }
  void add(Counter c, std::uint32_t n) noexcept { values_[static_cast<std::size_t>(c)] += n; }
  // For the peaks: the value becomes v if v is larger.
  void raise_to(Counter c, std::uint32_t v) noexcept {
    std::uint32_t& x = values_[static_cast<std::size_t>(c)];
    if (v > x) x = v;
  }
  std::uint32_t operator[](Counter c) const noexcept { return values_[static_cast<std::size_t>(c)]; }
  // By the number the host link uses (0 .. kCounterCount − 1).
  std::uint32_t value(std::uint8_t kind) const noexcept { return kind < kCounterCount ? values_[kind] : 0; }

 private:
  std::array<std::uint32_t, kCounterCount> values_{};
};

// What a running cycle met: the tick's degradations (the NaN/inf kinds together) and the
// output stage's limits (a rate limit counted once, by the tick or by the stage).
inline void count_limits(Counters& c, TickFaults f, Clipped clipped) noexcept {
  if (f.has(TickFault::non_finite_input) || f.has(TickFault::non_finite_force) || f.has(TickFault::non_finite_torque)) {
    c.count(Counter::non_finite);
  }
  if (f.has(TickFault::force_capped)) c.count(Counter::force_capped);
  if (f.has(TickFault::torque_rate_limited) || clipped.rate_limited) c.count(Counter::torque_rate_limited);
  if (clipped.saturated) c.count(Counter::torque_saturated);
}

}  // namespace pvg::app
