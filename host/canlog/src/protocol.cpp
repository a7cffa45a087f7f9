#include "pvg/canlog/protocol.hpp"

#include <cstring>
#include <string>

#include "pvg/can/emcy.hpp"
#include "pvg/can/host_link.hpp"
#include "pvg/can/nmt.hpp"
#include "pvg/can/pdo.hpp"
#include "pvg/can/sdo.hpp"
#include "pvg/can/standard_pdo.hpp"
#include "pvg/can/messages.hpp"
#include "pvg/can/sync.hpp"
#include "pvg/host/dbc.hpp"

namespace pvg::canlog {

std::optional<hal::CanFrame> to_hal(const Frame& in) {
  if (in.remote || in.error) return std::nullopt;
  hal::CanFrame f;
  f.id = in.id;
  f.extended = in.extended;
  f.fd = in.fd;
  f.bit_rate_switch = in.bit_rate_switch;
  f.length = in.length;
  std::memcpy(f.data.data(), in.data.data(), in.length);
  if (!hal::is_valid(f)) return std::nullopt;
  return f;
}

Frame from_hal(const hal::CanFrame& in) {
  Frame f;
  f.id = in.id;
  f.extended = in.extended;
  f.fd = in.fd;
  f.bit_rate_switch = in.bit_rate_switch;
  f.length = in.length;
  std::memcpy(f.data.data(), in.data.data(), in.length);
  return f;
}

namespace {

// The table's word on the frame: a message on this profile with this id, length and format.
bool in_table(const hal::CanFrame& f, const ProtocolOptions& o) {
  if (f.extended) return false;
  int node = 0;
  const can::MessageSpec* m = host::find_message(f.id, o.profile, o.drives, node, o.cyclic);
  if (m == nullptr) return false;
  const bool fd = can::message_is_fd(*m, o.profile);
  if (f.fd != fd || (fd && !f.bit_rate_switch)) return false;
  return f.length == can::message_length(*m, o.profile, o.drives, o.cyclic);
}

std::optional<Kind> classify(const hal::CanFrame& f, const ProtocolOptions& o) {
  if (!in_table(f, o)) return std::nullopt;
  std::uint8_t counter = 0;
  can::NmtCommand nmt;
  can::NodeId node = 0;
  if (can::decode_nmt(f, nmt, node)) {
    if (nmt == can::NmtCommand::reset_communication) return Kind{"NMT_RESET_COMM", node};
    if (nmt == can::NmtCommand::start) return Kind{"NMT_START", node};
    return Kind{"NMT", node};
  }
  if (can::decode_sync(f, counter)) {
    if (counter < 1 || counter > can::kSyncCounterMax) return std::nullopt;
    return Kind{"SYNC", 0};
  }
  can::Emergency e;
  if (can::decode_emcy(f, node, e) && node >= 1 && node <= o.drives) return Kind{"EMCY", node};
  if (o.cyclic == can::CyclicProfile::standard) {
    can::StandardPiece sp;
    if (can::decode_standard_feedback(f, o.profile, o.drives, [](can::NodeId) { return false; }, sp) ==
        can::PdoDecode::ok) {
      return Kind{sp.piece.parts == can::kVelocity ? "VELOCITY" : "FEEDBACK", sp.piece.node};
    }
    // A command is its identifier and length (in_table): the standard PDOs carry no check.
    if (f.id == can::id::kCommandFd && o.profile == can::BusProfile::fd) return Kind{"COMMAND", 0};
    const can::NodeId n = can::id::node_of(f.id, can::id::kRpdo1Base);
    if (o.profile == can::BusProfile::classic && n >= 1 && n <= o.drives) return Kind{"COMMAND", n};
  }
  can::FeedbackPiece piece;
  if (o.cyclic == can::CyclicProfile::pvg_e2e && can::decode_feedback(f, o.profile, o.drives, piece) == can::PdoDecode::ok) {
    return Kind{piece.parts == can::kVelocity ? "VELOCITY" : "FEEDBACK", piece.node};
  }
  can::DriveCommand cmd;
  if (o.cyclic == can::CyclicProfile::standard) {
    // no pvg-e2e commands on this profile
  } else if (o.profile == can::BusProfile::fd) {
    if (can::decode_command(f, o.profile, 1, o.drives, cmd, counter) == can::PdoDecode::ok) return Kind{"COMMAND", 0};
  } else {
    const can::NodeId n = can::id::node_of(f.id, can::id::kRpdo1Base);
    if (n >= 1 && can::decode_command(f, o.profile, n, o.drives, cmd, counter) == can::PdoDecode::ok) {
      return Kind{"COMMAND", n};
    }
  }
  // Every SDO frame is 8 bytes; segments and block frames have no index, so the format is
  // all there is to check (the client and the server check the protocol).
  if (const can::NodeId n = can::id::node_of(f.id, can::id::kSdoRequestBase); n >= 1 && n <= o.drives) {
    if (can::is_sdo_frame(f)) return Kind{"SDO_REQUEST", n};
    return std::nullopt;
  }
  if (const can::NodeId n = can::id::node_of(f.id, can::id::kSdoResponseBase); n >= 1 && n <= o.drives) {
    if (can::is_sdo_frame(f)) return Kind{"SDO_RESPONSE", n};
    return std::nullopt;
  }
  can::NmtState state;
  if (can::decode_heartbeat(f, node, state) && node >= 1 && node <= o.drives) {
    return Kind{state == can::NmtState::boot_up ? "BOOT_UP" : "HEARTBEAT", node};
  }
  can::HostCommand hc;
  if (can::decode_host_command(f, o.profile, hc) == can::HostDecode::ok) return Kind{"HOST_COMMAND", 0};
  struct HostFrame {
    std::uint32_t id;
    std::uint8_t bytes;
    const char* name;
  };
  static constexpr HostFrame kHost[] = {
      {can::id::kHostAck, can::kHostAckBytes, "HOST_ACK"},
      {can::id::kHostStatus, can::kHostStatusBytes, "HOST_STATUS"},
      {can::id::kHostForce, can::kHostForceBytes, "HOST_FORCE"},
      {can::id::kHostGuide, can::kHostGuideBytes, "HOST_GUIDE"},
      {can::id::kHostToolPosition, can::kHostToolPositionBytes, "HOST_TOOL_POSITION"},
      {can::id::kHostToolVelocity, can::kHostToolVelocityBytes, "HOST_TOOL_VELOCITY"},
      {can::id::kHostCounter, can::kHostCounterBytes, "HOST_COUNTER"},
      {can::id::kHostEvent, can::kHostEventBytes, "HOST_EVENT"},
  };
  for (const HostFrame& h : kHost) {
    if (can::check_host_frame(f, o.profile, h.id, h.bytes) == can::HostDecode::ok) return Kind{h.name, 0};
  }
  return std::nullopt;
}

}  // namespace

Classifier protocol_classifier(const ProtocolOptions& options) {
  return [options](const Frame& frame) -> std::optional<Kind> {
    const std::optional<hal::CanFrame> f = to_hal(frame);
    if (!f) return std::nullopt;
    return classify(*f, options);
  };
}

void add_cycle_counter_rules(Checker& checker, const ProtocolOptions& options) {
  checker.rule("SYNC counter", [](const std::vector<Classified>& log, const Checker::Report& report) {
    std::optional<std::uint8_t> last;
    for (const Classified& c : log) {
      if (!c.kind || c.kind->name != "SYNC") continue;
      const std::uint8_t counter = c.record->frame.data[0];
      if (last && counter != can::next_sync_counter(*last)) {
        report(c.record->line, "SYNC counter " + std::to_string(counter) + " after " + std::to_string(*last) +
                                   "; expected " + std::to_string(can::next_sync_counter(*last)));
      }
      last = counter;
    }
  });
  if (options.cyclic == can::CyclicProfile::standard) return;  // no counters in the standard PDOs
  checker.rule("cycle counter", [](const std::vector<Classified>& log, const Checker::Report& report) {
    std::optional<std::uint8_t> sync;
    for (const Classified& c : log) {
      if (!c.kind) continue;
      const std::string& k = c.kind->name;
      if (k == "SYNC") {
        sync = c.record->frame.data[0];
      } else if (k == "FEEDBACK" || k == "VELOCITY" || k == "COMMAND") {
        const std::uint8_t counter = c.record->frame.data[1];  // E2E header: [crc][counter]
        if (!sync) {
          report(c.record->line, k + " before any SYNC");
        } else if (counter != *sync) {
          report(c.record->line, k + " of node " + std::to_string(c.kind->node) + " carries counter " +
                                     std::to_string(counter) + "; the latest SYNC was " + std::to_string(*sync));
        }
      }
    }
  });
}

}  // namespace pvg::canlog
