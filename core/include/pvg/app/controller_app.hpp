// The controller application: the firmware's main loop around the guide engine.
//
//   boot       the model source configures the engine (on a board: the newest valid
//              image); the configuration is checked (bus load ≤ 70 %, deadlines, limits)
//   reset      NMT reset communication, wait for every drive's boot-up message
//   configure  SDO setup of every drive (drive_setup.hpp), all drives in parallel
//   enable     NMT start, SYNC running, each drive stepped to Operation Enabled
//   run        per SYNC: collect feedback → engine tick → send commands
//
// Each SYNC opens a cycle. Feedback frames carry the cycle's SYNC counter and the E2E
// CRC; only frames of the open cycle with a good CRC are used. The cycle is processed
// as soon as every drive's feedback is in, or at the feedback deadline. Missing feedback
// (fault-reaction timings in AppConfig): the last command is held for `hold_cycles`
// cycles; then the guide part of the torque, τ − g(q), is ramped down so it is zero
// `ramp_done_us` after the first missed deadline; the fault latches at `latch_us`.
// Bus-off: torque off at once (latched; the drives' own command deadline stops them).
// Non-finite values: the engine zeroes the guide force; the app never sends a
// non-finite or out-of-limit torque: every command is clamped to the joint's limit and,
// outside the fault ramp, its step to the rate limit, in the drive's units.
// A mode change from the host takes effect at the next engine tick.
//
// poll() does everything that is due at the clock's time; call it often (every few
// tens of µs, or from the CAN receive interrupt and a timer). It never blocks,
// allocates or throws.
#pragma once

#include <array>
#include <cstdint>

#include "pvg/app/boot.hpp"
#include "pvg/app/config.hpp"
#include "pvg/app/drive_setup.hpp"
#include "pvg/app/log_line.hpp"
#include "pvg/app/scalar_io.hpp"
#include "pvg/app/status_codes.hpp"
#include "pvg/can/emcy.hpp"
#include "pvg/can/host_link.hpp"
#include "pvg/can/nmt.hpp"
#include "pvg/can/pdo.hpp"
#include "pvg/can/sync.hpp"
#include "pvg/guide/engine.hpp"
#include "pvg/hal/can.hpp"
#include "pvg/hal/clock.hpp"
#include "pvg/hal/log.hpp"
#include "pvg/hal/watchdog.hpp"

namespace pvg::app {

// The board services the app uses, injected at construction.
struct AppHal {
  hal::CanRef can;
  hal::ClockRef clock;
  hal::WatchdogRef watchdog;
  hal::LogRef log;
};

template <typename S, typename L = DefaultLimits>
class ControllerApp {
 public:
  using Engine = GuideEngine<S, L>;
  using Config = AppConfig<S, L::kMaxDof>;
  using JointVector = typename Engine::JointVector;
  static constexpr int kMaxDof = L::kMaxDof;

  // What happened in the last processed cycle (for telemetry, tests and tools).
  struct CycleReport {
    std::uint32_t index = 0;         // processed cycles since start
    std::uint8_t sync_counter = 0;
    hal::Micros sync_us = 0;         // when its SYNC was sent
    hal::Micros processed_us = 0;
    bool complete = false;           // every drive's feedback was in
    bool ticked = false;             // the engine ran on it
    int missing_run = 0;             // consecutive cycles with feedback missing
    S guide_scale{S(1)};             // 1 normal, 0..1 while ramping after missing feedback
    JointVector q_rad{JointVector::Zero()};       // the state the engine ran on
    JointVector qd_radps{JointVector::Zero()};
    std::array<std::int16_t, kMaxDof> torque_permille{};  // the command sent
    std::array<std::uint16_t, kMaxDof> controlword{};
  };

  ControllerApp(const AppHal& hal, const Config& config, ModelSource<Engine> source) noexcept
      : hal_(hal), config_(config), source_(source) {}

  void poll() noexcept {
    const hal::Micros now = hal_.clock.now_us();
    watch_bus(now);
    hal::CanFrame f;
    while (hal_.can.receive(f)) dispatch(f, now);
    switch (state_) {
      case AppState::booting: boot(now); break;
      case AppState::resetting_nodes: wait_for_boot_up(now); break;
      case AppState::configuring_drives: configure_drives(now); break;
      case AppState::enabling_drives:
      case AppState::running:
      case AppState::disabled:
      case AppState::fault: cyclic(now); break;
    }
    send_counter_dump();
  }

  AppState state() const noexcept { return state_; }
  FaultCause fault_cause() const noexcept { return fault_; }
  std::uint32_t counter(Counter c) const noexcept { return counters_[static_cast<std::size_t>(c)]; }
  const Engine& engine() const noexcept { return engine_; }
  const CycleReport& last_cycle() const noexcept { return report_; }
  const Config& config() const noexcept { return config_; }
  ConfigCheck config_check() const noexcept { return config_check_; }
  BootResult boot_result() const noexcept { return boot_result_; }
  GuideMode mode() const noexcept { return engine_.mode(); }
  bool cyclic_running() const noexcept { return sync_started_; }
  std::uint32_t period_us() const noexcept { return period_us_; }
  can::cia402::PowerState drive_state(int j) const noexcept { return drives_[idx(j)].power; }
  std::uint32_t rated_torque_mnm(int j) const noexcept { return drives_[idx(j)].rated_mnm; }
  const DriveSetup& drive_setup(int j) const noexcept { return drives_[idx(j)].setup; }
  std::uint16_t last_emcy(int j) const noexcept { return drives_[idx(j)].last_emcy; }
  // Torque in N m that a command in ‰ means for joint j.
  S permille_to_nm(int j, std::int32_t permille) const noexcept {
    if constexpr (kIsFixed<S>) {
      return ratio<S>(std::int64_t{permille} * drives_[idx(j)].rated_mnm, 1'000'000);
    } else {
      return from_int<S>(permille) * from_int<S>(drives_[idx(j)].rated_mnm) * math::cst<S>(1e-6);
    }
  }

 private:
  static constexpr std::size_t idx(int j) noexcept { return static_cast<std::size_t>(j); }

  struct DriveSlot {
    DriveSetup setup{};
    bool booted = false;
    can::NmtState nmt = can::NmtState::boot_up;
    hal::Micros last_heartbeat_us = 0;
    can::cia402::PowerState power = can::cia402::PowerState::not_ready_to_switch_on;
    std::uint16_t controlword = 0;
    std::uint32_t rated_mnm = 0;
    std::int16_t limit_permille = 0;  // |command| ≤ this
    std::int16_t step_permille = 1;   // |command step| ≤ this (rate limit)
    S rad_per_count{};
    std::uint8_t parts_current = 0;   // feedback parts received for the open/last cycle
    std::uint8_t parts_previous = 0;  // for the cycle before
    can::DriveFeedback feedback{};    // values of the current cycle
    std::uint16_t last_emcy = 0;
  };

  // ---- helpers ----
  void count(Counter c) noexcept { ++counters_[static_cast<std::size_t>(c)]; }
  void log(hal::LogLevel level, const LogLine& line) noexcept { hal_.log.write(level, line.view()); }
  void send(const hal::CanFrame& f) noexcept {
    if (bus_off_) return;
    if (hal_.can.send(f) != hal::SendResult::ok) count(Counter::tx_failed);
  }
  void set_state(AppState s, hal::Micros now) noexcept {
    if (s == state_) return;
    LogLine l;
    l << "app: " << to_string(state_) << " -> " << to_string(s);
    log(hal::LogLevel::info, l);
    state_ = s;
    state_since_us_ = now;
  }
  void latch(FaultCause cause, hal::Micros now, int drive = -1) noexcept {
    if (state_ == AppState::fault) return;
    fault_ = cause;
    count(Counter::fault_latched);
    LogLine l;
    l << "app: fault latched: " << to_string(cause);
    if (drive >= 0) l << " (drive " << static_cast<std::uint32_t>(drive + 1) << ")";
    log(hal::LogLevel::error, l);
    set_state(AppState::fault, now);
  }

  // ---- bus state ----
  void watch_bus(hal::Micros now) noexcept {
    const hal::ErrorState es = hal_.can.error_state();
    if (es == hal::ErrorState::bus_off && !bus_off_) {
      bus_off_ = true;
      count(Counter::bus_off);
      // Torque off at once: nothing more is commanded; when the controller is back,
      // the first commands are quick stop with zero torque.
      for (auto& p : report_.torque_permille) p = 0;
      latch(FaultCause::bus_off, now);
    } else if (es != hal::ErrorState::bus_off && bus_off_) {
      bus_off_ = false;
      LogLine l;
      l << "app: CAN controller back from bus-off";
      log(hal::LogLevel::warning, l);
    }
    const bool passive = es == hal::ErrorState::error_passive;
    if (passive && !error_passive_) count(Counter::error_passive);
    error_passive_ = passive;
  }

  // ---- boot ----
  void boot(hal::Micros now) noexcept {
    boot_result_ = source_.load(engine_);
    if (!boot_result_.ok || !engine_.configured() || engine_.guide_count() < 1) {
      LogLine l;
      l << "app: boot failed: code " << static_cast<std::uint32_t>(boot_result_.code) << ": " << boot_result_.reason;
      log(hal::LogLevel::error, l);
      if (boot_result_.ok) boot_result_ = {false, 0, "the model source left the engine without guides"};
      latch(FaultCause::boot_failed, now);
      return;
    }
    const std::uint32_t rate = engine_.params().tick_rate_hz;
    config_check_ = check_app_config(config_, engine_.chain().dof, rate, engine_.guide_count());
    if (config_check_ != ConfigCheck::ok) {
      LogLine l;
      l << "app: configuration rejected: " << to_string(config_check_);
      log(hal::LogLevel::error, l);
      latch(FaultCause::config_rejected, now);
      return;
    }
    period_us_ = 1'000'000u / rate;
    deadline_us_ = static_cast<std::uint32_t>(std::uint64_t{period_us_} * config_.feedback_deadline_permille / 1000u);
    telemetry_every_ = rate / config_.telemetry_hz;
    hold_cycles_ = config_.hold_cycles;
    ramp_zero_cycle_ = static_cast<int>(config_.ramp_done_us / period_us_) + 1;  // missing_run at which scale is 0
    latch_cycle_ = static_cast<int>(config_.latch_us / period_us_) + 1;
    for (int j = 0; j < config_.drives; ++j) {
      DriveSlot& d = drives_[idx(j)];
      d = DriveSlot{};
      const JointDrive<S>& jd = config_.joints[idx(j)];
      d.rad_per_count = math::cst<S>(6.283185307179586) / from_int<S>(jd.counts_per_rev);
    }
    pending_mode_ = engine_.mode();
    armed_.fill(true);
    send(can::encode_nmt(can::NmtCommand::reset_communication, can::kAllNodes));
    set_state(AppState::resetting_nodes, now);
  }

  void wait_for_boot_up(hal::Micros now) noexcept {
    bool all = true;
    for (int j = 0; j < config_.drives; ++j) all = all && drives_[idx(j)].booted;
    if (all) {
      for (int j = 0; j < config_.drives; ++j) {
        DriveSetupValues v;
        v.reaction = config_.lost_comm_reaction;
        v.heartbeat_ms = config_.drive_heartbeat_ms;
        v.command_timeout_ms = config_.drive_command_timeout_ms;
        v.torque_limit_mnm = static_cast<std::uint32_t>(
            round_scaled(config_.joints[idx(j)].torque_limit_nm, 1000, 1, 1, 2'000'000'000));
        drives_[idx(j)].setup.start(static_cast<can::NodeId>(j + 1), v, config_.sdo_timeout_us);
      }
      set_state(AppState::configuring_drives, now);
      return;
    }
    if (now - state_since_us_ > config_.boot_timeout_us) {
      for (int j = 0; j < config_.drives; ++j) {
        if (!drives_[idx(j)].booted) {
          latch(FaultCause::boot_timeout, now, j);
          return;
        }
      }
    }
  }

  void configure_drives(hal::Micros now) noexcept {
    bool all_done = true;
    for (int j = 0; j < config_.drives; ++j) {
      DriveSlot& d = drives_[idx(j)];
      hal::CanFrame f;
      const std::uint32_t timeouts_before = d.setup.timeouts();
      if (d.setup.poll(now, f)) send(f);
      if (d.setup.timeouts() != timeouts_before) count(Counter::sdo_timeout);
      if (d.setup.state() == SetupState::failed) {
        LogLine l;
        l << "app: drive " << static_cast<std::uint32_t>(j + 1) << " setup failed at object ";
        l.hex(d.setup.current_object().index, 4) << ":" << static_cast<std::uint32_t>(d.setup.current_object().subindex);
        if (d.setup.failure() == SetupFailure::abort) l.hex(d.setup.abort_code(), 8);
        log(hal::LogLevel::error, l);
        latch(FaultCause::sdo_failed, now, j);
        return;
      }
      all_done = all_done && d.setup.state() == SetupState::done;
    }
    if (!all_done) return;
    for (int j = 0; j < config_.drives; ++j) {
      DriveSlot& d = drives_[idx(j)];
      d.rated_mnm = d.setup.rated_torque_mnm();
      d.limit_permille = static_cast<std::int16_t>(
          round_scaled(config_.joints[idx(j)].torque_limit_nm, 1'000'000, d.rated_mnm, 0, 32767));
      // Rounded down: a step in ‰ never exceeds the rate limit in N m.
      std::int32_t down = 1;
      if constexpr (kIsFixed<S>) {
        down = floor_scaled(engine_.params().torque_step_cap_nm, 1'000'000, d.rated_mnm, 1, 32767);
      } else {
        const S step = engine_.params().torque_step_cap_nm * math::cst<S>(1e6) / from_int<S>(d.rated_mnm);
        down = round_clamped(step - math::cst<S>(0.5), 1, 32767);
      }
      d.step_permille = static_cast<std::int16_t>(down);
      d.last_heartbeat_us = now;
    }
    send(can::encode_nmt(can::NmtCommand::start, can::kAllNodes));
    sync_started_ = true;
    next_sync_us_ = now;
    hal_.watchdog.start(8 * period_us_ > 20'000 ? 8 * period_us_ : 20'000);
    set_state(config_.enable_on_boot ? AppState::enabling_drives : AppState::disabled, now);
  }

  // ---- receive ----
  void dispatch(const hal::CanFrame& f, hal::Micros now) noexcept {
    can::FeedbackPiece piece;
    switch (can::decode_feedback(f, config_.profile, config_.drives, piece)) {
      case can::PdoDecode::ok: on_feedback(piece); return;
      case can::PdoDecode::wrong_crc: count(Counter::e2e_crc_error); return;
      case can::PdoDecode::wrong_format: count(Counter::wrong_format); return;
      case can::PdoDecode::not_mine: break;
    }
    can::NodeId node = 0;
    can::NmtState nmt;
    if (can::decode_heartbeat(f, node, nmt)) {
      on_heartbeat(node, nmt, now);
      return;
    }
    can::Emergency e;
    if (can::decode_emcy(f, node, e)) {
      on_emcy(node, e, now);
      return;
    }
    const can::NodeId sdo_node = can::id::node_of(f.id, can::id::kSdoResponseBase);
    if (sdo_node >= 1 && sdo_node <= config_.drives) {
      can::SdoMessage m;
      if (!can::decode_sdo(f, true, m)) {
        count(Counter::wrong_format);
        return;
      }
      if (m.kind == can::SdoKind::abort) count(Counter::sdo_abort);
      drives_[idx(sdo_node - 1)].setup.on_response(m);
      return;
    }
    can::HostCommand hc;
    switch (can::decode_host_command(f, config_.profile, hc)) {
      case can::HostDecode::ok: on_host_command(hc, now); return;
      case can::HostDecode::wrong_crc:
      case can::HostDecode::wrong_format: count(Counter::host_command_rejected); return;
      case can::HostDecode::not_mine: break;
    }
    count(Counter::unknown_frame);
  }

  void on_feedback(const can::FeedbackPiece& p) noexcept {
    DriveSlot& d = drives_[idx(p.node - 1)];
    const std::uint8_t parts = p.parts;
    if (sync_started_ && p.counter == sync_counter_) {
      if (d.parts_current & parts) {
        count(Counter::e2e_repeated);
        return;
      }
      if (!cycle_open_) {
        count(Counter::feedback_late);
        d.parts_current = static_cast<std::uint8_t>(d.parts_current | parts);  // a second copy is a repetition
        return;
      }
      d.parts_current = static_cast<std::uint8_t>(d.parts_current | parts);
      if (parts & can::kStatusAndPosition) {
        d.feedback.statusword = p.values.statusword;
        d.feedback.position_counts = p.values.position_counts;
      }
      if (parts & can::kVelocity) d.feedback.velocity_counts_per_s = p.values.velocity_counts_per_s;
      return;
    }
    if (sync_started_ && p.counter == can::previous_sync_counter(sync_counter_)) {
      if (d.parts_previous & parts) {
        count(Counter::e2e_repeated);
      } else if (d.parts_current != 0) {
        count(Counter::e2e_wrong_sequence);  // older than a frame already received
        d.parts_previous = static_cast<std::uint8_t>(d.parts_previous | parts);
      } else {
        count(Counter::feedback_late);
        d.parts_previous = static_cast<std::uint8_t>(d.parts_previous | parts);
      }
      return;
    }
    count(Counter::e2e_wrong_sequence);
  }

  void on_heartbeat(can::NodeId node, can::NmtState nmt, hal::Micros now) noexcept {
    if (node < 1 || node > config_.drives) {
      count(Counter::unknown_frame);
      return;
    }
    DriveSlot& d = drives_[idx(node - 1)];
    d.last_heartbeat_us = now;
    d.nmt = nmt;
    if (nmt == can::NmtState::boot_up) {
      if (state_ == AppState::resetting_nodes) {
        d.booted = true;
      } else if (sync_started_ && state_ != AppState::fault) {
        latch(FaultCause::drive_fault, now, node - 1);  // a drive rebooted under us
      }
    } else if (nmt != can::NmtState::operational && (state_ == AppState::running || state_ == AppState::disabled)) {
      // (While enabling, a heartbeat sent just before the drive saw NMT start may still arrive.)
      latch(FaultCause::drive_fault, now, node - 1);
    }
  }

  void on_emcy(can::NodeId node, const can::Emergency& e, hal::Micros now) noexcept {
    if (node < 1 || node > config_.drives) {
      count(Counter::unknown_frame);
      return;
    }
    drives_[idx(node - 1)].last_emcy = e.error_code;
    if (e.error_code == can::emcy_code::kNoError) return;
    count(Counter::emergency);
    LogLine l;
    l << "app: EMCY from drive " << static_cast<std::uint32_t>(node) << ": ";
    l.hex(e.error_code, 4);
    log(hal::LogLevel::warning, l);
    if (state_ == AppState::enabling_drives || state_ == AppState::running) latch(FaultCause::emergency, now, node - 1);
  }

  void on_host_command(const can::HostCommand& c, hal::Micros now) noexcept {
    if (have_host_sequence_ && c.sequence == last_host_sequence_) {
      count(Counter::host_command_rejected);  // a repetition: already acted on
      return;
    }
    have_host_sequence_ = true;
    last_host_sequence_ = c.sequence;
    can::HostResult r = can::HostResult::accepted;
    switch (c.kind) {
      case can::HostCommandKind::set_mode:
        if (c.argument > static_cast<std::uint8_t>(GuideMode::hard)) {
          r = can::HostResult::bad_argument;
        } else {
          pending_mode_ = static_cast<GuideMode>(c.argument);
        }
        break;
      case can::HostCommandKind::enable:
        if (!sync_started_ || (state_ == AppState::fault && !recoverable(fault_))) {
          r = can::HostResult::not_now;
        } else if (state_ == AppState::fault || state_ == AppState::disabled) {
          fault_ = FaultCause::none;
          missing_run_ = 0;
          set_state(AppState::enabling_drives, now);
        }
        break;
      case can::HostCommandKind::disable:
        if (state_ == AppState::running || state_ == AppState::enabling_drives) {
          set_state(AppState::disabled, now);
        } else if (state_ != AppState::disabled) {
          r = can::HostResult::not_now;
        }
        break;
      case can::HostCommandKind::read_counter:
        if (c.argument == can::kAllCounters) {
          dump_next_ = 0;
        } else if (c.argument < kCounterCount) {
          send(can::encode_host_counter(config_.profile, host_tx_counter_++,
                                        {c.argument, counters_[c.argument]}));
        } else {
          r = can::HostResult::bad_argument;
        }
        break;
      default: r = can::HostResult::unknown_command; break;
    }
    if (r != can::HostResult::accepted) count(Counter::host_command_rejected);
    send(can::encode_host_ack(config_.profile, host_tx_counter_++, c, r));
  }

  bool recoverable(FaultCause c) const noexcept {
    if (c == FaultCause::bus_off) return !bus_off_;
    return c != FaultCause::boot_failed && c != FaultCause::config_rejected && c != FaultCause::sdo_failed &&
           c != FaultCause::boot_timeout;
  }

  void send_counter_dump() noexcept {
    // A full dump goes out two frames per poll so it never floods the transmit queue.
    for (int k = 0; k < 2 && dump_next_ < kCounterCount; ++k, ++dump_next_) {
      const auto kind = static_cast<std::uint8_t>(dump_next_);
      send(can::encode_host_counter(config_.profile, host_tx_counter_++, {kind, counters_[kind]}));
    }
  }

  // ---- cyclic ----
  void cyclic(hal::Micros now) noexcept {
    if (cycle_open_) {
      bool complete = true;
      for (int j = 0; j < config_.drives; ++j) complete = complete && drives_[idx(j)].parts_current == can::kAllFeedback;
      if (complete || now - sync_sent_us_ >= deadline_us_ || now >= next_sync_us_) process_cycle(now, complete);
    }
    if (!sync_started_ || now < next_sync_us_) return;
    if (now - next_sync_us_ >= period_us_) {
      // Polled too late for one or more SYNCs: count them and re-align, never burst.
      const hal::Micros missed = (now - next_sync_us_) / period_us_;
      for (hal::Micros k = 0; k < missed; ++k) count(Counter::overrun);
      next_sync_us_ += missed * period_us_;
    }
    sync_counter_ = can::next_sync_counter(sync_counter_);
    for (int j = 0; j < config_.drives; ++j) {
      DriveSlot& d = drives_[idx(j)];
      d.parts_previous = d.parts_current;
      d.parts_current = 0;
    }
    send(can::encode_sync(sync_counter_));
    sync_sent_us_ = now;
    next_sync_us_ += period_us_;
    cycle_open_ = true;
  }

  void process_cycle(hal::Micros now, bool complete) noexcept {
    cycle_open_ = false;
    if (now >= next_sync_us_) count(Counter::overrun);
    CycleReport& r = report_;
    ++r.index;
    r.sync_counter = sync_counter_;
    r.sync_us = sync_sent_us_;
    r.processed_us = now;
    r.complete = complete;
    r.ticked = false;

    // Drive states from the statuswords that arrived this cycle.
    for (int j = 0; j < config_.drives; ++j) {
      DriveSlot& d = drives_[idx(j)];
      if (d.parts_current & can::kStatusAndPosition) {
        can::cia402::PowerState s;
        if (can::cia402::decode_state(d.feedback.statusword, s)) {
          if (s == can::cia402::PowerState::fault && d.power != s) count(Counter::drive_fault);
          d.power = s;
        }
      }
    }
    check_heartbeats(now);
    if (complete) {
      missing_run_ = 0;
      r.guide_scale = S(1);
    } else {
      count(Counter::feedback_missing);
      ++missing_run_;
    }
    r.missing_run = missing_run_;

    switch (state_) {
      case AppState::running: run_cycle(now, complete); break;
      case AppState::enabling_drives: enable_cycle(now, complete); break;
      case AppState::disabled: quiet_cycle(false); break;
      case AppState::fault: quiet_cycle(true); break;
      default: break;
    }
    send_commands();
    hal_.watchdog.kick();
    if (telemetry_every_ != 0 && r.index % telemetry_every_ == 0) send_telemetry();
  }

  void check_heartbeats(hal::Micros now) noexcept {
    if (config_.drive_heartbeat_ms == 0 || state_ == AppState::fault) return;
    for (int j = 0; j < config_.drives; ++j) {
      if (now - drives_[idx(j)].last_heartbeat_us > 1000ull * config_.heartbeat_timeout_ms) {
        count(Counter::heartbeat_lost);
        latch(FaultCause::heartbeat_lost, now, j);
        return;
      }
    }
  }

  void run_cycle(hal::Micros now, bool complete) noexcept {
    CycleReport& r = report_;
    if (!complete) {
      degrade(now);
      return;
    }
    for (int j = 0; j < config_.drives; ++j) {
      if (drives_[idx(j)].power != can::cia402::PowerState::operation_enabled) {
        latch(FaultCause::drive_fault, now, j);  // it left Operation Enabled on its own
        quiet_cycle(true);
        return;
      }
    }
    JointVector q = JointVector::Zero(), qd = JointVector::Zero();
    for (int j = 0; j < config_.drives; ++j) {
      const DriveSlot& d = drives_[idx(j)];
      const std::int32_t cpr = config_.joints[idx(j)].counts_per_rev;
      q(j) = angle_from_counts<S>(d.feedback.position_counts, cpr, d.rad_per_count);
      qd(j) = angle_from_counts<S>(d.feedback.velocity_counts_per_s, cpr, d.rad_per_count);
    }
    if (pending_mode_ != engine_.mode()) {
      engine_.set_mode(pending_mode_);  // at this tick boundary; the step limits smooth it
      count(Counter::mode_changes);
    }
    const typename Engine::Output& out = engine_.tick(q, qd);
    r.ticked = true;
    r.q_rad = q;
    r.qd_radps = qd;
    const TickFaults tf = out.faults;
    if (tf.has(TickFault::non_finite_input) || tf.has(TickFault::non_finite_force) || tf.has(TickFault::non_finite_torque)) {
      count(Counter::non_finite);
    }
    if (tf.has(TickFault::force_capped)) count(Counter::force_capped);
    if (tf.has(TickFault::torque_rate_limited)) count(Counter::torque_rate_limited);
    last_gravity_nm_ = out.gravity_nm;
    bool saturated = false, limited = false;
    for (int j = 0; j < config_.drives; ++j) {
      DriveSlot& d = drives_[idx(j)];
      const std::int16_t last = r.torque_permille[idx(j)];
      std::int32_t p = to_permille(j, out.torque_nm(j), last);
      if (p > d.limit_permille || p < -d.limit_permille) {
        p = p > 0 ? d.limit_permille : -d.limit_permille;
        saturated = true;
      }
      if (p > last + d.step_permille || p < last - d.step_permille) {
        p = p > last ? last + d.step_permille : last - d.step_permille;
        limited = true;
      }
      r.torque_permille[idx(j)] = static_cast<std::int16_t>(p);
      d.controlword = can::cia402::control::kEnableOperation;
      last_good_permille_[idx(j)] = r.torque_permille[idx(j)];
    }
    if (saturated) count(Counter::torque_saturated);
    if (limited && !tf.has(TickFault::torque_rate_limited)) count(Counter::torque_rate_limited);
    task_events(out);
  }

  // Missing feedback while running: hold, ramp, latch (see the file comment).
  void degrade(hal::Micros now) noexcept {
    CycleReport& r = report_;
    if (missing_run_ >= latch_cycle_) {
      latch(FaultCause::feedback_lost, now);
      quiet_cycle(true);
      return;
    }
    if (missing_run_ <= hold_cycles_) {
      count(Counter::hold_ticks);
      r.guide_scale = S(1);
      return;  // torque_permille keeps the last command
    }
    count(Counter::ramp_ticks);
    const int ramp_len = ramp_zero_cycle_ - hold_cycles_;
    const int step = missing_run_ - hold_cycles_;
    const S scale = step >= ramp_len ? S(0) : from_int<S>(ramp_len - step) / from_int<S>(ramp_len);
    r.guide_scale = scale;
    for (int j = 0; j < config_.drives; ++j) {
      DriveSlot& d = drives_[idx(j)];
      // τ = g + scale (τ_last − g): the guide's share fades, gravity compensation stays.
      const S last = permille_to_nm(j, last_good_permille_[idx(j)]);
      const S g = last_gravity_nm_(j);
      const S wanted = g + scale * (last - g);
      std::int32_t p = to_permille(j, wanted, r.torque_permille[idx(j)]);
      if (p > d.limit_permille) p = d.limit_permille;
      if (p < -d.limit_permille) p = -d.limit_permille;
      r.torque_permille[idx(j)] = static_cast<std::int16_t>(p);
    }
  }

  // Steps every drive towards Operation Enabled. The command that enables a drive
  // already carries gravity compensation at the measured pose, so the joint is held
  // when its brake releases; the engine's torque-step limit then starts from there.
  void enable_cycle(hal::Micros now, bool complete) noexcept {
    CycleReport& r = report_;
    JointVector hold = JointVector::Zero();
    if (complete) {
      JointVector q = JointVector::Zero();
      for (int j = 0; j < config_.drives; ++j) {
        q(j) = angle_from_counts<S>(drives_[idx(j)].feedback.position_counts, config_.joints[idx(j)].counts_per_rev,
                                    drives_[idx(j)].rad_per_count);
      }
      hold = Engine::Numerics::arm_state(engine_.chain(), q, JointVector::Zero()).gravity_nm;
    }
    bool all_enabled = complete;
    for (int j = 0; j < config_.drives; ++j) {
      DriveSlot& d = drives_[idx(j)];
      d.controlword = can::cia402::controlword_towards_enabled(d.power, d.controlword);
      const bool enabling = complete && (d.power == can::cia402::PowerState::switched_on ||
                                         d.power == can::cia402::PowerState::operation_enabled);
      std::int32_t p = enabling ? to_permille(j, hold(j), 0) : 0;
      if (p > d.limit_permille) p = d.limit_permille;
      if (p < -d.limit_permille) p = -d.limit_permille;
      r.torque_permille[idx(j)] = static_cast<std::int16_t>(p);
      all_enabled = all_enabled && d.power == can::cia402::PowerState::operation_enabled;
    }
    if (all_enabled) {
      engine_.reset();  // carts to the start of their rails
      JointVector sent = JointVector::Zero();
      for (int j = 0; j < config_.drives; ++j) {
        last_good_permille_[idx(j)] = r.torque_permille[idx(j)];
        sent(j) = permille_to_nm(j, r.torque_permille[idx(j)]);
      }
      engine_.seed_torque(sent);
      last_gravity_nm_ = hold;
      set_state(AppState::running, now);
      return;
    }
    if (now - state_since_us_ > config_.enable_timeout_us) {
      for (int j = 0; j < config_.drives; ++j) {
        if (drives_[idx(j)].power != can::cia402::PowerState::operation_enabled) {
          latch(FaultCause::drive_not_enabling, now, j);
          quiet_cycle(true);
          return;
        }
      }
    }
  }

  // Disabled: drives to Switched On. Fault: quick stop. No torque either way.
  void quiet_cycle(bool fault) noexcept {
    for (int j = 0; j < config_.drives; ++j) {
      DriveSlot& d = drives_[idx(j)];
      d.controlword = fault ? can::cia402::control::kQuickStop
                            : can::cia402::controlword_towards_switched_on(d.power, d.controlword);
      report_.torque_permille[idx(j)] = 0;
    }
  }

  std::int32_t to_permille(int j, S torque_nm, std::int16_t fallback) noexcept {
    const DriveSlot& d = drives_[idx(j)];
    if constexpr (kIsFixed<S>) {
      (void)fallback;  // a fixed-point value is always finite
      return round_scaled(torque_nm, 1'000'000, d.rated_mnm, -32767, 32767);
    }
    const S p = torque_nm * math::cst<S>(1e6) / from_int<S>(d.rated_mnm);
    if (!math::is_finite(p)) {
      count(Counter::non_finite);
      return fallback;  // never send a non-finite command: hold the last one
    }
    return round_clamped(p, -32767, 32767);
  }

  void send_commands() noexcept {
    CycleReport& r = report_;
    std::array<can::DriveCommand, can::kMaxDrives> cmds{};
    for (int j = 0; j < config_.drives; ++j) {
      cmds[idx(j)] = {drives_[idx(j)].controlword, r.torque_permille[idx(j)]};
      r.controlword[idx(j)] = drives_[idx(j)].controlword;
    }
    if (config_.profile == can::BusProfile::fd) {
      send(can::encode_fd_command(sync_counter_, cmds.data(), config_.drives));
    } else {
      for (int j = 0; j < config_.drives; ++j) {
        send(can::encode_classic_command(static_cast<can::NodeId>(j + 1), sync_counter_, cmds[idx(j)]));
      }
    }
  }

  void task_events(const typename Engine::Output& out) noexcept {
    for (int n = 0; n < engine_.guide_count(); ++n) {
      const S s = out.phase[idx(n)];
      if (armed_[idx(n)] && !(s < config_.task_complete_phase)) {
        armed_[idx(n)] = false;
        count(Counter::task_complete);
        can::HostEventMessage e;
        e.event = can::HostEvent::task_complete;
        e.guide = static_cast<std::uint8_t>(n);
        e.phase = static_cast<std::uint16_t>(round_scaled(s, 10'000, 1, 0, 65535));
        send(can::encode_host_event(config_.profile, host_tx_counter_++, e));
      } else if (!armed_[idx(n)] && s < config_.task_rearm_phase) {
        armed_[idx(n)] = true;
      }
    }
  }

  void send_telemetry() noexcept {
    const typename Engine::Output& out = engine_.last_output();
    can::HostStatus st;
    st.state = state_;
    st.mode = static_cast<std::uint8_t>(engine_.mode());
    st.fault = fault_;
    st.guides = static_cast<std::uint8_t>(engine_.guide_count());
    bool all = config_.drives > 0;
    for (int j = 0; j < config_.drives; ++j) {
      const bool on = drives_[idx(j)].power == can::cia402::PowerState::operation_enabled;
      all = all && on;
      if (on && j < 8) st.drives_enabled = static_cast<std::uint8_t>(st.drives_enabled | (1u << j));
    }
    if (all) st.flags |= can::status_flag::kDrivesEnabled;
    if (missing_run_ > 0 && state_ == AppState::running) st.flags |= can::status_flag::kDegraded;
    if (state_ == AppState::fault) st.flags |= can::status_flag::kFaultLatched;
    if (error_passive_) st.flags |= can::status_flag::kErrorPassive;
    send(can::encode_host_status(config_.profile, host_tx_counter_++, st));
    can::HostForce fo;
    for (int a = 0; a < 3; ++a) {
      fo.force_centi_n[a] = static_cast<std::int16_t>(round_scaled(out.force_n(a), 100, 1, -32767, 32767));
    }
    send(can::encode_host_force(config_.profile, host_tx_counter_++, fo));
    for (int n = 0; n < engine_.guide_count(); ++n) {
      can::HostGuide g;
      g.guide = static_cast<std::uint8_t>(n);
      g.phase = static_cast<std::uint16_t>(round_scaled(out.phase[idx(n)], 10'000, 1, 0, 65535));
      g.weight = static_cast<std::uint16_t>(round_scaled(out.weight[idx(n)], 10'000, 1, 0, 65535));
      send(can::encode_host_guide(config_.profile, host_tx_counter_++, g));
    }
  }

  AppHal hal_;
  Config config_;
  ModelSource<Engine> source_;
  Engine engine_{};
  AppState state_ = AppState::booting;
  FaultCause fault_ = FaultCause::none;
  BootResult boot_result_{};
  ConfigCheck config_check_ = ConfigCheck::ok;
  hal::Micros state_since_us_ = 0;
  std::array<std::uint32_t, kCounterCount> counters_{};
  std::array<DriveSlot, kMaxDof> drives_{};

  // cycle timing
  std::uint32_t period_us_ = 1000;
  std::uint32_t deadline_us_ = 800;
  std::uint32_t telemetry_every_ = 0;
  bool sync_started_ = false;
  hal::Micros next_sync_us_ = 0;
  hal::Micros sync_sent_us_ = 0;
  std::uint8_t sync_counter_ = 0;
  bool cycle_open_ = false;
  CycleReport report_{};

  // fault reaction
  int hold_cycles_ = 3;
  int ramp_zero_cycle_ = 11;
  int latch_cycle_ = 21;
  int missing_run_ = 0;
  std::array<std::int16_t, kMaxDof> last_good_permille_{};
  JointVector last_gravity_nm_{JointVector::Zero()};
  bool bus_off_ = false;
  bool error_passive_ = false;

  // host link
  GuideMode pending_mode_ = GuideMode::hard;
  bool have_host_sequence_ = false;
  std::uint8_t last_host_sequence_ = 0;
  std::uint8_t host_tx_counter_ = 0;
  int dump_next_ = kCounterCount;
  std::array<bool, L::kMaxGuides> armed_{};
};

}  // namespace pvg::app
