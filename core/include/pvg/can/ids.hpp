// Every CAN identifier the protocol uses. CANopen's predefined connection set for the
// drive services; pvg's own frames in 0x680–0x6DF, which CiA 301 leaves free.
// Drive node ids are 1..kMaxDrives: joint j (0-based) is node j + 1.
#pragma once

#include <cstdint>

namespace pvg::can {

using NodeId = std::uint8_t;
inline constexpr NodeId kMaxDrives = 15;  // one FD command frame carries 15 drives' commands

namespace id {
inline constexpr std::uint32_t kNmt = 0x000;
inline constexpr std::uint32_t kSync = 0x080;
inline constexpr std::uint32_t kEmcyBase = 0x080;       // + node
inline constexpr std::uint32_t kTpdo1Base = 0x180;      // + node: drive feedback
inline constexpr std::uint32_t kCommandFd = 0x200;      // all drives' commands (FD profile)
inline constexpr std::uint32_t kRpdo1Base = 0x200;      // + node: one drive's command (classic)
inline constexpr std::uint32_t kTpdo2Base = 0x280;      // + node: velocity (classic profile)
inline constexpr std::uint32_t kSdoResponseBase = 0x580;  // + node: server → client
inline constexpr std::uint32_t kSdoRequestBase = 0x600;   // + node: client → server
inline constexpr std::uint32_t kHeartbeatBase = 0x700;    // + node

// Host link (pvg frames, E2E protected).
inline constexpr std::uint32_t kHostCommand = 0x680;    // host → app
inline constexpr std::uint32_t kHostStatus = 0x690;     // app → host, telemetry
inline constexpr std::uint32_t kHostForce = 0x691;      // app → host, telemetry
inline constexpr std::uint32_t kHostGuide = 0x692;      // app → host, telemetry, one per guide
inline constexpr std::uint32_t kHostToolPosition = 0x693;  // app → host, tool telemetry (teaching)
inline constexpr std::uint32_t kHostToolVelocity = 0x694;  // app → host, tool telemetry (teaching)
inline constexpr std::uint32_t kHostCounter = 0x696;    // app → host, on request
inline constexpr std::uint32_t kHostEvent = 0x697;      // app → host, on event
inline constexpr std::uint32_t kHostAck = 0x698;        // app → host, per command
// ISO-TP (isotp.hpp) between host and app: data of one direction and the other's flow
// control share an id; the lowest priority of pvg's frames (docs/can-protocol.md, "Transport").
inline constexpr std::uint32_t kIsoTpHostToApp = 0x6A0;  // host → app: data, FC for the app's data
inline constexpr std::uint32_t kIsoTpAppToHost = 0x6A1;  // app → host: data, FC for the host's data

constexpr std::uint32_t emcy(NodeId n) noexcept { return kEmcyBase + n; }
constexpr std::uint32_t tpdo1(NodeId n) noexcept { return kTpdo1Base + n; }
constexpr std::uint32_t rpdo1(NodeId n) noexcept { return kRpdo1Base + n; }
constexpr std::uint32_t tpdo2(NodeId n) noexcept { return kTpdo2Base + n; }
constexpr std::uint32_t sdo_response(NodeId n) noexcept { return kSdoResponseBase + n; }
constexpr std::uint32_t sdo_request(NodeId n) noexcept { return kSdoRequestBase + n; }
constexpr std::uint32_t heartbeat(NodeId n) noexcept { return kHeartbeatBase + n; }

// The node an identifier of `base + node` belongs to, or 0 when it is not in that range.
constexpr NodeId node_of(std::uint32_t can_id, std::uint32_t base) noexcept {
  return (can_id > base && can_id <= base + 0x7F) ? static_cast<NodeId>(can_id - base) : NodeId{0};
}
}  // namespace id

}  // namespace pvg::can
