// The host link: pvg frames between the controller and a PC on the same bus, all
// E2E protected ([crc][counter] first). Host → app commands carry the host's sequence
// number as the counter; the app ignores a command whose counter repeats the last one.
//
//   0x680 command  host→app  [crc][seq][command][argument]                        4 bytes
//   0x698 ack      app→host  [crc][ctr][seq][command][result]                     5 bytes
//   0x690 status   app→host  [crc][ctr][state][mode][flags][fault][guides][drives] 8 bytes
//   0x691 force    app→host  [crc][ctr][Fx i16][Fy i16][Fz i16]  [0.01 N]         8 bytes
//   0x692 guide    app→host  [crc][ctr][guide][phase u16][weight u16] [1e-4]      7 bytes
//   0x696 counter  app→host  [crc][ctr][counter kind][value u32]                  7 bytes
//   0x697 event    app→host  [crc][ctr][event][guide][phase u16 1e-4]             6 bytes
// Status, force and one guide frame per loaded guide are the telemetry, sent at a
// decimated rate; counters on request; events and acks as they happen.
#pragma once

#include <cstdint>

#include "pvg/app/status_codes.hpp"
#include "pvg/can/bytes.hpp"
#include "pvg/can/e2e.hpp"
#include "pvg/can/ids.hpp"
#include "pvg/can/profile.hpp"

namespace pvg::can {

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

enum class HostEvent : std::uint8_t { task_complete = 1 };

namespace status_flag {
inline constexpr std::uint8_t kDrivesEnabled = 1u << 0;  // every drive Operation Enabled
inline constexpr std::uint8_t kDegraded = 1u << 1;       // holding or ramping after missing feedback
inline constexpr std::uint8_t kFaultLatched = 1u << 2;
inline constexpr std::uint8_t kErrorPassive = 1u << 3;   // the master's controller is error-passive
}  // namespace status_flag

inline constexpr std::uint8_t kAllCounters = 0xFF;
inline constexpr std::uint8_t kHostCommandBytes = 4;
inline constexpr std::uint8_t kHostAckBytes = 5;
inline constexpr std::uint8_t kHostStatusBytes = 8;
inline constexpr std::uint8_t kHostForceBytes = 8;
inline constexpr std::uint8_t kHostGuideBytes = 7;
inline constexpr std::uint8_t kHostCounterBytes = 7;
inline constexpr std::uint8_t kHostEventBytes = 6;
inline constexpr double kForceUnitN = 0.01;   // force fields [0.01 N]
inline constexpr double kFractionUnit = 1e-4;  // phase and weight fields [1e-4]

struct HostCommand {
  std::uint8_t sequence = 0;
  HostCommandKind kind = HostCommandKind::set_mode;
  std::uint8_t argument = 0;
};

struct HostStatus {
  app::AppState state = app::AppState::booting;
  std::uint8_t mode = 0;
  std::uint8_t flags = 0;
  app::FaultCause fault = app::FaultCause::none;
  std::uint8_t guides = 0;
  std::uint8_t drives_enabled = 0;  // bit i: drive of node i+1 in Operation Enabled (first 8)
};

struct HostForce {
  std::int16_t force_centi_n[3] = {0, 0, 0};  // F_res [0.01 N]
};

struct HostGuide {
  std::uint8_t guide = 0;
  std::uint16_t phase = 0;   // [1e-4]
  std::uint16_t weight = 0;  // [1e-4]
};

struct HostCounterValue {
  std::uint8_t kind = 0;
  std::uint32_t value = 0;
};

struct HostEventMessage {
  HostEvent event = HostEvent::task_complete;
  std::uint8_t guide = 0;
  std::uint16_t phase = 0;  // [1e-4]
};

inline hal::CanFrame encode_host_command(BusProfile p, const HostCommand& c) noexcept {
  hal::CanFrame f = pvg_frame(p, id::kHostCommand, kHostCommandBytes);
  f.data[2] = static_cast<std::uint8_t>(c.kind);
  f.data[3] = c.argument;
  e2e_protect(f, c.sequence);
  return f;
}

enum class HostDecode : std::uint8_t { ok, not_mine, wrong_format, wrong_crc };

inline HostDecode decode_host_command(const hal::CanFrame& f, BusProfile p, HostCommand& c) noexcept {
  if (f.id != id::kHostCommand || f.extended) return HostDecode::not_mine;
  if (!has_pvg_format(f, p, kHostCommandBytes)) return HostDecode::wrong_format;
  if (!e2e_crc_ok(f)) return HostDecode::wrong_crc;
  c.sequence = e2e_counter(f);
  c.kind = static_cast<HostCommandKind>(f.data[2]);
  c.argument = f.data[3];
  return HostDecode::ok;
}

inline hal::CanFrame encode_host_ack(BusProfile p, std::uint8_t counter, const HostCommand& c, HostResult r) noexcept {
  hal::CanFrame f = pvg_frame(p, id::kHostAck, kHostAckBytes);
  f.data[2] = c.sequence;
  f.data[3] = static_cast<std::uint8_t>(c.kind);
  f.data[4] = static_cast<std::uint8_t>(r);
  e2e_protect(f, counter);
  return f;
}

inline hal::CanFrame encode_host_status(BusProfile p, std::uint8_t counter, const HostStatus& s) noexcept {
  hal::CanFrame f = pvg_frame(p, id::kHostStatus, kHostStatusBytes);
  f.data[2] = static_cast<std::uint8_t>(s.state);
  f.data[3] = s.mode;
  f.data[4] = s.flags;
  f.data[5] = static_cast<std::uint8_t>(s.fault);
  f.data[6] = s.guides;
  f.data[7] = s.drives_enabled;
  e2e_protect(f, counter);
  return f;
}

inline hal::CanFrame encode_host_force(BusProfile p, std::uint8_t counter, const HostForce& m) noexcept {
  hal::CanFrame f = pvg_frame(p, id::kHostForce, kHostForceBytes);
  for (std::size_t a = 0; a < 3; ++a) put_i16(f.data, 2 + 2 * a, m.force_centi_n[a]);
  e2e_protect(f, counter);
  return f;
}

inline hal::CanFrame encode_host_guide(BusProfile p, std::uint8_t counter, const HostGuide& g) noexcept {
  hal::CanFrame f = pvg_frame(p, id::kHostGuide, kHostGuideBytes);
  f.data[2] = g.guide;
  put_u16(f.data, 3, g.phase);
  put_u16(f.data, 5, g.weight);
  e2e_protect(f, counter);
  return f;
}

inline hal::CanFrame encode_host_counter(BusProfile p, std::uint8_t counter, const HostCounterValue& v) noexcept {
  hal::CanFrame f = pvg_frame(p, id::kHostCounter, kHostCounterBytes);
  f.data[2] = v.kind;
  put_u32(f.data, 3, v.value);
  e2e_protect(f, counter);
  return f;
}

inline hal::CanFrame encode_host_event(BusProfile p, std::uint8_t counter, const HostEventMessage& e) noexcept {
  hal::CanFrame f = pvg_frame(p, id::kHostEvent, kHostEventBytes);
  f.data[2] = static_cast<std::uint8_t>(e.event);
  f.data[3] = e.guide;
  put_u16(f.data, 4, e.phase);
  e2e_protect(f, counter);
  return f;
}

// Host side decoders (the PC tools and tests read the app's frames with these).
inline HostDecode check_host_frame(const hal::CanFrame& f, BusProfile p, std::uint32_t can_id, std::uint8_t bytes) noexcept {
  if (f.id != can_id || f.extended) return HostDecode::not_mine;
  if (!has_pvg_format(f, p, bytes)) return HostDecode::wrong_format;
  return e2e_crc_ok(f) ? HostDecode::ok : HostDecode::wrong_crc;
}

inline HostDecode decode_host_status(const hal::CanFrame& f, BusProfile p, HostStatus& s) noexcept {
  const HostDecode d = check_host_frame(f, p, id::kHostStatus, kHostStatusBytes);
  if (d != HostDecode::ok) return d;
  s.state = static_cast<app::AppState>(f.data[2]);
  s.mode = f.data[3];
  s.flags = f.data[4];
  s.fault = static_cast<app::FaultCause>(f.data[5]);
  s.guides = f.data[6];
  s.drives_enabled = f.data[7];
  return d;
}

inline HostDecode decode_host_force(const hal::CanFrame& f, BusProfile p, HostForce& m) noexcept {
  const HostDecode d = check_host_frame(f, p, id::kHostForce, kHostForceBytes);
  if (d != HostDecode::ok) return d;
  for (std::size_t a = 0; a < 3; ++a) m.force_centi_n[a] = get_i16(f.data, 2 + 2 * a);
  return d;
}

inline HostDecode decode_host_guide(const hal::CanFrame& f, BusProfile p, HostGuide& g) noexcept {
  const HostDecode d = check_host_frame(f, p, id::kHostGuide, kHostGuideBytes);
  if (d != HostDecode::ok) return d;
  g.guide = f.data[2];
  g.phase = get_u16(f.data, 3);
  g.weight = get_u16(f.data, 5);
  return d;
}

inline HostDecode decode_host_counter(const hal::CanFrame& f, BusProfile p, HostCounterValue& v) noexcept {
  const HostDecode d = check_host_frame(f, p, id::kHostCounter, kHostCounterBytes);
  if (d != HostDecode::ok) return d;
  v.kind = f.data[2];
  v.value = get_u32(f.data, 3);
  return d;
}

inline HostDecode decode_host_event(const hal::CanFrame& f, BusProfile p, HostEventMessage& e) noexcept {
  const HostDecode d = check_host_frame(f, p, id::kHostEvent, kHostEventBytes);
  if (d != HostDecode::ok) return d;
  e.event = static_cast<HostEvent>(f.data[2]);
  e.guide = f.data[3];
  e.phase = get_u16(f.data, 4);
  return d;
}

inline HostDecode decode_host_ack(const hal::CanFrame& f, BusProfile p, HostCommand& c, HostResult& r) noexcept {
  const HostDecode d = check_host_frame(f, p, id::kHostAck, kHostAckBytes);
  if (d != HostDecode::ok) return d;
  c.sequence = f.data[2];
  c.kind = static_cast<HostCommandKind>(f.data[3]);
  r = static_cast<HostResult>(f.data[4]);
  return d;
}

}  // namespace pvg::can
