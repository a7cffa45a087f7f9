// The fixed PDO mapping of the cyclic exchange (CiA 402 cyclic synchronous torque).
// Every frame starts with the E2E header [crc][counter]; the counter is the SYNC
// counter of the cycle the frame belongs to, so a frame from another cycle is seen.
//
//   command, fd       0x200        [crc][ctr] then per drive slot i = node−1:
//                                  controlword 0x6040 u16, target torque 0x6071 i16 [‰ of
//                                  rated torque]; padded with zeros to an FD length
//   command, classic  0x200+node   [crc][ctr][controlword u16][target torque i16]  6 bytes
//   feedback, fd      0x180+node   [crc][ctr][statusword 0x6041 u16][position actual
//                                  0x6064 i32 [counts]][velocity actual 0x606C i32
//                                  [counts/s]]                                     12 bytes
//   feedback, classic 0x180+node   [crc][ctr][statusword u16][position i32]         8 bytes
//                     0x280+node   [crc][ctr][velocity i32]                         6 bytes
#pragma once

#include <cstdint>

#include "pvg/can/bytes.hpp"
#include "pvg/can/e2e.hpp"
#include "pvg/can/ids.hpp"
#include "pvg/can/profile.hpp"

namespace pvg::can {

struct DriveCommand {
  std::uint16_t controlword = 0;
  std::int16_t torque_permille = 0;  // target torque [‰ of the drive's rated torque]
};

struct DriveFeedback {
  std::uint16_t statusword = 0;
  std::int32_t position_counts = 0;        // [encoder counts]
  std::int32_t velocity_counts_per_s = 0;  // [counts/s]
};

inline constexpr std::uint8_t kCommandSlotBytes = 4;
inline constexpr std::uint8_t kClassicCommandBytes = 6;
inline constexpr std::uint8_t kFdFeedbackBytes = 12;
inline constexpr std::uint8_t kClassicFeedback1Bytes = 8;
inline constexpr std::uint8_t kClassicFeedback2Bytes = 6;

constexpr std::uint8_t fd_command_payload_bytes(int drives) noexcept {
  return static_cast<std::uint8_t>(kE2eHeaderBytes + kCommandSlotBytes * drives);
}

// ---- command ----

// FD: all drives in one frame (drives ≤ kMaxDrives).
inline hal::CanFrame encode_fd_command(std::uint8_t counter, const DriveCommand* cmds, int drives) noexcept {
  hal::CanFrame f = pvg_frame(BusProfile::fd, id::kCommandFd, fd_command_payload_bytes(drives));
  for (int i = 0; i < drives; ++i) {
    const std::size_t at = kE2eHeaderBytes + kCommandSlotBytes * static_cast<std::size_t>(i);
    put_u16(f.data, at, cmds[i].controlword);
    put_i16(f.data, at + 2, cmds[i].torque_permille);
  }
  e2e_protect(f, counter);
  return f;
}

inline hal::CanFrame encode_classic_command(NodeId node, std::uint8_t counter, const DriveCommand& cmd) noexcept {
  hal::CanFrame f = pvg_frame(BusProfile::classic, id::rpdo1(node), kClassicCommandBytes);
  put_u16(f.data, 2, cmd.controlword);
  put_i16(f.data, 4, cmd.torque_permille);
  e2e_protect(f, counter);
  return f;
}

enum class PdoDecode : std::uint8_t {
  ok = 0,
  not_mine,      // another identifier: not this PDO (or not this node's)
  wrong_format,  // right identifier, wrong length or frame format
  wrong_crc,     // E2E CRC mismatch: corrupted, masquerading or misaddressed
};

// Drive side: this node's command, from the frame the profile uses. `counter` is set
// whenever the CRC is good.
inline PdoDecode decode_command(const hal::CanFrame& f, BusProfile p, NodeId node, int drives,
                                DriveCommand& cmd, std::uint8_t& counter) noexcept {
  std::size_t at = 2;
  if (p == BusProfile::fd) {
    if (f.id != id::kCommandFd) return PdoDecode::not_mine;
    if (!has_pvg_format(f, p, fd_command_payload_bytes(drives)) || node < 1 || node > drives) {
      return PdoDecode::wrong_format;
    }
    at = kE2eHeaderBytes + kCommandSlotBytes * static_cast<std::size_t>(node - 1);
  } else {
    if (f.id != id::rpdo1(node)) return PdoDecode::not_mine;
    if (!has_pvg_format(f, p, kClassicCommandBytes)) return PdoDecode::wrong_format;
  }
  if (!e2e_crc_ok(f)) return PdoDecode::wrong_crc;
  counter = e2e_counter(f);
  cmd.controlword = get_u16(f.data, at);
  cmd.torque_permille = get_i16(f.data, at + 2);
  return PdoDecode::ok;
}

// ---- feedback ----

// What one feedback frame carried (classic splits a drive's feedback over two frames).
enum FeedbackPart : std::uint8_t {
  kStatusAndPosition = 1u << 0,
  kVelocity = 1u << 1,
  kAllFeedback = kStatusAndPosition | kVelocity,
};

// The frames a drive sends per SYNC; `count` is 1 (fd) or 2 (classic).
struct FeedbackFrames {
  hal::CanFrame frames[2];
  int count = 0;
};

inline FeedbackFrames encode_feedback(BusProfile p, NodeId node, std::uint8_t counter, const DriveFeedback& fb) noexcept {
  FeedbackFrames out;
  if (p == BusProfile::fd) {
    hal::CanFrame f = pvg_frame(p, id::tpdo1(node), kFdFeedbackBytes);
    put_u16(f.data, 2, fb.statusword);
    put_i32(f.data, 4, fb.position_counts);
    put_i32(f.data, 8, fb.velocity_counts_per_s);
    e2e_protect(f, counter);
    out.frames[0] = f;
    out.count = 1;
    return out;
  }
  hal::CanFrame a = pvg_frame(p, id::tpdo1(node), kClassicFeedback1Bytes);
  put_u16(a.data, 2, fb.statusword);
  put_i32(a.data, 4, fb.position_counts);
  e2e_protect(a, counter);
  hal::CanFrame b = pvg_frame(p, id::tpdo2(node), kClassicFeedback2Bytes);
  put_i32(b.data, 2, fb.velocity_counts_per_s);
  e2e_protect(b, counter);
  out.frames[0] = a;
  out.frames[1] = b;
  out.count = 2;
  return out;
}

struct FeedbackPiece {
  NodeId node = 0;
  std::uint8_t counter = 0;
  std::uint8_t parts = 0;  // FeedbackPart bits this frame carried
  DriveFeedback values{};  // only the fields of `parts` are meaningful
};

// Master side. `not_mine` for identifiers outside the feedback ranges of nodes
// 1..drives; the node is reported for every other result.
inline PdoDecode decode_feedback(const hal::CanFrame& f, BusProfile p, int drives, FeedbackPiece& out) noexcept {
  const NodeId n1 = id::node_of(f.id, id::kTpdo1Base);
  const NodeId n2 = p == BusProfile::classic ? id::node_of(f.id, id::kTpdo2Base) : NodeId{0};
  const NodeId node = n1 != 0 ? n1 : n2;
  if (node == 0 || node > drives || f.extended) return PdoDecode::not_mine;
  out.node = node;
  const bool first = n1 != 0;
  const std::uint8_t want = p == BusProfile::fd ? kFdFeedbackBytes
                            : first             ? kClassicFeedback1Bytes
                                                : kClassicFeedback2Bytes;
  if (!has_pvg_format(f, p, want)) return PdoDecode::wrong_format;
  if (!e2e_crc_ok(f)) return PdoDecode::wrong_crc;
  out.counter = e2e_counter(f);
  if (p == BusProfile::fd) {
    out.parts = kAllFeedback;
    out.values.statusword = get_u16(f.data, 2);
    out.values.position_counts = get_i32(f.data, 4);
    out.values.velocity_counts_per_s = get_i32(f.data, 8);
  } else if (first) {
    out.parts = kStatusAndPosition;
    out.values.statusword = get_u16(f.data, 2);
    out.values.position_counts = get_i32(f.data, 4);
  } else {
    out.parts = kVelocity;
    out.values.velocity_counts_per_s = get_i32(f.data, 2);
  }
  return PdoDecode::ok;
}

}  // namespace pvg::can
