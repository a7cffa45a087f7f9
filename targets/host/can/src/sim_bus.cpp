#include "pvg/target_host/sim_bus.hpp"

#include <algorithm>
#include <limits>

namespace pvg::target_host {
namespace {

constexpr std::uint64_t kNever = std::numeric_limits<std::uint64_t>::max();
constexpr std::uint32_t kErrorFrameBits = 23;     // error flag 6 + echo ≤ 6 + delimiter 8 + intermission 3
constexpr std::uint32_t kBusOffRecoveryBits = 128 * 11;
constexpr int kIntruder = -1;

// Lower wins arbitration: base id, then standard before extended, then the id extension.
std::uint64_t arbitration_key(const hal::CanFrame& f) {
  if (!f.extended) return std::uint64_t{f.id} << 19;
  return (std::uint64_t{f.id >> 18} << 19) | (1u << 18) | (f.id & 0x3FFFFu);
}

std::uint64_t bits_ns(std::uint32_t bits, std::uint32_t bps) {
  return (std::uint64_t{bits} * 1'000'000'000ull + bps - 1) / bps;
}

}  // namespace

const char* to_string(FaultClass c) noexcept {
  switch (c) {
    case FaultClass::corruption: return "corruption";
    case FaultClass::repetition: return "repetition";
    case FaultClass::wrong_sequence: return "wrong sequence";
    case FaultClass::loss: return "loss";
    case FaultClass::delay: return "delay";
    case FaultClass::insertion: return "insertion";
    case FaultClass::masquerade: return "masquerade";
    case FaultClass::addressing: return "addressing";
  }
  return "?";
}

// ---- port ----

hal::SendResult SimCanPort::send(const hal::CanFrame& frame) noexcept {
  if (!hal::is_valid(frame)) return hal::SendResult::invalid_frame;
  if (frame.fd && !fd_enabled_) return hal::SendResult::fd_not_enabled;
  if (bus_off_) return hal::SendResult::bus_off;
  if (tx_.size() >= bus_->config_.tx_queue_depth) return hal::SendResult::queue_full;
  tx_.push_back({frame, bus_->now_ns_});
  ++bus_->queued_;
  return hal::SendResult::ok;
}

bool SimCanPort::receive(hal::CanFrame& frame) noexcept {
  if (rx_.empty()) return false;
  frame = rx_.front();
  rx_.pop_front();
  return true;
}

hal::CanErrorCounters SimCanPort::error_counters() noexcept {
  hal::CanErrorCounters c;
  c.known = true;
  c.transmit_errors = static_cast<std::uint8_t>(tec_ > 255 ? 255 : tec_);
  c.rx_lost = static_cast<std::uint32_t>(rx_overflows_);
  return c;
}

hal::ErrorState SimCanPort::error_state() noexcept {
  if (bus_off_) return hal::ErrorState::bus_off;
  return tec_ >= 128 ? hal::ErrorState::error_passive : hal::ErrorState::error_active;
}

void SimCanPort::force_bus_off() { enter_bus_off(bus_->now_ns_); }

void SimCanPort::enter_bus_off(std::uint64_t now_ns) {
  ++bus_->port_events_;
  if (!bus_off_) ++bus_->bus_off_ports_;
  bus_off_ = true;
  tec_ = 256;
  bus_->queued_ -= tx_.size();
  tx_.clear();
  failing_tx_ = 0;
  recover_at_ns_ = bus_->config_.auto_recover_bus_off
                       ? now_ns + bits_ns(kBusOffRecoveryBits, bus_->config_.rates.nominal_bps)
                       : kNever;
}

// ---- bus ----

SimBus::SimBus(SimBusConfig config) : config_(config) {}

SimCanPort& SimBus::attach(const std::string& name) {
  ports_.push_back(std::unique_ptr<SimCanPort>(new SimCanPort(*this, name, static_cast<int>(ports_.size()))));
  return *ports_.back();
}

BusStats SimBus::stats() const {
  BusStats s = stats_;
  s.until_ns = now_ns_;
  return s;
}

void SimBus::reset_stats() {
  stats_ = BusStats{};
  stats_.since_ns = now_ns_;
}

bool SimBus::start_next(std::uint64_t limit_ns) {
  // Earliest moment any head frame is pending.
  std::uint64_t earliest = kNever;
  for (const auto& p : ports_) {
    if (!p->bus_off_ && !p->tx_.empty()) earliest = std::min(earliest, p->tx_.front().queued_ns);
  }
  if (!intruder_tx_.empty()) earliest = std::min(earliest, intruder_tx_.front().queued_ns);
  if (earliest == kNever) return false;
  const std::uint64_t start = std::max(free_at_ns_, earliest);
  if (start > limit_ns) return false;

  int winner = kIntruder - 1;  // none yet
  std::uint64_t best = kNever;
  for (const auto& p : ports_) {
    if (p->bus_off_ || p->tx_.empty() || p->tx_.front().queued_ns > start) continue;
    const std::uint64_t k = arbitration_key(p->tx_.front().frame);
    if (k < best) {
      best = k;
      winner = p->index_;
    }
  }
  if (!intruder_tx_.empty() && intruder_tx_.front().queued_ns <= start &&
      arbitration_key(intruder_tx_.front().frame) < best) {
    winner = kIntruder;
  }
  InFlight f;
  f.active = true;
  f.port = winner;
  f.start_ns = start;
  if (winner == kIntruder) {
    f.frame = intruder_tx_.front().frame;
    intruder_tx_.pop_front();
    --queued_;
  } else {
    SimCanPort& p = *ports_[static_cast<std::size_t>(winner)];
    f.frame = p.tx_.front().frame;
    if (p.failing_tx_ > 0) {
      f.error = true;  // stays queued: the controller retransmits it
    } else {
      p.tx_.pop_front();
      --queued_;
    }
  }
  std::uint64_t d = can::worst_case_duration_ns(f.frame, config_.rates);
  if (f.error) d += bits_ns(kErrorFrameBits, config_.rates.nominal_bps);
  f.end_ns = start + d;
  in_flight_ = f;
  return true;
}

void SimBus::finish(const InFlight& f) {
  free_at_ns_ = f.end_ns;
  stats_.busy_ns += f.end_ns - f.start_ns;
  if (monitor_) {
    BusTraceEntry e;
    e.start_ns = f.start_ns;
    e.end_ns = f.end_ns;
    e.sender = f.port == kIntruder ? "intruder" : ports_[static_cast<std::size_t>(f.port)]->name_;
    e.frame = f.frame;
    e.error = f.error;
    monitor_(e);
  }
  if (f.error) {
    ++stats_.error_frames;
    SimCanPort& p = *ports_[static_cast<std::size_t>(f.port)];
    --p.failing_tx_;
    p.tec_ += 8;
    if (p.tec_ > 255) p.enter_bus_off(f.end_ns);
    return;
  }
  ++stats_.frames;
  if (f.port != kIntruder) {
    SimCanPort& p = *ports_[static_cast<std::size_t>(f.port)];
    if (p.tec_ > 0) --p.tec_;
    ++p.sent_;
  }
  apply_faults(f.port, f.frame, f.end_ns);
}

void SimBus::deliver(int sender, const hal::CanFrame& frame) {
  ++port_events_;
  for (const auto& p : ports_) {
    if (p->index_ == sender) continue;
    if (p->rx_.size() >= config_.rx_queue_depth) {
      ++p->rx_overflows_;
      continue;
    }
    p->rx_.push_back(frame);
    ++p->received_;
  }
}

void SimBus::defer(std::uint64_t at_ns, int sender, const hal::CanFrame& frame) {
  deferred_.push_back({at_ns, deferred_seq_++, sender, frame});
}

void SimBus::apply_faults(int sender, const hal::CanFrame& frame, std::uint64_t end_ns) {
  hal::CanFrame out = frame;
  bool deliver_now = true;
  bool held_now = false;
  if (sender != kIntruder) {
    for (FaultRule& r : rules_) {
      if (r.count <= 0 || end_ns < r.not_before_ns || (r.match_id != kAnyId && r.match_id != frame.id)) continue;
      --r.count;
      switch (r.kind) {
        case FaultClass::corruption:
          if (r.byte < out.length) out.data[r.byte] = static_cast<std::uint8_t>(out.data[r.byte] ^ r.xor_mask);
          break;
        case FaultClass::repetition: defer(end_ns + r.delay_ns, sender, frame); break;
        case FaultClass::wrong_sequence:
          held_.push_back({frame.id, sender, out});
          deliver_now = false;
          held_now = true;
          break;
        case FaultClass::loss: deliver_now = false; break;
        case FaultClass::delay:
          defer(end_ns + r.delay_ns, sender, out);
          deliver_now = false;
          break;
        case FaultClass::insertion:
        case FaultClass::masquerade:
          intruder_tx_.push_back({r.frame, end_ns});
          ++queued_;
          break;
        case FaultClass::addressing: out.id = r.new_id; break;
      }
      const bool inserts = r.kind == FaultClass::insertion || r.kind == FaultClass::masquerade;
      fault_events_.push_back({r.kind, end_ns, frame, inserts ? r.frame : out});
      break;  // one rule per frame
    }
  }
  if (deliver_now) deliver(sender, out);
  // A frame held for wrong_sequence goes out right after the next one with its id.
  if (!held_now) {
    for (auto it = held_.begin(); it != held_.end();) {
      if (it->id == frame.id) {
        deliver(it->sender, it->frame);
        it = held_.erase(it);
      } else {
        ++it;
      }
    }
  }
}

void SimBus::flush_deferred(std::uint64_t upto_ns) {
  while (true) {
    auto next = deferred_.end();
    for (auto it = deferred_.begin(); it != deferred_.end(); ++it) {
      if (it->at_ns <= upto_ns &&
          (next == deferred_.end() || it->at_ns < next->at_ns || (it->at_ns == next->at_ns && it->seq < next->seq))) {
        next = it;
      }
    }
    if (next == deferred_.end()) return;
    const Deferred d = *next;
    deferred_.erase(next);
    deliver(d.sender, d.frame);
  }
}

void SimBus::advance_to(std::uint64_t t_ns) {
  if (t_ns < now_ns_) t_ns = now_ns_;
  // Nothing can happen before t: an idle bus, or a frame on the wire past t, with nothing
  // deferred and no port recovering from bus-off. Only the time moves.
  if (deferred_.empty() && bus_off_ports_ == 0 &&
      (in_flight_.active ? in_flight_.end_ns > t_ns : queued_ == 0)) {
    now_ns_ = t_ns;
    return;
  }
  while (true) {
    if (!in_flight_.active) start_next(t_ns);
    std::uint64_t next = kNever;
    if (in_flight_.active) next = in_flight_.end_ns;
    for (const Deferred& d : deferred_) next = std::min(next, d.at_ns);
    for (const auto& p : ports_) {
      if (p->bus_off_) next = std::min(next, p->recover_at_ns_);
    }
    if (next > t_ns) break;
    // Everything due at `next`, in a fixed order: deferred deliveries, recoveries, the frame on the bus.
    flush_deferred(next);
    for (const auto& p : ports_) {
      if (p->bus_off_ && p->recover_at_ns_ <= next) {
        ++port_events_;
        --bus_off_ports_;
        p->bus_off_ = false;
        p->tec_ = 0;
      }
    }
    if (in_flight_.active && in_flight_.end_ns <= next) {
      const InFlight f = in_flight_;
      in_flight_.active = false;
      now_ns_ = f.end_ns;  // frames queued in reaction see this time
      finish(f);
    }
  }
  now_ns_ = t_ns;
}

}  // namespace pvg::target_host
