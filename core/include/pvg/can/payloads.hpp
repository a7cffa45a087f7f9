// Every CAN payload of the protocol as a wire record (pvg/wire/wire_io.hpp): the one
// definition of its bytes, used by the encoders and decoders of this folder, the
// message table (messages.hpp), `pvg dbc` and the frame table of docs/can-protocol.md.
// The static_asserts at the end pin the layouts that CiA 301 / CiA 402 and the docs fix.
//
// pvg's own frames (cyclic PDOs, host link) are an E2E header (e2e.hpp: [CRC][counter])
// followed by a body record; CANopen service frames (NMT, SYNC, SDO, heartbeat, EMCY)
// are one record each. All fields little-endian.
#pragma once

#include <array>
#include <cstdint>

#include "pvg/app_state.hpp"
#include "pvg/can/e2e.hpp"
#include "pvg/wire/wire_io.hpp"

namespace pvg::can {

// ---- E2E header of pvg frames ----

struct E2eHeader {
  using IsWireRecord = void;
  std::uint8_t crc = 0;      // CRC-8 SAE J1850 over data ID and bytes 1.. (e2e.hpp)
  std::uint8_t counter = 0;  // alive counter: the cycle's SYNC counter, or a running count
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.crc, {"CRC"});
    io(r.counter, {"Counter"});
  }
};

// The same two bytes on a host command, whose counter is the host's sequence number.
struct E2eSequenceHeader {
  using IsWireRecord = void;
  std::uint8_t crc = 0;
  std::uint8_t sequence = 0;
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.crc, {"CRC"});
    io(r.sequence, {"Sequence"});
  }
};

// ---- CANopen services (CiA 301) ----

struct NmtPayload {
  using IsWireRecord = void;
  std::uint8_t command = 0;  // NmtCommand
  std::uint8_t node = 0;     // 0: all nodes
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.command, {"Command"});
    io(r.node, {"Node"});
  }
};

struct SyncPayload {
  using IsWireRecord = void;
  std::uint8_t counter = 0;  // 1..240
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.counter, {"Counter"});
  }
};

struct HeartbeatPayload {
  using IsWireRecord = void;
  std::uint8_t state = 0;  // NmtState; bit 7 is the (unused) toggle bit
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.state, {"State"});
  }
};

// Expedited SDO, either direction (sdo.hpp).
struct SdoPayload {
  using IsWireRecord = void;
  std::uint8_t command = 0;  // command specifier
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  std::uint32_t data = 0;    // value, or the abort code
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.command, {"CommandSpecifier"});
    io(r.index, {"Index"});
    io(r.subindex, {"Subindex"});
    io(r.data, {"Data"});
  }
};

// The other SDO frames of CiA 301 §7.2.4.3 (sdo.hpp). All are 8 bytes; unused bytes are
// reserved and sent as 0.
// A segment: segmented transfer [command: toggle, free bytes, last][7 data bytes], and a
// block transfer's sub-block segment [last | sequence number][7 data bytes]. The
// segmented transfer's answers (command only) use it with the data zero.
struct SdoSegmentPayload {
  using IsWireRecord = void;
  std::uint8_t command = 0;
  std::array<std::uint8_t, 7> data{};
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.command, {"CommandSpecifier"});
    io(r.data, {"Data"});
  }
};

// Block download initiate response and block upload initiate request:
// [command][index][subindex][block size][protocol switch threshold][2 reserved].
struct SdoBlockInitiatePayload {
  using IsWireRecord = void;
  std::uint8_t command = 0;
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  std::uint8_t block_size = 0;  // segments per sub-block, 1..127
  std::uint8_t switch_threshold = 0;  // upload request only: switch protocols at ≤ this size [bytes]
  std::array<std::uint8_t, 2> reserved{};
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.command, {"CommandSpecifier"});
    io(r.index, {"Index"});
    io(r.subindex, {"Subindex"});
    io(r.block_size, {"BlockSize"});
    io(r.switch_threshold, {"SwitchThreshold"});
    io(r.reserved, {"Reserved"});
  }
};

// A sub-block's acknowledgement (block download response, block upload response):
// [command][last sequence number received in order][next block size][5 reserved].
struct SdoBlockAckPayload {
  using IsWireRecord = void;
  std::uint8_t command = 0;
  std::uint8_t ack_sequence = 0;
  std::uint8_t block_size = 0;
  std::array<std::uint8_t, 5> reserved{};
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.command, {"CommandSpecifier"});
    io(r.ack_sequence, {"AckSequence"});
    io(r.block_size, {"BlockSize"});
    io(r.reserved, {"Reserved"});
  }
};

// End of a block transfer: [command with the unused bytes of the last segment][CRC-16][5 reserved].
struct SdoBlockEndPayload {
  using IsWireRecord = void;
  std::uint8_t command = 0;
  std::uint16_t crc = 0;  // CRC-16 CCITT of the data, when both sides support it (else 0)
  std::array<std::uint8_t, 5> reserved{};
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.command, {"CommandSpecifier"});
    io(r.crc, {"Crc"});
    io(r.reserved, {"Reserved"});
  }
};

struct Emergency {
  using IsWireRecord = void;
  std::uint16_t error_code = 0;
  std::uint8_t error_register = 0;  // object 0x1001
  std::array<std::uint8_t, 5> vendor{};
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.error_code, {"ErrorCode"});
    io(r.error_register, {"ErrorRegister"});
    io(r.vendor, {"Vendor"});
  }
};

// ---- cyclic exchange (CiA 402 cyclic synchronous torque) ----

// One drive's command: RPDO1 body on classic CAN, one slot of the FD command frame.
struct DriveCommand {
  using IsWireRecord = void;
  std::uint16_t controlword = 0;     // 0x6040
  std::int16_t torque_permille = 0;  // 0x6071 target torque [‰ of the drive's rated torque]
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.controlword, {"Controlword"});
    io(r.torque_permille, {"TargetTorque", 1, "permille"});
  }
};

// One drive's feedback: the FD TPDO1 body.
struct DriveFeedback {
  using IsWireRecord = void;
  std::uint16_t statusword = 0;            // 0x6041
  std::int32_t position_counts = 0;        // 0x6064 [encoder counts]
  std::int32_t velocity_counts_per_s = 0;  // 0x606C [counts/s]
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.statusword, {"Statusword"});
    io(r.position_counts, {"Position", 1, "counts"});
    io(r.velocity_counts_per_s, {"Velocity", 1, "counts/s"});
  }
};

// Classic CAN splits the feedback over two TPDOs.
struct FeedbackStatusPosition {  // TPDO1
  using IsWireRecord = void;
  std::uint16_t statusword = 0;
  std::int32_t position_counts = 0;
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.statusword, {"Statusword"});
    io(r.position_counts, {"Position", 1, "counts"});
  }
};

struct FeedbackVelocity {  // TPDO2
  using IsWireRecord = void;
  std::int32_t velocity_counts_per_s = 0;
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.velocity_counts_per_s, {"Velocity", 1, "counts/s"});
  }
};

// ---- standard profile: CiA 402 objects only, mapped over SDO (standard_pdo.hpp) ----
// RPDO1 body: DriveCommand. Classic TPDO1 body: FeedbackStatusPosition.

// FD TPDO1 body: the whole feedback in one PDO.
struct StandardFeedback {
  using IsWireRecord = void;
  std::uint16_t statusword = 0;            // 0x6041
  std::int32_t position_counts = 0;        // 0x6064 [encoder counts]
  std::int32_t velocity_counts_per_s = 0;  // 0x606C [counts/s]
  std::int16_t torque_permille = 0;        // 0x6077 torque actual [‰ of rated torque]
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.statusword, {"Statusword"});
    io(r.position_counts, {"Position", 1, "counts"});
    io(r.velocity_counts_per_s, {"Velocity", 1, "counts/s"});
    io(r.torque_permille, {"TorqueActual", 1, "permille"});
  }
};

// Classic TPDO2 body.
struct FeedbackVelocityTorque {
  using IsWireRecord = void;
  std::int32_t velocity_counts_per_s = 0;  // 0x606C [counts/s]
  std::int16_t torque_permille = 0;        // 0x6077 [‰ of rated torque]
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.velocity_counts_per_s, {"Velocity", 1, "counts/s"});
    io(r.torque_permille, {"TorqueActual", 1, "permille"});
  }
};

// ---- host link ----

enum class HostCommandKind : std::uint8_t {
  set_mode = 1,      // argument: 0 zero, 1 soft, 2 hard (takes effect at the next tick)
  enable = 2,        // clear a latched fault and bring the drives to Operation Enabled
  disable = 3,       // drives to Switched On: no torque
  read_counter = 4,  // argument: counter kind, or 0xFF for all of them
};

enum class HostResult : std::uint8_t {
  accepted = 0,
  unknown_command = 1,
  bad_argument = 2,
  not_now = 3,  // not possible in the app's present state
};

enum class HostEvent : std::uint8_t {
  task_complete = 1,  // guide: the one whose phase passed the threshold; phase: its phase
  escape = 2,         // soft mode, every weight below the escape threshold for the hold time
                      // (escape_watch.hpp); guide: kNoGuide, phase: 0
};
inline constexpr std::uint8_t kNoGuide = 0xFF;

struct HostCommandBody {
  using IsWireRecord = void;
  HostCommandKind kind = HostCommandKind::set_mode;
  std::uint8_t argument = 0;
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.kind, {"Command"});
    io(r.argument, {"Argument"});
  }
};

struct HostAckBody {
  using IsWireRecord = void;
  std::uint8_t sequence = 0;  // of the command answered
  HostCommandKind kind = HostCommandKind::set_mode;
  HostResult result = HostResult::accepted;
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.sequence, {"Sequence"});
    io(r.kind, {"Command"});
    io(r.result, {"Result"});
  }
};

struct HostStatus {
  using IsWireRecord = void;
  app::AppState state = app::AppState::booting;
  std::uint8_t mode = 0;   // GuideMode
  std::uint8_t flags = 0;  // status_flag bits (host_link.hpp)
  app::FaultCause fault = app::FaultCause::none;
  std::uint8_t guides = 0;
  std::uint8_t drives_enabled = 0;  // bit i: drive of node i+1 in Operation Enabled (first 8)
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.state, {"State"});
    io(r.mode, {"Mode"});
    io(r.flags, {"Flags"});
    io(r.fault, {"Fault"});
    io(r.guides, {"Guides"});
    io(r.drives_enabled, {"DrivesEnabled"});
  }
};

inline constexpr double kForceUnitN = 0.01;    // force fields [0.01 N]
inline constexpr double kFractionUnit = 1e-4;  // phase and weight fields [1e-4]

struct HostForce {
  using IsWireRecord = void;
  std::array<std::int16_t, 3> force_centi_n{};  // F_res [0.01 N]
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.force_centi_n[0], {"ForceX", kForceUnitN, "N"});
    io(r.force_centi_n[1], {"ForceY", kForceUnitN, "N"});
    io(r.force_centi_n[2], {"ForceZ", kForceUnitN, "N"});
  }
};

struct HostGuide {
  using IsWireRecord = void;
  std::uint8_t guide = 0;
  std::uint16_t phase = 0;   // [1e-4]
  std::uint16_t weight = 0;  // [1e-4]
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.guide, {"Guide"});
    io(r.phase, {"Phase", kFractionUnit});
    io(r.weight, {"Weight", kFractionUnit});
  }
};

// Tool telemetry, for teaching on the robot (`pvg record`): the tool point x_r and its
// velocity in the robot's base frame, two frames so that each fits classic CAN.
inline constexpr double kToolPositionUnitM = 1e-4;   // [0.1 mm]: ±3.2767 m
inline constexpr double kToolVelocityUnitMps = 1e-3; // [1 mm/s]: ±32.767 m/s

struct HostToolPosition {
  using IsWireRecord = void;
  std::array<std::int16_t, 3> position_decimm{};  // x_r [0.1 mm]
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.position_decimm[0], {"ToolX", kToolPositionUnitM, "m"});
    io(r.position_decimm[1], {"ToolY", kToolPositionUnitM, "m"});
    io(r.position_decimm[2], {"ToolZ", kToolPositionUnitM, "m"});
  }
};

struct HostToolVelocity {
  using IsWireRecord = void;
  std::array<std::int16_t, 3> velocity_mmps{};  // ẋ_r [1 mm/s]
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.velocity_mmps[0], {"ToolVelocityX", kToolVelocityUnitMps, "m/s"});
    io(r.velocity_mmps[1], {"ToolVelocityY", kToolVelocityUnitMps, "m/s"});
    io(r.velocity_mmps[2], {"ToolVelocityZ", kToolVelocityUnitMps, "m/s"});
  }
};

struct HostCounterValue {
  using IsWireRecord = void;
  std::uint8_t kind = 0;  // app::Counter
  std::uint32_t value = 0;
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.kind, {"Kind"});
    io(r.value, {"Value"});
  }
};

struct HostEventMessage {
  using IsWireRecord = void;
  HostEvent event = HostEvent::task_complete;
  std::uint8_t guide = 0;
  std::uint16_t phase = 0;  // [1e-4]
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.event, {"Event"});
    io(r.guide, {"Guide"});
    io(r.phase, {"Phase", kFractionUnit});
  }
};

// ---- the layouts the standards and the docs fix ----
static_assert(wire::size_of<E2eHeader>() == kE2eHeaderBytes && wire::size_of<E2eSequenceHeader>() == kE2eHeaderBytes);
static_assert(wire::offset_of(&E2eHeader::crc) == 0 && wire::offset_of(&E2eHeader::counter) == 1,
              "e2e.hpp computes the CRC into byte 0 and reads the counter from byte 1");
static_assert(wire::size_of<NmtPayload>() == 2 && wire::size_of<SyncPayload>() == 1 &&
              wire::size_of<HeartbeatPayload>() == 1);
static_assert(wire::size_of<SdoPayload>() == 8 && wire::offset_of(&SdoPayload::index) == 1 &&
                  wire::offset_of(&SdoPayload::subindex) == 3 && wire::offset_of(&SdoPayload::data) == 4,
              "CiA 301 §7.2.4: [command][index][subindex][data]");
static_assert(wire::size_of<SdoSegmentPayload>() == 8 && wire::offset_of(&SdoSegmentPayload::data) == 1 &&
                  wire::size_of<SdoBlockInitiatePayload>() == 8 &&
                  wire::offset_of(&SdoBlockInitiatePayload::block_size) == 4 &&
                  wire::offset_of(&SdoBlockInitiatePayload::switch_threshold) == 5 &&
                  wire::size_of<SdoBlockAckPayload>() == 8 && wire::offset_of(&SdoBlockAckPayload::ack_sequence) == 1 &&
                  wire::offset_of(&SdoBlockAckPayload::block_size) == 2 && wire::size_of<SdoBlockEndPayload>() == 8 &&
                  wire::offset_of(&SdoBlockEndPayload::crc) == 1,
              "CiA 301 §7.2.4.3: segment, block initiate, block acknowledgement and block end layouts");
static_assert(wire::size_of<Emergency>() == 8 && wire::offset_of(&Emergency::vendor) == 3, "CiA 301 §7.2.7");
static_assert(wire::size_of<DriveCommand>() == 4 && wire::offset_of(&DriveCommand::torque_permille) == 2);
static_assert(wire::size_of<DriveFeedback>() == 10 && wire::offset_of(&DriveFeedback::position_counts) == 2 &&
              wire::offset_of(&DriveFeedback::velocity_counts_per_s) == 6);
static_assert(wire::size_of<FeedbackStatusPosition>() == 6 &&
                  wire::offset_of(&FeedbackStatusPosition::position_counts) ==
                      wire::offset_of(&DriveFeedback::position_counts),
              "classic TPDO1 is the FD feedback without its velocity");
static_assert(wire::size_of<FeedbackVelocity>() == 4);
static_assert(wire::size_of<StandardFeedback>() == 12 && wire::size_of<FeedbackVelocityTorque>() == 6);
static_assert(wire::size_of<HostCommandBody>() == 2 && wire::size_of<HostAckBody>() == 3 &&
              wire::size_of<HostStatus>() == 6 && wire::size_of<HostForce>() == 6 &&
              wire::size_of<HostGuide>() == 5 && wire::size_of<HostCounterValue>() == 5 &&
              wire::size_of<HostEventMessage>() == 4 && wire::size_of<HostToolPosition>() == 6 &&
              wire::size_of<HostToolVelocity>() == 6);

// Payload length of a pvg frame with this body [bytes].
template <wire::Record Body>
inline constexpr std::uint8_t kPvgPayloadBytes = static_cast<std::uint8_t>(kE2eHeaderBytes + wire::size_of<Body>());

}  // namespace pvg::can
