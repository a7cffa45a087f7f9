// Host-side views of the protocol table (pvg/can/messages.hpp): the DBC file that
// describes every frame (docs/pvg.dbc is `pvg dbc` for the FD profile, 7 drives), the
// frame table of docs/can-protocol.md (`pvg dbc --markdown`), and a generic signal
// decoder for logs (candump) that uses the same table.
#pragma once

#include <cstdint>
#include <string>

#include "pvg/can/messages.hpp"
#include "pvg/hal/can.hpp"

namespace pvg::host {

// `cyclic`: the cyclic frames of that profile (docs/pvg-standard.dbc is the standard
// profile's, fd, 7 drives, no E2E header).
// `authenticated`: for a board with a MAC key (can/secured_message_table.hpp): the
// authenticated HOST_COMMAND in the plain one's place, and HOST_FRESHNESS.
std::string make_dbc(can::BusProfile profile, int drives, can::CyclicProfile cyclic = can::CyclicProfile::pvg_e2e,
                     bool authenticated = false);

// Every frame with its identifier, sender, payload length on both profiles and byte
// layout, as a Markdown table (`drives` sets the FD command's length).
std::string make_frame_table(int drives, can::CyclicProfile cyclic = can::CyclicProfile::pvg_e2e);
// The frames a board with a MAC key has in place of, or besides, those of the table
// (the table of docs/can-protocol.md "Authenticated commands": `pvg dbc --markdown --authenticated`).
std::string make_secured_frame_table();

// The message an identifier is on this profile (nullptr: the protocol has none);
// `node` is set for per-node messages.
const can::MessageSpec* find_message(std::uint32_t id, can::BusProfile profile, int drives, int& node,
                                     can::CyclicProfile cyclic = can::CyclicProfile::pvg_e2e);

// A signal's raw value in a frame (sign-extended when the signal is signed); `slot` is
// the drive slot (0-based) of a per-slot signal.
std::int64_t raw_signal(const hal::CanFrame& frame, const can::SignalSpec& s, int slot = 0);

}  // namespace pvg::host
