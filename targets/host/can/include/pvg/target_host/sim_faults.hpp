// Fault injection on the simulated bus, one rule per IEC 61784-3 error class. A rule
// fires on frames with a given identifier that finish transmission at or after a given
// time, `count` times, and changes what the receivers get:
//   corruption      a payload byte XORed (as if damaged above the data link layer)
//   repetition      delivered, then delivered again `delay_ns` later
//   wrong_sequence  held back and delivered after the next frame with the same identifier
//   loss            not delivered
//   delay           delivered `delay_ns` late
//   insertion       an extra frame (`frame`) sent by an intruder node after the trigger
//   masquerade      like insertion: a non-safety payload sent under a safety identifier
//   addressing      delivered under identifier `new_id` (sent to the wrong node)
#pragma once

#include <cstdint>

#include "pvg/hal/can.hpp"

namespace pvg::target_host {

enum class FaultClass : std::uint8_t {
  corruption,
  repetition,
  wrong_sequence,
  loss,
  delay,
  insertion,
  masquerade,
  addressing,
};

const char* to_string(FaultClass c) noexcept;

inline constexpr std::uint32_t kAnyId = 0xFFFFFFFF;

struct FaultRule {
  FaultClass kind = FaultClass::loss;
  std::uint32_t match_id = kAnyId;  // trigger frames with this identifier (kAnyId: any)
  std::uint64_t not_before_ns = 0;  // only frames ending at or after this bus time
  int count = 1;                    // frames affected before the rule is spent
  std::size_t byte = 0;             // corruption: which payload byte
  std::uint8_t xor_mask = 0x01;     // corruption: bits flipped
  std::uint64_t delay_ns = 0;       // delay, repetition
  std::uint32_t new_id = 0;         // addressing
  hal::CanFrame frame{};            // insertion, masquerade
};

// A record of each time a rule acted, for tests to line up cause and effect.
struct FaultEvent {
  FaultClass kind;
  std::uint64_t time_ns;     // end of the trigger frame's transmission
  hal::CanFrame original;    // the trigger frame as sent
  hal::CanFrame delivered;   // what the rule made of it (or the inserted frame)
};

}  // namespace pvg::target_host
