#include "pvg/app/host_link_server.hpp"

#include "pvg/check.hpp"

namespace pvg::app {

namespace {
constexpr bool is_mode(std::uint8_t v) noexcept { return v <= static_cast<std::uint8_t>(GuideMode::hard); }
}  // namespace

HostAction plan(const can::HostCommand& c, const HostView& app) noexcept {
  HostAction a;
  switch (c.kind) {
    case can::HostCommandKind::set_mode:
      if (!is_mode(c.argument)) {
        a.result = can::HostResult::bad_argument;
      } else {
        a.kind = HostAction::Kind::set_mode;
        a.mode = static_cast<GuideMode>(c.argument);
      }
      break;
    case can::HostCommandKind::enable:
      if (!app.cyclic_running || (app.state == AppState::fault && !app.fault_recoverable)) {
        a.result = can::HostResult::not_now;
      } else if (app.state == AppState::fault || app.state == AppState::disabled) {
        a.kind = HostAction::Kind::enable;
      }
      break;
    case can::HostCommandKind::disable:
      if (app.state == AppState::running || app.state == AppState::enabling_drives) {
        a.kind = HostAction::Kind::disable;
      } else if (app.state != AppState::disabled) {
        a.result = can::HostResult::not_now;
      }
      break;
    case can::HostCommandKind::read_counter:
      if (c.argument == can::kAllCounters) {
        a.kind = HostAction::Kind::dump_counters;
      } else if (c.argument < kCounterCount) {
        a.kind = HostAction::Kind::send_counter;
        a.counter = c.argument;
      } else {
        a.result = can::HostResult::bad_argument;
      }
      break;
    case can::HostCommandKind::read_freshness:
      if (!app.authenticated) {
        a.result = can::HostResult::unknown_command;  // as before MAC keys existed
      } else if (c.argument < can::kSecuredLinkCount) {
        a.kind = HostAction::Kind::send_freshness;
        a.counter = c.argument;
      } else {
        a.result = can::HostResult::bad_argument;
      }
      break;
    default: a.result = can::HostResult::unknown_command; break;
  }
  return a;
}

can::HostStatus host_status(const AppStatus& status, GuideMode mode, int guides, const DriveBus& bus, bool degraded,
                            bool error_passive) noexcept {
  can::HostStatus st;
  st.state = status.state();
  st.mode = static_cast<std::uint8_t>(mode);
  st.fault = status.fault();
  st.guides = static_cast<std::uint8_t>(guides);
  st.drives_enabled = bus.enabled_mask();
  if (bus.first_not_enabled() < 0) st.flags |= can::status_flag::kDrivesEnabled;
  if (degraded && st.state == AppState::running) st.flags |= can::status_flag::kDegraded;
  if (st.state == AppState::fault) st.flags |= can::status_flag::kFaultLatched;
  if (error_passive) st.flags |= can::status_flag::kErrorPassive;
  return st;
}

HostLinkServer::Accept HostLinkServer::accept(const hal::CanFrame& f, can::HostCommand& c) noexcept {
  if (auth_ != nullptr && f.id == can::id::kHostCommand && !f.extended &&
      can::has_pvg_format(f, profile_, can::kSecuredHostCommandBytes)) {
    return accept_secured(f, c);
  }
  switch (can::decode_host_command(f, profile_, c)) {
    case can::HostDecode::ok: break;
    case can::HostDecode::wrong_crc:
    case can::HostDecode::wrong_format: counters_->count(Counter::host_command_rejected); return Accept::refused;
    case can::HostDecode::not_mine: return Accept::not_mine;
  }
  if (auth_ != nullptr && can::needs_mac(c.kind)) {
    auth_->refuse_unauthenticated();  // counted by reason; never acted on
    counters_->count(Counter::host_command_rejected);
    return Accept::refused;
  }
  if (have_sequence_ && c.sequence == last_sequence_) {
    counters_->count(Counter::host_command_rejected);  // a repetition: already acted on
    return Accept::refused;
  }
  have_sequence_ = true;
  last_sequence_ = c.sequence;
  return Accept::fresh;
}

// The authenticated form: its freshness and MAC replace the sequence rule.
HostLinkServer::Accept HostLinkServer::accept_secured(const hal::CanFrame& f, can::HostCommand& c) noexcept {
  std::uint8_t low = 0;
  can::SecuredHostCommandBody body;
  if (can::decode_secured_host_command(f, profile_, low, body) != can::HostDecode::ok ||
      auth_->check_host_command(low, body) != can::SecOcVerdict::ok) {
    counters_->count(Counter::host_command_rejected);
    return Accept::refused;
  }
  c = {low, body.kind, body.argument};
  return Accept::fresh;
}

void HostLinkServer::send_freshness(can::SecuredLink link) noexcept {
  PVG_DCHECK(auth_ != nullptr);
  port_->send(can::encode_host_freshness(profile_, tx_counter_++, {link, auth_->last_accepted(link)}));
}

void HostLinkServer::answer(const can::HostCommand& c, can::HostResult r) noexcept {
  if (r != can::HostResult::accepted) counters_->count(Counter::host_command_rejected);
  port_->send(can::encode_host_ack(profile_, tx_counter_++, c, r));
}

void HostLinkServer::send_counter(std::uint8_t kind) noexcept {
  PVG_DCHECK(kind < kCounterCount);
  port_->send(can::encode_host_counter(profile_, tx_counter_++, {kind, counters_->value(kind)}));
}

void HostLinkServer::send_counter_pair() noexcept {
  for (int k = 0; k < 2 && dump_next_ < kCounterCount; ++k, ++dump_next_) send_counter(static_cast<std::uint8_t>(dump_next_));
}


}  // namespace pvg::app
