// The controller app's states and latched fault causes, as numbered on the host link
// (docs/can-protocol.md). They sit at the root of core, beside status.hpp, because two
// modules share them: the app (app/) moves through them and the protocol (can/) carries
// them in its status frame, and can/ must not depend on app/.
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
  overspeed = 11,           // a joint moved faster than 1.2 × its velocity limit (safety/joint_envelope.hpp)
  duplicate_feedback = 12,  // two different feedback frames for one drive in one cycle: a second sender
  foreign_sender = 13,      // a frame on an identifier only the app sends (SYNC, NMT, commands, SDO requests, host-link replies)
  feedback_intermittent = 14,  // feedback missing in more than N of the last M running cycles (AppConfig::loss_window)
};

// A fault of the arm while it was enabled or moving (not of the image, the configuration
// or the start-up): only the host's enable may start it again.
constexpr bool arm_fault(FaultCause c) noexcept {
  switch (c) {
    case FaultCause::feedback_lost:
    case FaultCause::bus_off:
    case FaultCause::heartbeat_lost:
    case FaultCause::drive_fault:
    case FaultCause::emergency:
    case FaultCause::overspeed:
    case FaultCause::duplicate_feedback:
    case FaultCause::foreign_sender:
    case FaultCause::feedback_intermittent: return true;
    case FaultCause::none:
    case FaultCause::boot_failed:
    case FaultCause::config_rejected:
    case FaultCause::sdo_failed:
    case FaultCause::drive_not_enabling:
    case FaultCause::boot_timeout: return false;
  }
  return true;
}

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
    case FaultCause::overspeed: return "joint overspeed";
    case FaultCause::duplicate_feedback: return "two senders of one drive's feedback";
    case FaultCause::foreign_sender: return "another node sends the app's frames";
    case FaultCause::feedback_intermittent: return "drive feedback intermittent";
  }
  return "?";
}

}  // namespace pvg::app
