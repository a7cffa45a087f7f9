// CiA 402 drive profile: the objects the master uses, the power state machine as seen
// through the statusword, and the controlword commands that move it.
#pragma once

#include <cstdint>

#include "pvg/can/sdo.hpp"

namespace pvg::can::cia402 {

// Objects (index:subindex) and their sizes in bytes.
namespace object {
inline constexpr SdoAddress kDeviceType{0x1000, 0};          // u32, 0x00020192 for a CiA 402 servo
inline constexpr SdoAddress kCommCyclePeriod{0x1006, 0};     // u32 [µs]: SYNC period, its loss is a fault
inline constexpr SdoAddress kDeviceName{0x1008, 0};          // VISIBLE_STRING, optional: the manufacturer's device name
inline constexpr SdoAddress kProducerHeartbeat{0x1017, 0};   // u16 [ms]
inline constexpr SdoAddress kIdentityVendor{0x1018, 1};      // u32, assigned by CiA
inline constexpr SdoAddress kIdentityProduct{0x1018, 2};     // u32, the vendor's product code
inline constexpr SdoAddress kIdentityRevision{0x1018, 3};    // u32
inline constexpr SdoAddress kRpdoEventTimer{0x1400, 5};      // u16 [ms]: RPDO deadline (EMCY 0x8250)
inline constexpr SdoAddress kLostCommReaction{0x6007, 0};    // i16: 0 none, 1 fault, 2 disable voltage, 3 quick stop
inline constexpr SdoAddress kControlword{0x6040, 0};         // u16
inline constexpr SdoAddress kStatusword{0x6041, 0};          // u16
inline constexpr SdoAddress kModesOfOperation{0x6060, 0};    // i8
inline constexpr SdoAddress kModesDisplay{0x6061, 0};        // i8
inline constexpr SdoAddress kPositionActual{0x6064, 0};      // i32 [counts]
inline constexpr SdoAddress kVelocityActual{0x606C, 0};      // i32 [counts/s]
inline constexpr SdoAddress kTargetTorque{0x6071, 0};        // i16 [‰ rated]
inline constexpr SdoAddress kMaxTorque{0x6072, 0};           // u16 [‰ rated]
inline constexpr SdoAddress kRatedTorque{0x6076, 0};         // u32 [mNm]
inline constexpr SdoAddress kTorqueActual{0x6077, 0};        // i16 [‰ rated]
inline constexpr SdoAddress kPositionEncoderIncrements{0x608F, 1};  // u32: encoder increments …
inline constexpr SdoAddress kPositionEncoderMotorRevs{0x608F, 2};   // u32: … per this many motor revolutions
inline constexpr SdoAddress kGearMotorRevs{0x6091, 1};              // u32: gear ratio, motor revolutions …
inline constexpr SdoAddress kGearShaftRevs{0x6091, 2};              // u32: … per shaft revolutions
inline constexpr SdoAddress kE2eCounter{0x2100, 0};          // u8, pvg: mapped E2E alive counter
inline constexpr SdoAddress kE2eCrc{0x2101, 0};              // u8, pvg: mapped E2E CRC
}  // namespace object

inline constexpr std::uint32_t kDeviceTypeServo = 0x00020192;
inline constexpr std::int8_t kModeCyclicSyncTorque = 10;

enum class LostCommReaction : std::int16_t { none = 0, fault = 1, disable_voltage = 2, quick_stop = 3 };

enum class PowerState : std::uint8_t {
  not_ready_to_switch_on,
  switch_on_disabled,
  ready_to_switch_on,
  switched_on,
  operation_enabled,
  quick_stop_active,
  fault_reaction_active,
  fault,
};

constexpr const char* to_string(PowerState s) noexcept {
  switch (s) {
    case PowerState::not_ready_to_switch_on: return "not ready to switch on";
    case PowerState::switch_on_disabled: return "switch on disabled";
    case PowerState::ready_to_switch_on: return "ready to switch on";
    case PowerState::switched_on: return "switched on";
    case PowerState::operation_enabled: return "operation enabled";
    case PowerState::quick_stop_active: return "quick stop active";
    case PowerState::fault_reaction_active: return "fault reaction active";
    case PowerState::fault: return "fault";
  }
  return "?";
}

namespace status {
inline constexpr std::uint16_t kReadyToSwitchOn = 1u << 0;
inline constexpr std::uint16_t kSwitchedOn = 1u << 1;
inline constexpr std::uint16_t kOperationEnabled = 1u << 2;
inline constexpr std::uint16_t kFault = 1u << 3;
inline constexpr std::uint16_t kVoltageEnabled = 1u << 4;
inline constexpr std::uint16_t kQuickStop = 1u << 5;  // 0 = quick stop active
inline constexpr std::uint16_t kSwitchOnDisabled = 1u << 6;
inline constexpr std::uint16_t kWarning = 1u << 7;
inline constexpr std::uint16_t kRemote = 1u << 9;
inline constexpr std::uint16_t kFollowsCommand = 1u << 12;  // CSx modes: drive follows the target
}  // namespace status

// The statusword's state bits for each state (CiA 402 table: mask 0x4F or 0x6F).
constexpr std::uint16_t statusword_bits(PowerState s) noexcept {
  switch (s) {
    case PowerState::not_ready_to_switch_on: return 0x0000;
    case PowerState::switch_on_disabled: return 0x0040;
    case PowerState::ready_to_switch_on: return 0x0021;
    case PowerState::switched_on: return 0x0023;
    case PowerState::operation_enabled: return 0x0027;
    case PowerState::quick_stop_active: return 0x0007;
    case PowerState::fault_reaction_active: return 0x000F;
    case PowerState::fault: return 0x0008;
  }
  return 0;
}

// The state a statusword shows; false for a bit pattern the profile does not define.
constexpr bool decode_state(std::uint16_t sw, PowerState& s) noexcept {
  const std::uint16_t m4f = sw & 0x4Fu;
  const std::uint16_t m6f = sw & 0x6Fu;
  if (m4f == 0x00) { s = PowerState::not_ready_to_switch_on; return true; }
  if (m4f == 0x40) { s = PowerState::switch_on_disabled; return true; }
  if (m6f == 0x21) { s = PowerState::ready_to_switch_on; return true; }
  if (m6f == 0x23) { s = PowerState::switched_on; return true; }
  if (m6f == 0x27) { s = PowerState::operation_enabled; return true; }
  if (m6f == 0x07) { s = PowerState::quick_stop_active; return true; }
  if (m4f == 0x0F) { s = PowerState::fault_reaction_active; return true; }
  if (m4f == 0x08) { s = PowerState::fault; return true; }
  return false;
}

// Controlword commands (bits 7, 3, 2, 1, 0).
namespace control {
inline constexpr std::uint16_t kShutdown = 0x0006;
inline constexpr std::uint16_t kSwitchOn = 0x0007;
inline constexpr std::uint16_t kDisableOperation = 0x0007;
inline constexpr std::uint16_t kEnableOperation = 0x000F;
inline constexpr std::uint16_t kDisableVoltage = 0x0000;
inline constexpr std::uint16_t kQuickStop = 0x0002;
inline constexpr std::uint16_t kFaultReset = 0x0080;  // acts on the 0 → 1 edge of bit 7
}  // namespace control

enum class Command : std::uint8_t {
  shutdown,
  switch_on,          // also "disable operation" from operation enabled
  enable_operation,   // switch on + enable operation
  disable_voltage,
  quick_stop,
  fault_reset,        // bit 7 set (the drive acts on its rising edge)
};

// What a controlword commands, by the CiA 402 bit patterns (x = don't care):
//   fault reset 1xxx xxxx, disable voltage 0xxx xx0x, quick stop 0xxx x01x,
//   shutdown 0xxx x110, switch on 0xxx 0111, enable operation 0xxx 1111.
constexpr Command decode_command(std::uint16_t cw) noexcept {
  if (cw & 0x80u) return Command::fault_reset;
  if ((cw & 0x02u) == 0) return Command::disable_voltage;
  if ((cw & 0x06u) == 0x02u) return Command::quick_stop;
  if ((cw & 0x07u) == 0x06u) return Command::shutdown;
  if ((cw & 0x0Fu) == 0x07u) return Command::switch_on;
  return Command::enable_operation;  // 0xxx 1111
}

// Master side: the controlword that moves a drive one step towards Operation Enabled.
// From fault, the reset edge is made by alternating: send fault reset only when the
// previous controlword did not have bit 7 set.
constexpr std::uint16_t controlword_towards_enabled(PowerState s, std::uint16_t previous_cw) noexcept {
  switch (s) {
    case PowerState::switch_on_disabled: return control::kShutdown;
    case PowerState::ready_to_switch_on: return control::kSwitchOn;
    case PowerState::switched_on: return control::kEnableOperation;
    case PowerState::operation_enabled: return control::kEnableOperation;
    case PowerState::quick_stop_active: return control::kDisableVoltage;
    case PowerState::fault:
      return (previous_cw & control::kFaultReset) ? control::kDisableVoltage : control::kFaultReset;
    case PowerState::not_ready_to_switch_on:
    case PowerState::fault_reaction_active: return control::kDisableVoltage;  // wait
  }
  return control::kDisableVoltage;
}

// Master side: towards Switched On (drive ready, no torque) for "disable".
constexpr std::uint16_t controlword_towards_switched_on(PowerState s, std::uint16_t previous_cw) noexcept {
  switch (s) {
    case PowerState::operation_enabled:
    case PowerState::switched_on:
    case PowerState::ready_to_switch_on: return control::kSwitchOn;
    default: return controlword_towards_enabled(s, previous_cw);
  }
}

}  // namespace pvg::can::cia402
