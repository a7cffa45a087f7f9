// The identifiers only the app (the bus's one CANopen master and the host link's server)
// sends, from the message table: NMT, SYNC, the drives' commands, the SDO requests and the
// host-link replies and telemetry. A frame received on one of them was sent by another
// node: a second master, a node impersonating the app, or a misconfigured one (CAN frames
// name no sender, so the identifier is all there is to go by).
#pragma once

#include <cstdint>

#include "pvg/can/messages.hpp"

namespace pvg::can {

// Whether `f` is on an identifier the app sends, for a bus of drives 1..`drives`.
constexpr bool sent_only_by_app(const hal::CanFrame& f, int drives) noexcept {
  if (f.extended) return false;
  const auto is_app = [&](const MessageSpec& m) {
    if (m.sender[0] != 'A') return false;  // "APP"
    if (!m.per_node) return f.id == m.id;
    const NodeId n = id::node_of(f.id, m.id);
    return n >= 1 && n <= drives;
  };
  for (const MessageSpec& m : kMessages) {
    if (is_app(m)) return true;
  }
  for (const MessageSpec& m : kStandardCyclicMessages) {
    if (is_app(m)) return true;
  }
  return false;
}

}  // namespace pvg::can
