// The pvg CAN protocol (docs/can-protocol.md) as the log checker sees it. Each frame of
// a candump log is looked up in the protocol table the DBC is generated from
// (pvg/can/messages.hpp: identifier, length, classic or FD) and then decoded with the
// core's own decoders (pvg/can/), E2E CRC included — the same code the firmware and
// the drives use. A frame that fails either is not a protocol frame.
#pragma once

#include <cstdint>
#include <optional>

#include "pvg/can/profile.hpp"
#include "pvg/canlog/checker.hpp"
#include "pvg/hal/can.hpp"

namespace pvg::canlog {

struct ProtocolOptions {
  can::BusProfile profile = can::BusProfile::fd;
  int drives = 7;  // nodes 1..drives
  // standard: the standard profile's default PDOs (no E2E header, shared command on fd).
  can::CyclicProfile cyclic = can::CyclicProfile::pvg_e2e;
};

// A log frame as the HAL carries it; nullopt for what the HAL has no form for (remote
// and error frames) or an invalid length.
std::optional<hal::CanFrame> to_hal(const Frame& frame);
Frame from_hal(const hal::CanFrame& frame);

// Kinds, named after the DBC messages, with the node for per-node ones:
//   NMT_RESET_COMM, NMT_START, NMT (any other command)     node: the addressed node (0 all)
//   SYNC, COMMAND (FD: all drives; classic: node), FEEDBACK, VELOCITY (classic), EMCY,
//   SDO_REQUEST, SDO_RESPONSE (any 8-byte SDO frame: expedited, segment or block),
//   BOOT_UP, HEARTBEAT (any other NMT state),
//   HOST_COMMAND, HOST_ACK, HOST_STATUS, HOST_FORCE, HOST_GUIDE, HOST_COUNTER, HOST_EVENT
Classifier protocol_classifier(const ProtocolOptions& options);

// The E2E counters of the cyclic exchange (protocol rules, added to `checker`):
//   SYNC counters run 1..240 and wrap, one step per SYNC;
//   pvg-e2e: every FEEDBACK, VELOCITY and COMMAND carries the counter of the latest SYNC
//   (the standard profile's PDOs carry none).
void add_cycle_counter_rules(Checker& checker, const ProtocolOptions& options);

}  // namespace pvg::canlog
