// The app's states, latched fault causes and fault counters, as numbered on the host
// link (docs/can-protocol.md lists the same values).
#pragma once

#include <cstdint>

namespace pvg::app {

enum class AppState : std::uint8_t {
  booting = 0,             // waiting for the model (image) to load
  resetting_nodes = 1,     // NMT reset communication sent, waiting for every drive's boot-up
  configuring_drives = 2,  // SDO writes: CST mode, lost-communication reaction, timeouts
  enabling_drives = 3,     // NMT start sent, SYNC running, CiA 402 state machine stepping up
  running = 4,             // every drive Operation Enabled, the guide engine ticking
  disabled = 5,            // drives Switched On, no torque (host asked, or after boot if told so)
  fault = 6,               // a fault latched: drives stopped, waiting for the host's enable
};

// Why the app latched a fault (the first cause is kept until the host's enable clears it).
enum class FaultCause : std::uint8_t {
  none = 0,
  boot_failed = 1,          // no valid model: the image loader's status is logged
  config_rejected = 2,      // app configuration invalid (e.g. bus load over 70 %)
  sdo_failed = 3,           // a drive aborted or did not answer a configuration write
  drive_not_enabling = 4,   // a drive did not reach Operation Enabled in time
  feedback_lost = 5,        // feedback missing for the latch time (20 ms)
  bus_off = 6,              // the master's CAN controller went bus-off
  heartbeat_lost = 7,       // a drive's heartbeat was not seen within the consumer time
  drive_fault = 8,          // a drive's statusword showed Fault, or it left Operation Enabled
  emergency = 9,            // a drive sent an EMCY with a non-zero error code
  boot_timeout = 10,        // a drive did not send its boot-up message
};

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
  count_                    // number of counters (not a counter)
};

inline constexpr int kCounterCount = static_cast<int>(Counter::count_);

constexpr const char* to_string(AppState s) noexcept {
  switch (s) {
    case AppState::booting: return "booting";
    case AppState::resetting_nodes: return "resetting nodes";
    case AppState::configuring_drives: return "configuring drives";
    case AppState::enabling_drives: return "enabling drives";
    case AppState::running: return "running";
    case AppState::disabled: return "disabled";
    case AppState::fault: return "fault";
  }
  return "?";
}

constexpr const char* to_string(FaultCause c) noexcept {
  switch (c) {
    case FaultCause::none: return "none";
    case FaultCause::boot_failed: return "boot failed (no valid model)";
    case FaultCause::config_rejected: return "configuration rejected";
    case FaultCause::sdo_failed: return "drive configuration (SDO) failed";
    case FaultCause::drive_not_enabling: return "drive did not reach Operation Enabled";
    case FaultCause::feedback_lost: return "drive feedback lost";
    case FaultCause::bus_off: return "CAN bus-off";
    case FaultCause::heartbeat_lost: return "drive heartbeat lost";
    case FaultCause::drive_fault: return "drive fault";
    case FaultCause::emergency: return "drive emergency message";
    case FaultCause::boot_timeout: return "drive did not boot";
  }
  return "?";
}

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
    case Counter::count_: break;
  }
  return "?";
}

}  // namespace pvg::app
