#include "pvg/host/host_link_client.hpp"

#include <array>
#include <ctime>
#include <vector>

#include "pvg/app/command_auth.hpp"
#include "pvg/can/secured_messages.hpp"

namespace pvg::host {

std::string HostLinkClient::open(const std::string& iface, can::BusProfile profile) {
  profile_ = profile;
  if (std::string e = socket_.open(iface, profile == can::BusProfile::fd); !e.empty()) return e;
  std::vector<can_filter> filters;
  for (const canid_t id : {can::id::kHostStatus, can::id::kHostForce, can::id::kHostGuide, can::id::kHostCounter,
                           can::id::kHostEvent, can::id::kHostAck, can::id::kHostFreshness}) {
    filters.push_back(target_host::exact_standard_id(id));
  }
  if (std::string e = socket_.set_receive_filters(filters); !e.empty()) return e;
  // The app ignores a command whose sequence number repeats the last one it took, and
  // it may have heard an earlier client: start somewhere that one is unlikely to be.
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  sequence_ = static_cast<std::uint8_t>(ts.tv_nsec >> 12);
  return "";
}

bool HostLinkClient::send(can::HostCommandKind kind, std::uint8_t argument) {
  last_ack_.reset();
  if (mac_key_ && can::needs_mac(kind) && next_freshness_) {
    const std::uint32_t fv = (*next_freshness_)++;
    sequence_ = static_cast<std::uint8_t>(fv);  // the ack names the freshness value's low byte
    const std::array<std::uint8_t, 2> authentic{static_cast<std::uint8_t>(kind), argument};
    const can::SecuredHostCommandBody body{kind, argument, app::secoc_mac(*mac_key_, can::id::kHostCommand, authentic, fv)};
    return socket_.send(can::encode_secured_host_command(profile_, sequence_, body)) == hal::SendResult::ok;
  }
  ++sequence_;
  return socket_.send(can::encode_host_command(profile_, {sequence_, kind, argument})) == hal::SendResult::ok;
}

bool HostLinkClient::request_freshness() {
  return send(can::HostCommandKind::read_freshness, static_cast<std::uint8_t>(can::SecuredLink::host_command));
}

void HostLinkClient::poll() {
  hal::CanFrame f;
  while (socket_.receive(f)) handle(f);
}

void HostLinkClient::handle(const hal::CanFrame& f) {
  using can::HostDecode;
  HostDecode d = HostDecode::not_mine;
  switch (f.id) {
    case can::id::kHostStatus: {
      can::HostStatus s;
      if ((d = can::decode_host_status(f, profile_, s)) == HostDecode::ok) {
        telemetry_.status = s;
        ++telemetry_.status_frames;
      }
      break;
    }
    case can::id::kHostForce: {
      can::HostForce m;
      if ((d = can::decode_host_force(f, profile_, m)) == HostDecode::ok) {
        for (std::size_t a = 0; a < 3; ++a) telemetry_.force_n[a] = m.force_centi_n[a] * can::kForceUnitN;
      }
      break;
    }
    case can::id::kHostGuide: {
      can::HostGuide g;
      if ((d = can::decode_host_guide(f, profile_, g)) == HostDecode::ok && g.guide < config::kMaxGuides) {
        telemetry_.phase[g.guide] = g.phase * can::kFractionUnit;
        telemetry_.weight[g.guide] = g.weight * can::kFractionUnit;
      }
      break;
    }
    case can::id::kHostEvent: {
      can::HostEventMessage e;
      if ((d = can::decode_host_event(f, profile_, e)) == HostDecode::ok && e.event == can::HostEvent::task_complete) {
        ++telemetry_.task_complete_events;
      }
      break;
    }
    case can::id::kHostAck: {
      can::HostCommand c;
      can::HostResult r{};
      if ((d = can::decode_host_ack(f, profile_, c, r)) == HostDecode::ok && c.sequence == sequence_) last_ack_ = r;
      break;
    }
    case can::id::kHostFreshness: {
      can::HostFreshness v;
      if ((d = can::decode_host_freshness(f, profile_, v)) == HostDecode::ok && v.link == can::SecuredLink::host_command) {
        next_freshness_ = v.last_accepted + 1;
      }
      break;
    }
    case can::id::kHostCounter: {
      can::HostCounterValue v;
      d = can::decode_host_counter(f, profile_, v);
      break;
    }
    default: return;
  }
  if (d == HostDecode::wrong_crc || d == HostDecode::wrong_format) ++telemetry_.bad_frames;
}

}  // namespace pvg::host
