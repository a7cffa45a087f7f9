// The host link: pvg frames between the controller and a PC on the same bus, all E2E
// protected ([CRC][counter] first, then the body record of payloads.hpp). Host → app
// commands carry the host's sequence number as the counter; the app ignores a command
// whose counter repeats the last one.
//
//   0x680 command  host→app  HostCommandBody (E2E counter: the host's sequence)
//   0x698 ack      app→host  HostAckBody
//   0x690 status   app→host  HostStatus
//   0x691 force    app→host  HostForce
//   0x692 guide    app→host  HostGuide
//   0x693 tool     app→host  HostToolPosition
//   0x694 tool v   app→host  HostToolVelocity
//   0x696 counter  app→host  HostCounterValue
//   0x697 event    app→host  HostEventMessage
// Status, force and one guide frame per loaded guide are the telemetry, sent at a
// decimated rate; the tool frames at their own rate when the app is set up for teaching
// (AppConfig::tool_telemetry_hz); counters on request; events and acks as they happen. Byte offsets:
// the records; docs/can-protocol.md's frame table is generated from them.
#pragma once

#include <cstdint>

#include "pvg/can/e2e.hpp"
#include "pvg/can/frame_io.hpp"
#include "pvg/can/ids.hpp"
#include "pvg/can/payloads.hpp"
#include "pvg/can/profile.hpp"

namespace pvg::can {

namespace status_flag {
inline constexpr std::uint8_t kDrivesEnabled = 1u << 0;  // every drive Operation Enabled
inline constexpr std::uint8_t kDegraded = 1u << 1;       // holding or ramping after missing feedback
inline constexpr std::uint8_t kFaultLatched = 1u << 2;
inline constexpr std::uint8_t kErrorPassive = 1u << 3;   // the master's controller is error-passive
}  // namespace status_flag

inline constexpr std::uint8_t kAllCounters = 0xFF;
inline constexpr std::uint8_t kHostCommandBytes = kPvgPayloadBytes<HostCommandBody>;
inline constexpr std::uint8_t kHostAckBytes = kPvgPayloadBytes<HostAckBody>;
inline constexpr std::uint8_t kHostStatusBytes = kPvgPayloadBytes<HostStatus>;
inline constexpr std::uint8_t kHostForceBytes = kPvgPayloadBytes<HostForce>;
inline constexpr std::uint8_t kHostGuideBytes = kPvgPayloadBytes<HostGuide>;
inline constexpr std::uint8_t kHostToolPositionBytes = kPvgPayloadBytes<HostToolPosition>;
inline constexpr std::uint8_t kHostToolVelocityBytes = kPvgPayloadBytes<HostToolVelocity>;
inline constexpr std::uint8_t kHostCounterBytes = kPvgPayloadBytes<HostCounterValue>;
inline constexpr std::uint8_t kHostEventBytes = kPvgPayloadBytes<HostEventMessage>;

// A decoded host command: its sequence number (the E2E counter) and its body.
struct HostCommand {
  std::uint8_t sequence = 0;
  HostCommandKind kind = HostCommandKind::set_mode;
  std::uint8_t argument = 0;
};

enum class HostDecode : std::uint8_t { ok, not_mine, wrong_format, wrong_crc };

inline hal::CanFrame encode_host_command(BusProfile p, const HostCommand& c) noexcept {
  return encode_pvg(p, id::kHostCommand, c.sequence, HostCommandBody{c.kind, c.argument});
}

// The checks every host-link frame passes before its body is read.
inline HostDecode check_host_frame(const hal::CanFrame& f, BusProfile p, std::uint32_t can_id, std::uint8_t bytes) noexcept {
  if (f.id != can_id || f.extended) return HostDecode::not_mine;
  if (!has_pvg_format(f, p, bytes)) return HostDecode::wrong_format;
  return e2e_crc_ok(f) ? HostDecode::ok : HostDecode::wrong_crc;
}

inline HostDecode decode_host_command(const hal::CanFrame& f, BusProfile p, HostCommand& c) noexcept {
  const HostDecode d = check_host_frame(f, p, id::kHostCommand, kHostCommandBytes);
  if (d != HostDecode::ok) return d;
  const auto body = get_record<HostCommandBody>(f, kE2eHeaderBytes);
  c = {e2e_counter(f), body.kind, body.argument};
  return d;
}

inline hal::CanFrame encode_host_ack(BusProfile p, std::uint8_t counter, const HostCommand& c, HostResult r) noexcept {
  return encode_pvg(p, id::kHostAck, counter, HostAckBody{c.sequence, c.kind, r});
}

inline hal::CanFrame encode_host_status(BusProfile p, std::uint8_t counter, const HostStatus& s) noexcept {
  return encode_pvg(p, id::kHostStatus, counter, s);
}

inline hal::CanFrame encode_host_force(BusProfile p, std::uint8_t counter, const HostForce& m) noexcept {
  return encode_pvg(p, id::kHostForce, counter, m);
}

inline hal::CanFrame encode_host_guide(BusProfile p, std::uint8_t counter, const HostGuide& g) noexcept {
  return encode_pvg(p, id::kHostGuide, counter, g);
}

inline hal::CanFrame encode_host_tool_position(BusProfile p, std::uint8_t counter, const HostToolPosition& m) noexcept {
  return encode_pvg(p, id::kHostToolPosition, counter, m);
}

inline hal::CanFrame encode_host_tool_velocity(BusProfile p, std::uint8_t counter, const HostToolVelocity& m) noexcept {
  return encode_pvg(p, id::kHostToolVelocity, counter, m);
}

inline hal::CanFrame encode_host_counter(BusProfile p, std::uint8_t counter, const HostCounterValue& v) noexcept {
  return encode_pvg(p, id::kHostCounter, counter, v);
}

inline hal::CanFrame encode_host_event(BusProfile p, std::uint8_t counter, const HostEventMessage& e) noexcept {
  return encode_pvg(p, id::kHostEvent, counter, e);
}

// Host side decoders (the PC tools and tests read the app's frames with these).
template <wire::Record Body>
HostDecode decode_host_body(const hal::CanFrame& f, BusProfile p, std::uint32_t can_id, Body& body) noexcept {
  const HostDecode d = check_host_frame(f, p, can_id, kPvgPayloadBytes<Body>);
  if (d == HostDecode::ok) body = get_record<Body>(f, kE2eHeaderBytes);
  return d;
}

inline HostDecode decode_host_status(const hal::CanFrame& f, BusProfile p, HostStatus& s) noexcept {
  return decode_host_body(f, p, id::kHostStatus, s);
}

inline HostDecode decode_host_force(const hal::CanFrame& f, BusProfile p, HostForce& m) noexcept {
  return decode_host_body(f, p, id::kHostForce, m);
}

inline HostDecode decode_host_guide(const hal::CanFrame& f, BusProfile p, HostGuide& g) noexcept {
  return decode_host_body(f, p, id::kHostGuide, g);
}

inline HostDecode decode_host_tool_position(const hal::CanFrame& f, BusProfile p, HostToolPosition& m) noexcept {
  return decode_host_body(f, p, id::kHostToolPosition, m);
}

inline HostDecode decode_host_tool_velocity(const hal::CanFrame& f, BusProfile p, HostToolVelocity& m) noexcept {
  return decode_host_body(f, p, id::kHostToolVelocity, m);
}

inline HostDecode decode_host_counter(const hal::CanFrame& f, BusProfile p, HostCounterValue& v) noexcept {
  return decode_host_body(f, p, id::kHostCounter, v);
}

inline HostDecode decode_host_event(const hal::CanFrame& f, BusProfile p, HostEventMessage& e) noexcept {
  return decode_host_body(f, p, id::kHostEvent, e);
}

inline HostDecode decode_host_ack(const hal::CanFrame& f, BusProfile p, HostCommand& c, HostResult& r) noexcept {
  HostAckBody body;
  const HostDecode d = decode_host_body(f, p, id::kHostAck, body);
  if (d == HostDecode::ok) {
    c.sequence = body.sequence;
    c.kind = body.kind;
    r = body.result;
  }
  return d;
}

}  // namespace pvg::can
