#include "pvg/app/drive_bus.hpp"

#include "pvg/can/app_ids.hpp"
#include "pvg/can/emcy.hpp"
#include "pvg/can/sdo.hpp"
#include "pvg/can/standard_pdo.hpp"
#include "pvg/can/sync.hpp"

namespace pvg::app {

using can::cia402::PowerState;

void DriveBus::reset(int drives, can::BusProfile profile, std::uint32_t period_us, std::uint32_t deadline_us,
                     can::CyclicProfile cyclic) noexcept {
  PVG_DCHECK(drives >= 1 && drives <= kMaxDrives && period_us > 0 && deadline_us < period_us);
  count_ = drives;
  profile_ = profile;
  cyclic_ = cyclic;
  period_us_ = period_us;
  deadline_us_ = deadline_us;
  for (int j = 0; j < count_; ++j) drives_[idx(j)] = Drive{};
  port_->send(can::encode_nmt(can::NmtCommand::reset_communication, can::kAllNodes));
}

int DriveBus::first_not_booted() const noexcept {
  for (int j = 0; j < count_; ++j) {
    if (!drives_[idx(j)].booted) return j;
  }
  return -1;
}

void DriveBus::start_setup(int drive, const DriveSetupValues& values, std::uint32_t timeout_us) noexcept {
  PVG_DCHECK(drive >= 0 && drive < count_);
  const auto node = static_cast<can::NodeId>(drive + 1);
  Drive& d = drives_[idx(drive)];
  d.e2e = cyclic_ == can::CyclicProfile::pvg_e2e || values.layout.e2e;
  shared_command_ = values.layout.shared_command;
  if (cyclic_ == can::CyclicProfile::standard) port_->send(can::encode_nmt(can::NmtCommand::enter_pre_operational, node));
  d.setup.start(node, values, timeout_us);
}

int DriveBus::poll_setup(hal::Micros now, bool& done) noexcept {
  done = true;
  for (int j = 0; j < count_; ++j) {
    Drive& d = drives_[idx(j)];
    hal::CanFrame f;
    const std::uint32_t timeouts_before = d.setup.timeouts();
    if (d.setup.poll(now, f)) port_->send(f);
    if (d.setup.timeouts() != timeouts_before) counters_->count(Counter::sdo_timeout);
    if (d.setup.state() == SetupState::failed) {
      done = false;
      return j;
    }
    done = done && d.setup.state() == SetupState::done;
  }
  return -1;
}

void DriveBus::set_command_limits(int drive, const PermilleLimits& limits) noexcept {
  PVG_DCHECK(drive >= 0 && drive < count_ && limits.limit >= 0 && limits.step >= 1);
  Drive& d = drives_[idx(drive)];
  d.rated_mnm = d.setup.rated_torque_mnm();
  d.limits = limits;
}

void DriveBus::start_cyclic(hal::Micros now) noexcept {
  for (int j = 0; j < count_; ++j) drives_[idx(j)].last_heartbeat_us = now;
  port_->send(can::encode_nmt(can::NmtCommand::start, can::kAllNodes));
  sync_started_ = true;
  next_sync_us_ = now;
}

DriveBus::Event DriveBus::on_frame(const hal::CanFrame& f, hal::Micros now) noexcept {
  Event ev;
  ev.kind = Event::Kind::consumed;
  can::StandardPiece standard;
  can::FeedbackPiece& piece = standard.piece;
  const auto e2e_of = [this](can::NodeId n) { return drives_[idx(n - 1)].e2e; };
  const can::PdoDecode fb = cyclic_ == can::CyclicProfile::pvg_e2e
                                ? can::decode_feedback(f, profile_, count_, piece)
                                : can::decode_standard_feedback(f, profile_, count_, e2e_of, standard);
  switch (fb) {
    case can::PdoDecode::ok:
      // Without E2E a synchronous TPDO belongs to the cycle of the last SYNC.
      if (cyclic_ == can::CyclicProfile::standard && !standard.has_counter) piece.counter = sync_counter_;
      if (!on_feedback(piece, standard.torque_permille)) {
        ev.kind = Event::Kind::duplicate_feedback;
        ev.drive = piece.node - 1;
      }
      return ev;
    case can::PdoDecode::wrong_crc: counters_->count(Counter::e2e_crc_error); return ev;
    case can::PdoDecode::wrong_format: counters_->count(Counter::wrong_format); return ev;
    case can::PdoDecode::not_mine: break;
  }
  // Checked after the feedback (the frames of every cycle), which no app identifier is.
  if (can::sent_only_by_app(f, count_)) {
    counters_->count(Counter::foreign_frame);
    ev.kind = Event::Kind::foreign_frame;
    return ev;
  }
  can::NodeId node = 0;
  can::NmtState nmt;
  if (can::decode_heartbeat(f, node, nmt)) {
    if (node < 1 || node > count_) {
      counters_->count(Counter::unknown_frame);
      return ev;
    }
    Drive& d = drives_[idx(node - 1)];
    d.last_heartbeat_us = now;
    d.nmt = nmt;
    ev.kind = Event::Kind::heartbeat;
    ev.drive = node - 1;
    ev.nmt = nmt;
    return ev;
  }
  can::Emergency e;
  if (can::decode_emcy(f, node, e)) {
    if (node < 1 || node > count_) {
      counters_->count(Counter::unknown_frame);
      return ev;
    }
    drives_[idx(node - 1)].last_emcy = e.error_code;
    if (e.error_code == can::emcy_code::kNoError) return ev;
    counters_->count(Counter::emergency);
    ev.kind = Event::Kind::emergency;
    ev.drive = node - 1;
    ev.emcy_code = e.error_code;
    return ev;
  }
  const can::NodeId sdo_node = can::id::node_of(f.id, can::id::kSdoResponseBase);
  if (sdo_node >= 1 && sdo_node <= count_) {
    switch (drives_[idx(sdo_node - 1)].setup.on_frame(f)) {
      case SdoFrameUse::taken: break;
      case SdoFrameUse::abort: counters_->count(Counter::sdo_abort); break;
      case SdoFrameUse::malformed: counters_->count(Counter::wrong_format); break;
    }
    return ev;
  }
  ev.kind = Event::Kind::not_mine;
  return ev;
}

bool DriveBus::same_values(const Drive& d, const can::FeedbackPiece& p, std::int16_t torque_permille) const noexcept {
  if ((p.parts & can::kStatusAndPosition) &&
      (p.values.statusword != d.feedback.statusword || p.values.position_counts != d.feedback.position_counts)) {
    return false;
  }
  return !(p.parts & can::kVelocity) || (p.values.velocity_counts_per_s == d.feedback.velocity_counts_per_s &&
                                          torque_permille == d.torque_actual_permille);
}

bool DriveBus::on_feedback(const can::FeedbackPiece& p, std::int16_t torque_permille) noexcept {
  Drive& d = drives_[idx(p.node - 1)];
  const std::uint8_t parts = p.parts;
  if (sync_started_ && p.counter == sync_counter_) {
    if (d.parts_current & parts) {
      // The same values again can be CAN's own double reception (an error in the last
      // bit but one of the end of frame); different values are a second sender.
      if ((d.parts_stored & parts) == parts && !same_values(d, p, torque_permille)) {
        counters_->count(Counter::duplicate_feedback);
        d.conflict = true;
        return false;
      }
      counters_->count(Counter::e2e_repeated);
      return true;
    }
    if (!cycle_open_) {
      counters_->count(Counter::feedback_late);
      d.parts_current = static_cast<std::uint8_t>(d.parts_current | parts);  // a second copy is a repetition
      return true;
    }
    d.parts_current = static_cast<std::uint8_t>(d.parts_current | parts);
    d.parts_stored = static_cast<std::uint8_t>(d.parts_stored | parts);
    if (parts & can::kStatusAndPosition) {
      d.feedback.statusword = p.values.statusword;
      d.feedback.position_counts = p.values.position_counts;
    }
    if (parts & can::kVelocity) {
      d.feedback.velocity_counts_per_s = p.values.velocity_counts_per_s;
      d.torque_actual_permille = torque_permille;
    }
    return true;
  }
  if (sync_started_ && p.counter == can::previous_sync_counter(sync_counter_)) {
    if (d.parts_previous & parts) {
      counters_->count(Counter::e2e_repeated);
    } else if (d.parts_current != 0) {
      counters_->count(Counter::e2e_wrong_sequence);  // older than a frame already received
      d.parts_previous = static_cast<std::uint8_t>(d.parts_previous | parts);
    } else {
      counters_->count(Counter::feedback_late);
      d.parts_previous = static_cast<std::uint8_t>(d.parts_previous | parts);
    }
    return true;
  }
  counters_->count(Counter::e2e_wrong_sequence);
  return true;
}

bool DriveBus::close_cycle(hal::Micros now) noexcept {
  bool complete = true;
  for (int j = 0; j < count_; ++j) {
    complete = complete && drives_[idx(j)].parts_current == can::kAllFeedback && !drives_[idx(j)].conflict;
  }
  if (!(complete || now - sync_sent_us_ >= deadline_us_ || now >= next_sync_us_)) return false;
  cycle_open_ = false;
  if (now >= next_sync_us_) counters_->count(Counter::overrun);
  CycleRecord& r = *record_;
  ++r.index;
  r.sync_counter = sync_counter_;
  r.sync_us = sync_sent_us_;
  r.processed_us = now;
  r.complete = complete;
  r.ticked = false;
  // Drive states from the statuswords that arrived this cycle.
  for (int j = 0; j < count_; ++j) {
    Drive& d = drives_[idx(j)];
    if ((d.parts_current & can::kStatusAndPosition) && !d.conflict) {  // a contested statusword is no one's
      PowerState s;
      if (can::cia402::decode_state(d.feedback.statusword, s)) {
        if (s == PowerState::fault && d.power != s) counters_->count(Counter::drive_fault);
        d.power = s;
      }
    }
  }
  if (complete) {
    missing_run_ = 0;
  } else {
    counters_->count(Counter::feedback_missing);
    ++missing_run_;
  }
  r.missing_run = missing_run_;
  return true;
}

void DriveBus::open_cycle(hal::Micros now) noexcept {
  if (now - next_sync_us_ >= period_us_) {
    // Polled too late for one or more SYNCs: count them and re-align, never burst.
    const hal::Micros missed = (now - next_sync_us_) / period_us_;
    for (hal::Micros k = 0; k < missed; ++k) counters_->count(Counter::overrun);
    next_sync_us_ += missed * period_us_;
  }
  sync_counter_ = can::next_sync_counter(sync_counter_);
  for (int j = 0; j < count_; ++j) {
    Drive& d = drives_[idx(j)];
    d.parts_previous = d.parts_current;
    d.parts_current = 0;
    d.parts_stored = 0;
    d.conflict = false;
  }
  port_->send(can::encode_sync(sync_counter_));
  sync_sent_us_ = now;
  next_sync_us_ += period_us_;
  cycle_open_ = true;
}

int DriveBus::check_heartbeats(hal::Micros now, std::uint64_t timeout_us) noexcept {
  for (int j = 0; j < count_; ++j) {
    if (now - drives_[idx(j)].last_heartbeat_us > timeout_us) {
      counters_->count(Counter::heartbeat_lost);
      return j;
    }
  }
  return -1;
}

int DriveBus::first_not_enabled() const noexcept {
  for (int j = 0; j < count_; ++j) {
    if (drives_[idx(j)].power != PowerState::operation_enabled) return j;
  }
  return -1;
}

std::uint8_t DriveBus::enabled_mask() const noexcept {
  std::uint8_t mask = 0;
  for (int j = 0; j < count_ && j < 8; ++j) {
    if (drives_[idx(j)].power == PowerState::operation_enabled) mask = static_cast<std::uint8_t>(mask | (1u << j));
  }
  return mask;
}

void DriveBus::command_operation_enabled() noexcept {
  for (int j = 0; j < count_; ++j) drives_[idx(j)].controlword = can::cia402::control::kEnableOperation;
}

void DriveBus::step_towards_enabled() noexcept {
  for (int j = 0; j < count_; ++j) {
    Drive& d = drives_[idx(j)];
    d.controlword = can::cia402::controlword_towards_enabled(d.power, d.controlword);
  }
}

void DriveBus::command_quiet(bool fault) noexcept {
  for (int j = 0; j < count_; ++j) {
    Drive& d = drives_[idx(j)];
    d.controlword = fault ? can::cia402::control::kQuickStop
                          : can::cia402::controlword_towards_switched_on(d.power, d.controlword);
    record_->torque_permille[idx(j)] = 0;
  }
}

void DriveBus::send_commands() noexcept {
  CycleRecord& r = *record_;
  std::array<can::DriveCommand, kMaxDrives> cmds{};
  for (int j = 0; j < count_; ++j) {
    cmds[idx(j)] = {drives_[idx(j)].controlword, r.torque_permille[idx(j)]};
    r.controlword[idx(j)] = drives_[idx(j)].controlword;
  }
  if (cyclic_ == can::CyclicProfile::standard && shared_command_) {
    port_->send(can::encode_shared_command(drives_[0].e2e, sync_counter_, cmds.data(), count_));
  } else if (cyclic_ == can::CyclicProfile::standard) {
    for (int j = 0; j < count_; ++j) {
      const auto node = static_cast<can::NodeId>(j + 1);
      port_->send(can::encode_standard_command(node, {profile_, drives_[idx(j)].e2e}, sync_counter_, cmds[idx(j)]));
    }
  } else if (profile_ == can::BusProfile::fd) {
    port_->send(can::encode_fd_command(sync_counter_, cmds.data(), count_));
  } else {
    for (int j = 0; j < count_; ++j) {
      port_->send(can::encode_classic_command(static_cast<can::NodeId>(j + 1), sync_counter_, cmds[idx(j)]));
    }
  }
}

LogLine describe_emergency(const DriveBus::Event& ev) noexcept {
  LogLine l;
  l << "app: EMCY from drive " << static_cast<std::uint32_t>(ev.drive + 1) << ": ";
  l.hex(ev.emcy_code, 4);
  return l;
}

}  // namespace pvg::app
