// The frames of authenticated commands (secured_messages.hpp) as rows of the protocol
// table (messages.hpp), for a board with a MAC key: the authenticated HOST_COMMAND that
// takes the plain one's place, and HOST_FRESHNESS. `pvg dbc --authenticated` and the
// table "Authenticated commands" of docs/can-protocol.md are generated from them; the
// plain table (and docs/pvg.dbc) stays as it is for boards without a key.
#pragma once

#include "pvg/can/messages.hpp"
#include "pvg/can/secured_messages.hpp"

namespace pvg::can {

namespace sig {
inline constexpr auto kSecuredHostCommand = wire::signals_of<E2eFreshnessHeader, SecuredHostCommandBody>();
inline constexpr auto kHostFreshness = wire::signals_of<E2eHeader, HostFreshness>();
}  // namespace sig

inline constexpr MessageSpec kSecuredMessages[] = {
    {"HOST_COMMAND", id::kHostCommand, false, kSecuredHostCommandBytes, FrameFormat::pvg, "HOST",
     sig::kSecuredHostCommand.data(), count_of(sig::kSecuredHostCommand),
     "Authenticated host command (MAC key provisioned): the freshness value's low byte, command, argument, "
     "HMAC-SHA-256 truncated to 4 bytes"},
    {"HOST_FRESHNESS", id::kHostFreshness, false, kHostFreshnessBytes, FrameFormat::pvg, "APP",
     sig::kHostFreshness.data(), count_of(sig::kHostFreshness),
     "Answer to read freshness: the last freshness value accepted on a link (0 host command, 1 update)"},
};

// The row a message has on a board with a MAC key (the authenticated HOST_COMMAND).
constexpr const MessageSpec& in_authenticated(const MessageSpec& m) noexcept {
  for (const MessageSpec& s : kSecuredMessages) {
    if (s.id == m.id) return s;
  }
  return m;
}

}  // namespace pvg::can
