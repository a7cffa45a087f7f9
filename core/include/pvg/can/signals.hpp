// Every frame of the protocol described signal by signal: the source of docs/pvg.dbc
// (`pvg dbc`) and of generic decoders (candump checks). tests/can/dbc_test.cpp checks
// each entry against the encoders in this folder, so the table and the code agree.
// Offsets are in bytes from the start of the payload; all fields are little endian.
#pragma once

#include <cstdint>

#include "pvg/can/ids.hpp"
#include "pvg/can/host_link.hpp"
#include "pvg/can/pdo.hpp"

namespace pvg::can {

struct SignalSpec {
  const char* name;
  std::uint8_t start_byte;
  std::uint8_t bits;
  bool is_signed;
  double factor;
  const char* unit;
  std::uint8_t slot_stride = 0;  // > 0: repeated per drive slot, this many bytes apart
};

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
  std::uint8_t bytes;         // payload bytes (the FD command: for one drive, + 4 per drive)
  FrameFormat format;
  const char* sender;         // "APP", "DRIVE", "HOST"
  const SignalSpec* signals;
  int signal_count;
  const char* comment;
};

namespace sig {
inline constexpr SignalSpec kE2e[] = {{"CRC", 0, 8, false, 1, ""}, {"Counter", 1, 8, false, 1, ""}};
inline constexpr SignalSpec kNmt[] = {{"Command", 0, 8, false, 1, ""}, {"Node", 1, 8, false, 1, ""}};
inline constexpr SignalSpec kSync[] = {{"Counter", 0, 8, false, 1, ""}};
inline constexpr SignalSpec kEmcy[] = {
    {"ErrorCode", 0, 16, false, 1, ""}, {"ErrorRegister", 2, 8, false, 1, ""}, {"Vendor", 3, 40, false, 1, ""}};
inline constexpr SignalSpec kFeedbackFd[] = {{"CRC", 0, 8, false, 1, ""},
                                             {"Counter", 1, 8, false, 1, ""},
                                             {"Statusword", 2, 16, false, 1, ""},
                                             {"Position", 4, 32, true, 1, "counts"},
                                             {"Velocity", 8, 32, true, 1, "counts/s"}};
inline constexpr SignalSpec kCommandFd[] = {{"CRC", 0, 8, false, 1, ""},
                                            {"Counter", 1, 8, false, 1, ""},
                                            {"Controlword", 2, 16, false, 1, "", 4},
                                            {"TargetTorque", 4, 16, true, 1, "permille", 4}};
inline constexpr SignalSpec kCommandClassic[] = {{"CRC", 0, 8, false, 1, ""},
                                                 {"Counter", 1, 8, false, 1, ""},
                                                 {"Controlword", 2, 16, false, 1, ""},
                                                 {"TargetTorque", 4, 16, true, 1, "permille"}};
inline constexpr SignalSpec kVelocityClassic[] = {
    {"CRC", 0, 8, false, 1, ""}, {"Counter", 1, 8, false, 1, ""}, {"Velocity", 2, 32, true, 1, "counts/s"}};
inline constexpr SignalSpec kSdo[] = {{"CommandSpecifier", 0, 8, false, 1, ""},
                                      {"Index", 1, 16, false, 1, ""},
                                      {"Subindex", 3, 8, false, 1, ""},
                                      {"Data", 4, 32, false, 1, ""}};
inline constexpr SignalSpec kHeartbeat[] = {{"State", 0, 8, false, 1, ""}};
inline constexpr SignalSpec kHostCommand[] = {{"CRC", 0, 8, false, 1, ""},
                                              {"Sequence", 1, 8, false, 1, ""},
                                              {"Command", 2, 8, false, 1, ""},
                                              {"Argument", 3, 8, false, 1, ""}};
inline constexpr SignalSpec kHostAck[] = {{"CRC", 0, 8, false, 1, ""},     {"Counter", 1, 8, false, 1, ""},
                                          {"Sequence", 2, 8, false, 1, ""}, {"Command", 3, 8, false, 1, ""},
                                          {"Result", 4, 8, false, 1, ""}};
inline constexpr SignalSpec kHostStatus[] = {{"CRC", 0, 8, false, 1, ""},         {"Counter", 1, 8, false, 1, ""},
                                             {"State", 2, 8, false, 1, ""},       {"Mode", 3, 8, false, 1, ""},
                                             {"Flags", 4, 8, false, 1, ""},       {"Fault", 5, 8, false, 1, ""},
                                             {"Guides", 6, 8, false, 1, ""},      {"DrivesEnabled", 7, 8, false, 1, ""}};
inline constexpr SignalSpec kHostForce[] = {{"CRC", 0, 8, false, 1, ""},
                                            {"Counter", 1, 8, false, 1, ""},
                                            {"ForceX", 2, 16, true, 0.01, "N"},
                                            {"ForceY", 4, 16, true, 0.01, "N"},
                                            {"ForceZ", 6, 16, true, 0.01, "N"}};
inline constexpr SignalSpec kHostGuide[] = {{"CRC", 0, 8, false, 1, ""},
                                            {"Counter", 1, 8, false, 1, ""},
                                            {"Guide", 2, 8, false, 1, ""},
                                            {"Phase", 3, 16, false, 0.0001, ""},
                                            {"Weight", 5, 16, false, 0.0001, ""}};
inline constexpr SignalSpec kHostCounter[] = {{"CRC", 0, 8, false, 1, ""},
                                              {"Counter", 1, 8, false, 1, ""},
                                              {"Kind", 2, 8, false, 1, ""},
                                              {"Value", 3, 32, false, 1, ""}};
inline constexpr SignalSpec kHostEvent[] = {{"CRC", 0, 8, false, 1, ""},
                                            {"Counter", 1, 8, false, 1, ""},
                                            {"Event", 2, 8, false, 1, ""},
                                            {"Guide", 3, 8, false, 1, ""},
                                            {"Phase", 4, 16, false, 0.0001, ""}};
}  // namespace sig

template <std::size_t N>
constexpr int count_of(const SignalSpec (&)[N]) noexcept {
  return static_cast<int>(N);
}

inline constexpr MessageSpec kMessages[] = {
    {"NMT", id::kNmt, false, 2, FrameFormat::classic, "APP", sig::kNmt, count_of(sig::kNmt),
     "NMT command: 1 start, 2 stop, 128 pre-operational, 129 reset node, 130 reset communication; node 0 = all"},
    {"SYNC", id::kSync, false, 1, FrameFormat::classic, "APP", sig::kSync, count_of(sig::kSync),
     "SYNC with counter 1..240; the counter of every cyclic PDO of the cycle"},
    {"EMCY", id::kEmcyBase, true, 8, FrameFormat::classic, "DRIVE", sig::kEmcy, count_of(sig::kEmcy),
     "Emergency: CiA 301 error code, error register, vendor bytes"},
    {"FEEDBACK", id::kTpdo1Base, true, kFdFeedbackBytes, FrameFormat::pvg, "DRIVE", sig::kFeedbackFd,
     count_of(sig::kFeedbackFd),
     "TPDO1, E2E protected. FD profile: 12 bytes as here. Classic profile: the first 8 bytes (no Velocity)"},
    {"COMMAND", id::kCommandFd, false, kE2eHeaderBytes, FrameFormat::fd_profile_only, "APP", sig::kCommandFd,
     count_of(sig::kCommandFd), "All drives' commands, E2E protected; drive n at bytes 2+4(n-1) (FD profile)"},
    {"COMMAND", id::kRpdo1Base, true, kClassicCommandBytes, FrameFormat::classic_profile_only, "APP",
     sig::kCommandClassic, count_of(sig::kCommandClassic), "RPDO1 of one drive, E2E protected (classic profile)"},
    {"VELOCITY", id::kTpdo2Base, true, kClassicFeedback2Bytes, FrameFormat::classic_profile_only, "DRIVE",
     sig::kVelocityClassic, count_of(sig::kVelocityClassic), "TPDO2: velocity actual, E2E protected (classic profile)"},
    {"SDO_RESPONSE", id::kSdoResponseBase, true, 8, FrameFormat::classic, "DRIVE", sig::kSdo, count_of(sig::kSdo),
     "Expedited SDO, server to client"},
    {"HOST_COMMAND", id::kHostCommand, false, kHostCommandBytes, FrameFormat::pvg, "HOST", sig::kHostCommand,
     count_of(sig::kHostCommand), "Host command: 1 set mode (0 zero, 1 soft, 2 hard), 2 enable, 3 disable, 4 read counter"},
    {"HOST_STATUS", id::kHostStatus, false, kHostStatusBytes, FrameFormat::pvg, "APP", sig::kHostStatus,
     count_of(sig::kHostStatus), "Telemetry: app state, mode, flags, latched fault, guide count, drives enabled"},
    {"HOST_FORCE", id::kHostForce, false, kHostForceBytes, FrameFormat::pvg, "APP", sig::kHostForce,
     count_of(sig::kHostForce), "Telemetry: resultant guide force"},
    {"HOST_GUIDE", id::kHostGuide, false, kHostGuideBytes, FrameFormat::pvg, "APP", sig::kHostGuide,
     count_of(sig::kHostGuide), "Telemetry: one frame per guide, phase and weight"},
    {"HOST_COUNTER", id::kHostCounter, false, kHostCounterBytes, FrameFormat::pvg, "APP", sig::kHostCounter,
     count_of(sig::kHostCounter), "A fault counter, on request"},
    {"HOST_EVENT", id::kHostEvent, false, kHostEventBytes, FrameFormat::pvg, "APP", sig::kHostEvent,
     count_of(sig::kHostEvent), "Event: 1 task complete (a guide's phase passed 0.9)"},
    {"HOST_ACK", id::kHostAck, false, kHostAckBytes, FrameFormat::pvg, "APP", sig::kHostAck, count_of(sig::kHostAck),
     "Answer to a host command: 0 accepted, 1 unknown command, 2 bad argument, 3 not now"},
    {"SDO_REQUEST", id::kSdoRequestBase, true, 8, FrameFormat::classic, "APP", sig::kSdo, count_of(sig::kSdo),
     "Expedited SDO, client to server"},
    {"HEARTBEAT", id::kHeartbeatBase, true, 1, FrameFormat::classic, "DRIVE", sig::kHeartbeat, count_of(sig::kHeartbeat),
     "NMT state: 0 boot-up, 4 stopped, 5 operational, 127 pre-operational"},
};

inline constexpr int kMessageCount = static_cast<int>(sizeof kMessages / sizeof kMessages[0]);

// The payload length of a message on a profile for `drives` drives (0: not on it).
constexpr std::uint8_t message_length(const MessageSpec& m, BusProfile p, int drives) noexcept {
  if (m.format == FrameFormat::fd_profile_only && p != BusProfile::fd) return 0;
  if (m.format == FrameFormat::classic_profile_only && p != BusProfile::classic) return 0;
  if (m.id == id::kCommandFd && !m.per_node) return hal::fd_length_for(fd_command_payload_bytes(drives));
  if (m.id == id::kTpdo1Base && p == BusProfile::classic) return kClassicFeedback1Bytes;
  const bool fd = m.format == FrameFormat::fd_profile_only || (m.format == FrameFormat::pvg && p == BusProfile::fd);
  return fd ? hal::fd_length_for(m.bytes) : m.bytes;
}

constexpr bool message_is_fd(const MessageSpec& m, BusProfile p) noexcept {
  return m.format == FrameFormat::fd_profile_only || (m.format == FrameFormat::pvg && p == BusProfile::fd);
}

}  // namespace pvg::can
