// Every frame of the protocol as a row of one table: identifier, sender, frame format,
// payload length and signals, all derived from the wire records of payloads.hpp (the
// lengths from their sizes, the signal rows from their fields). The table is the source
// of docs/pvg.dbc (`pvg dbc`), of the frame table in docs/can-protocol.md and of the
// generic decoders (candump checks); tests keep the committed docs equal to what it
// generates and check each row against the encoders.
#pragma once

#include <array>
#include <cstdint>

#include "pvg/can/host_link.hpp"
#include "pvg/can/ids.hpp"
#include "pvg/can/payloads.hpp"
#include "pvg/can/pdo.hpp"
#include "pvg/can/standard_pdo.hpp"
#include "pvg/wire/signals.hpp"

namespace pvg::can {

using wire::SignalSpec;

// Which frame format a message has.
enum class FrameFormat : std::uint8_t {
  classic,           // always classic (CANopen services)
  pvg,               // FD with BRS on the FD profile, classic on the classic profile
  fd_profile_only,   // only on the FD profile (FD with BRS)
  classic_profile_only,
};

struct MessageSpec {
  const char* name;
  std::uint32_t id;           // base identifier; + node when per_node
  bool per_node;
  std::uint8_t bytes;         // payload bytes (the FD command: the header; + one slot per drive)
  FrameFormat format;
  const char* sender;         // "APP", "DRIVE", "HOST"
  const SignalSpec* signals;
  int signal_count;
  const char* comment;
};

// The signal rows of each payload: E2E header + body for pvg frames, the record for
// CANopen services.
namespace sig {
inline constexpr auto kNmt = wire::signals_of<NmtPayload>();
inline constexpr auto kSync = wire::signals_of<SyncPayload>();
inline constexpr auto kEmcy = wire::signals_of<Emergency>();
inline constexpr auto kFeedbackFd = wire::signals_of<E2eHeader, DriveFeedback>();
inline constexpr auto kCommandFd = wire::signals_with_slots<E2eHeader, DriveCommand>();
inline constexpr auto kCommandClassic = wire::signals_of<E2eHeader, DriveCommand>();
inline constexpr auto kVelocityClassic = wire::signals_of<E2eHeader, FeedbackVelocity>();
inline constexpr auto kSdo = wire::signals_of<SdoPayload>();
inline constexpr auto kHeartbeat = wire::signals_of<HeartbeatPayload>();
inline constexpr auto kHostCommand = wire::signals_of<E2eSequenceHeader, HostCommandBody>();
inline constexpr auto kHostAck = wire::signals_of<E2eHeader, HostAckBody>();
inline constexpr auto kHostStatus = wire::signals_of<E2eHeader, HostStatus>();
inline constexpr auto kHostForce = wire::signals_of<E2eHeader, HostForce>();
inline constexpr auto kHostGuide = wire::signals_of<E2eHeader, HostGuide>();
inline constexpr auto kHostToolPosition = wire::signals_of<E2eHeader, HostToolPosition>();
inline constexpr auto kHostToolVelocity = wire::signals_of<E2eHeader, HostToolVelocity>();
inline constexpr auto kHostCounter = wire::signals_of<E2eHeader, HostCounterValue>();
inline constexpr auto kHostEvent = wire::signals_of<E2eHeader, HostEventMessage>();
// Standard profile, without the E2E header (standard_pdo.hpp).
inline constexpr auto kStandardFeedback = wire::signals_of<StandardFeedback>();
inline constexpr auto kStandardCommandShared = wire::signals_of_slots<DriveCommand>();
inline constexpr auto kStandardCommand = wire::signals_of<DriveCommand>();
inline constexpr auto kStandardVelocityTorque = wire::signals_of<FeedbackVelocityTorque>();
}  // namespace sig

template <wire::Record R>
inline constexpr std::uint8_t kRecordBytes = static_cast<std::uint8_t>(wire::size_of<R>());

template <std::size_t N>
constexpr int count_of(const std::array<SignalSpec, N>&) noexcept {
  return static_cast<int>(N);
}

inline constexpr MessageSpec kMessages[] = {
    {"NMT", id::kNmt, false, kRecordBytes<NmtPayload>, FrameFormat::classic, "APP", sig::kNmt.data(),
     count_of(sig::kNmt),
     "NMT command: 1 start, 2 stop, 128 pre-operational, 129 reset node, 130 reset communication; node 0 = all"},
    {"SYNC", id::kSync, false, kRecordBytes<SyncPayload>, FrameFormat::classic, "APP", sig::kSync.data(),
     count_of(sig::kSync), "SYNC with counter 1..240; the counter of every cyclic PDO of the cycle"},
    {"EMCY", id::kEmcyBase, true, kRecordBytes<Emergency>, FrameFormat::classic, "DRIVE", sig::kEmcy.data(),
     count_of(sig::kEmcy), "Emergency: CiA 301 error code, error register, vendor bytes"},
    {"FEEDBACK", id::kTpdo1Base, true, kFdFeedbackBytes, FrameFormat::pvg, "DRIVE", sig::kFeedbackFd.data(),
     count_of(sig::kFeedbackFd),
     "TPDO1, E2E protected. FD profile: 12 bytes as here. Classic profile: the first 8 bytes (no Velocity)"},
    {"COMMAND", id::kCommandFd, false, kE2eHeaderBytes, FrameFormat::fd_profile_only, "APP", sig::kCommandFd.data(),
     count_of(sig::kCommandFd), "All drives' commands, E2E protected; drive n at bytes 2+4(n-1) (FD profile)"},
    {"COMMAND", id::kRpdo1Base, true, kClassicCommandBytes, FrameFormat::classic_profile_only, "APP",
     sig::kCommandClassic.data(), count_of(sig::kCommandClassic), "RPDO1 of one drive, E2E protected (classic profile)"},
    {"VELOCITY", id::kTpdo2Base, true, kClassicFeedback2Bytes, FrameFormat::classic_profile_only, "DRIVE",
     sig::kVelocityClassic.data(), count_of(sig::kVelocityClassic),
     "TPDO2: velocity actual, E2E protected (classic profile)"},
    {"SDO_RESPONSE", id::kSdoResponseBase, true, kRecordBytes<SdoPayload>, FrameFormat::classic, "DRIVE",
     sig::kSdo.data(), count_of(sig::kSdo), "Expedited SDO, server to client"},
    {"HOST_COMMAND", id::kHostCommand, false, kHostCommandBytes, FrameFormat::pvg, "HOST", sig::kHostCommand.data(),
     count_of(sig::kHostCommand),
     "Host command: 1 set mode (0 zero, 1 soft, 2 hard), 2 enable, 3 disable, 4 read counter"},
    {"HOST_STATUS", id::kHostStatus, false, kHostStatusBytes, FrameFormat::pvg, "APP", sig::kHostStatus.data(),
     count_of(sig::kHostStatus), "Telemetry: app state, mode, flags, latched fault, guide count, drives enabled"},
    {"HOST_FORCE", id::kHostForce, false, kHostForceBytes, FrameFormat::pvg, "APP", sig::kHostForce.data(),
     count_of(sig::kHostForce), "Telemetry: resultant guide force"},
    {"HOST_GUIDE", id::kHostGuide, false, kHostGuideBytes, FrameFormat::pvg, "APP", sig::kHostGuide.data(),
     count_of(sig::kHostGuide), "Telemetry: one frame per guide, phase and weight"},
    {"HOST_TOOL_POSITION", id::kHostToolPosition, false, kHostToolPositionBytes, FrameFormat::pvg, "APP",
     sig::kHostToolPosition.data(), count_of(sig::kHostToolPosition),
     "Tool telemetry (teaching): the tool point in the base frame, at the tool telemetry rate"},
    {"HOST_TOOL_VELOCITY", id::kHostToolVelocity, false, kHostToolVelocityBytes, FrameFormat::pvg, "APP",
     sig::kHostToolVelocity.data(), count_of(sig::kHostToolVelocity),
     "Tool telemetry (teaching): the tool point's velocity, with each tool position frame"},
    {"HOST_COUNTER", id::kHostCounter, false, kHostCounterBytes, FrameFormat::pvg, "APP", sig::kHostCounter.data(),
     count_of(sig::kHostCounter), "A fault counter, on request"},
    {"HOST_EVENT", id::kHostEvent, false, kHostEventBytes, FrameFormat::pvg, "APP", sig::kHostEvent.data(),
     count_of(sig::kHostEvent), "Event: 1 task complete (a guide's phase passed 0.9), 2 escape (soft mode, every weight low)"},
    {"HOST_ACK", id::kHostAck, false, kHostAckBytes, FrameFormat::pvg, "APP", sig::kHostAck.data(),
     count_of(sig::kHostAck), "Answer to a host command: 0 accepted, 1 unknown command, 2 bad argument, 3 not now"},
    {"SDO_REQUEST", id::kSdoRequestBase, true, kRecordBytes<SdoPayload>, FrameFormat::classic, "APP",
     sig::kSdo.data(), count_of(sig::kSdo), "Expedited SDO, client to server"},
    {"HEARTBEAT", id::kHeartbeatBase, true, kRecordBytes<HeartbeatPayload>, FrameFormat::classic, "DRIVE",
     sig::kHeartbeat.data(), count_of(sig::kHeartbeat),
     "NMT state: 0 boot-up, 4 stopped, 5 operational, 127 pre-operational"},
};

inline constexpr int kMessageCount = static_cast<int>(sizeof kMessages / sizeof kMessages[0]);

// The cyclic frames of the standard profile (standard_pdo.hpp) as its drives are
// configured by default: no E2E header, on fd one shared command frame. Each replaces the
// row of kMessages with its identifier (in_profile); the E2E variant is not tabled.
inline constexpr MessageSpec kStandardCyclicMessages[] = {
    {"FEEDBACK", id::kTpdo1Base, true, kRecordBytes<StandardFeedback>, FrameFormat::pvg, "DRIVE",
     sig::kStandardFeedback.data(), count_of(sig::kStandardFeedback),
     "TPDO1 (0x1A00: 6041, 6064, 606C, 6077). FD profile: 12 bytes as here. Classic profile: the first 6 bytes"},
    {"COMMAND", id::kCommandFd, false, 0, FrameFormat::fd_profile_only, "APP", sig::kStandardCommandShared.data(),
     count_of(sig::kStandardCommandShared),
     "RPDO1 of every drive on one frame (0x1600: n-1 dummy slots, 6040, 6071); drive n at bytes 4(n-1) (FD profile)"},
    {"COMMAND", id::kRpdo1Base, true, kRecordBytes<DriveCommand>, FrameFormat::classic_profile_only, "APP",
     sig::kStandardCommand.data(), count_of(sig::kStandardCommand), "RPDO1 of one drive (0x1600: 6040, 6071; classic profile)"},
    {"VELOCITY", id::kTpdo2Base, true, kRecordBytes<FeedbackVelocityTorque>, FrameFormat::classic_profile_only, "DRIVE",
     sig::kStandardVelocityTorque.data(), count_of(sig::kStandardVelocityTorque),
     "TPDO2 (0x1A01: 606C, 6077; classic profile)"},
};

// The row a message has on a cyclic profile: the standard profile's cyclic frames
// replace pvg-e2e's of the same identifier; every other row is shared.
constexpr const MessageSpec& in_profile(const MessageSpec& m, CyclicProfile c) noexcept {
  if (c == CyclicProfile::standard) {
    for (const MessageSpec& s : kStandardCyclicMessages) {
      if (s.id == m.id && s.per_node == m.per_node) return s;
    }
  }
  return m;
}

// The payload length of a message on a profile for `drives` drives (0: not on it).
constexpr std::uint8_t message_length(const MessageSpec& m, BusProfile p, int drives,
                                      CyclicProfile c = CyclicProfile::pvg_e2e) noexcept {
  if (m.format == FrameFormat::fd_profile_only && p != BusProfile::fd) return 0;
  if (m.format == FrameFormat::classic_profile_only && p != BusProfile::classic) return 0;
  if (m.id == id::kCommandFd && !m.per_node) {
    return hal::fd_length_for(c == CyclicProfile::standard ? shared_command_payload_bytes(drives, false)
                                                           : fd_command_payload_bytes(drives));
  }
  if (m.id == id::kTpdo1Base && p == BusProfile::classic) {
    return c == CyclicProfile::standard ? kRecordBytes<FeedbackStatusPosition> : kClassicFeedback1Bytes;
  }
  const bool fd = m.format == FrameFormat::fd_profile_only || (m.format == FrameFormat::pvg && p == BusProfile::fd);
  return fd ? hal::fd_length_for(m.bytes) : m.bytes;
}

constexpr bool message_is_fd(const MessageSpec& m, BusProfile p) noexcept {
  return m.format == FrameFormat::fd_profile_only || (m.format == FrameFormat::pvg && p == BusProfile::fd);
}

}  // namespace pvg::can
