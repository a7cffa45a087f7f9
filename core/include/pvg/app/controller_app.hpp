// The controller application: the firmware's main loop around the guide engine. It
// orchestrates parts that do not depend on the scalar, compiled once in core/src/app:
//   DriveBus        NMT, SDO set-up, heartbeat/EMCY, SYNC, feedback per cycle, commands
//   fault_reaction  missing feedback: hold → ramp → latch
//   HostLinkServer  host commands, acks, telemetry, events, counters
//   UpdateSession   image upload over ISO-TP into the inactive slot (optional, attach_update)
//   AppStatus       the state and the latched fault, logged
// and the two that do: the unit conversions at the bus edge (CommandStage) and the
// engine tick.
//
//   boot       the model source configures the engine (on a board: the newest valid
//              image); the configuration is checked (bus load ≤ 70 %, deadlines, limits)
//   reset      NMT reset communication, wait for every drive's boot-up
//   configure  SDO setup of every drive (drive_setup.hpp), all drives in parallel
//   enable     NMT start, SYNC running, each drive stepped to Operation Enabled
//   run        per SYNC: collect feedback → engine tick → send commands
//
// Trial images (test and confirm, image_boot.hpp): when the source says the model is on
// trial, the app confirms it after `trial_confirm_cycles` healthy cycles in `running`.
// Any fault it latches before that — a refused configuration, a failed boot, a drive,
// bus or feedback fault — reverts: the fault is logged, the drives are reset and the app
// boots again from the source, which gives the previous model. A reset or power cut
// during the trial reverts the same way at the next boot (the slot's attempt mark).
// After a fault of the moving arm (a drive, bus, feedback or sender fault, overspeed) the
// previous model comes up disabled and waits for the host's enable, as that fault would
// without a trial; after a refusal before the arm moved (configuration, boot, set-up,
// enabling) it comes up as it would at power-on.
//
// Bus-off: torque off at once (latched; the drives' own command deadline stops them).
// Non-finite values: the engine zeroes the guide force; the app never sends a
// non-finite or out-of-limit torque (torque_output.hpp). A mode change from the host
// takes effect at the next engine tick. poll() does everything that is due at the
// clock's time; call it often (every few tens of µs, or from the CAN receive interrupt
// and a timer). It never blocks, allocates or throws.
#pragma once

#include <array>
#include <cstdint>
#include <new>
#include <type_traits>

#include "pvg/app/app_status.hpp"
#include "pvg/app/boot.hpp"
#include "pvg/app/bus_port.hpp"
#include "pvg/app/bus_units.hpp"
#include "pvg/app/command_auth.hpp"
#include "pvg/app/command_stage.hpp"
#include "pvg/app/config.hpp"
#include "pvg/app/drive_bus.hpp"
#include "pvg/app/fault_reaction.hpp"
#include "pvg/app/guide_swap.hpp"
#include "pvg/app/host_link_server.hpp"
#include "pvg/app/image_rules.hpp"
#include "pvg/app/escape_watch.hpp"
#include "pvg/app/task_events.hpp"
#include "pvg/app/update_session.hpp"
#include "pvg/fixed/engine.hpp"
#include "pvg/guide/engine.hpp"
#include "pvg/hal/watchdog.hpp"

namespace pvg::app {

// The board services the app uses, injected at construction; they outlive the app.
struct AppHal {
  hal::Can& can;
  hal::Clock& clock;
  hal::Watchdog& watchdog;
  hal::Log& log;
};

template <typename S, typename L = DefaultLimits>
class ControllerApp {
 public:
  using Engine = GuideEngine<S, L>;
  using Config = AppConfig<S, L::kMaxDof>;
  using JointVector = typename Engine::JointVector;
  static constexpr int kMaxDof = L::kMaxDof;
  static_assert(kMaxDof <= kMaxDrives, "one drive per joint");

  // What happened in the last processed cycle (for telemetry, tests and tools).
  struct CycleReport : CycleRecord {
    S guide_scale{S(1)};  // 1 normal, 0..1 while ramping after missing feedback
    JointVector q_rad{JointVector::Zero()};  // the state the engine ran on
    JointVector qd_radps{JointVector::Zero()};
  };

  ControllerApp(const AppHal& hal, const Config& config, ModelSource<Engine>& source) noexcept
      : hal_(hal), board_config_(config), config_(config), source_(&source), status_(hal.log, counters_),
        port_(hal.can, counters_), bus_(port_, counters_, report_), host_(port_, counters_, config.profile), stage_(bus_, report_, counters_) {}

  void poll() noexcept {
    const hal::Micros now = hal_.clock.now_us();
    watch_bus(now);
    hal::CanFrame f;
    while (port_.receive(f)) dispatch(f, now);
    switch (status_.state()) {
      case AppState::booting: boot(now); break;
      case AppState::resetting_nodes: wait_for_boot_up(now); break;
      case AppState::configuring_drives: configure_drives(now); break;
      default:
        if (bus_.close_cycle_if_due(now)) {
          process_cycle(now);
          cycle_ran_ = true;
        }
        bus_.open_cycle_if_due(now);
    }
    host_.continue_counter_dump();
    if (update_ != nullptr && !cycle_ran_) {  // idle time: not in a control cycle's poll
      update_->poll(now, port_);
      if (swap_search_.active()) {
        continue_swap(now);
      } else if (config_.hot_swap && update_->committed() != nullptr) {
        start_swap(now);
      }
    }
    cycle_ran_ = false;
    if (revert_pending_) revert_trial(now);
  }

  // The image update over the bus (update_session.hpp): frames on 0x6A0 go to `session`,
  // which works in the polls that run no control cycle and judges an upload at commit by
  // this board's rules, as boot would. Without one the app ignores them
  // (counted as unknown frames), as before.
  void attach_update(UpdateSession& session) noexcept {
    update_ = &session;
    if (auth_ != nullptr) session.attach_auth(*auth_);
    session.set_board_rule(
        [](const void* self, const ImageFacts& facts) noexcept {
          return to_image_reason(check_image_on_board(static_cast<const ControllerApp*>(self)->board_config_, facts));
        },
        this);
  }
  const UpdateSession* update() const noexcept { return update_; }

  // Authenticated commands (command_auth.hpp), for a board whose key area holds a MAC key:
  // from now on set_mode, enable, disable and every update command but status are acted
  // on only when `auth` finds their MAC and freshness right. Without it, as before.
  void attach_command_auth(CommandAuth& auth) noexcept {
    auth_ = &auth;
    auth.count_into(counters_);
    host_.attach_auth(auth);
    if (update_ != nullptr) update_->attach_auth(auth);
  }

  AppState state() const noexcept { return status_.state(); }
  FaultCause fault_cause() const noexcept { return status_.fault(); }
  std::uint32_t counter(Counter c) const noexcept { return counters_[c]; }
  // The CAN controller's TEC and REC and the frames it lost, as read this poll.
  const hal::CanErrorCounters& can_errors() const noexcept { return port_.error_counters(); }
  const Engine& engine() const noexcept { return engine_; }
  const CycleReport& last_cycle() const noexcept { return report_; }
  const Config& config() const noexcept { return config_; }
  ConfigCheck config_check() const noexcept { return config_check_; }
  BootResult boot_result() const noexcept { return boot_result_; }
  // The model running is a trial not confirmed yet.
  bool on_trial() const noexcept { return trial_; }
  // Trials reverted since start, and the fault that reverted the last one.
  std::uint32_t trial_reverts() const noexcept { return trial_reverts_; }
  FaultCause reverted_fault() const noexcept { return reverted_fault_; }
  // Hot swaps done since start, and the result of the last attempt (guide_swap.hpp).
  std::uint32_t swaps() const noexcept { return swaps_; }
  SwapCheck last_swap() const noexcept { return last_swap_; }
  // The idle-poll steps of the last swap's phase search (guide_swap.hpp), and whether one runs.
  std::uint32_t swap_search_steps() const noexcept { return swap_search_.steps(); }
  bool swap_searching() const noexcept { return swap_search_.active(); }
  GuideMode mode() const noexcept { return engine_.mode(); }
  bool cyclic_running() const noexcept { return bus_.cyclic_running(); }
  std::uint32_t period_us() const noexcept { return bus_.period_us(); }
  const DriveBus::Drive& drive(int j) const noexcept { return bus_.drive(j); }
  // Torque in N m that a command in ‰ means for joint j.
  S permille_to_nm(int j, std::int32_t permille) const noexcept { return stage_.torque_nm(j, permille); }

 private:
  static constexpr std::size_t idx(int j) noexcept { return static_cast<std::size_t>(j); }
  void latch(FaultCause cause, hal::Micros now, int drive = -1) noexcept {
    status_.latch(cause, now, drive);
    if (trial_) revert_pending_ = true;  // done at the end of this poll, after the fault's reaction
  }

  // A trial failed before its confirm: back to `booting`, where the source gives the
  // previous model; every drive is reset again on the way up.
  void revert_trial(hal::Micros now) noexcept {
    revert_pending_ = false;
    trial_ = false;
    reverted_fault_ = status_.fault();
    wait_for_host_ = arm_fault(reverted_fault_);
    ++trial_reverts_;
    status_.log(hal::LogLevel::error, LogLine() << "app: trial image refused (" << to_string(reverted_fault_)
                                                << "): reverting to the previous image");
    report_.torque_permille.fill(0);
    // Forget the cycle and every drive: a new DriveBus, built in place (placement new, no
    // allocation; assigning a temporary would put its 8 KB on the stack of this poll).
    static_assert(std::is_trivially_destructible_v<DriveBus>);
    ::new (static_cast<void*>(&bus_)) DriveBus(port_, counters_, report_);
    status_.clear_fault();
    status_.set(AppState::booting, now);
  }

  // Hot swap (guide_swap.hpp), part 1: the checks, then the new guides' phase searches in
  // the idle polls that follow (continue_swap); part 2 installs the set between two ticks.
  void start_swap(hal::Micros now) noexcept {
    const image::ImageIndex<DefaultLimits>& next = *update_->committed();
    update_->take_committed();  // one attempt per commit
    if (const SwapCheck c = swap_ready(); c != SwapCheck::ok) return swap_refused(c);
    if constexpr (std::is_same_v<L, DefaultLimits>) {
      swap_next_ = &next;
      swap_slot_ = update_->target_slot();
      swap_search_.start(next, carts_kept_by(next), stage_.measured(false));
      continue_swap(now);
    }
  }

  void continue_swap(hal::Micros now) noexcept {
    if constexpr (std::is_same_v<L, DefaultLimits>) {
      if (update_->open()) {  // its begin erased the slot, and its commit will reuse the model
        swap_search_.cancel();
        return swap_refused(SwapCheck::superseded);
      }
      const auto load = [this](int n, typename Engine::Model& out) noexcept {
        return source_->load_guide(*swap_next_, swap_slot_, n, out);
      };
      if (!swap_search_.step(engine_, load)) return;
      swap_search_.cancel();
      install_swap(*swap_next_, swap_slot_, now);
    } else {
      (void)now;
    }
  }

  void swap_refused(SwapCheck c) noexcept {
    last_swap_ = c;
    status_.log(hal::LogLevel::warning, LogLine() << "app: hot swap " << to_string(c));
  }

  // Part 2, between two ticks: the committed image's guides replace the running ones, and
  // that image is the trial from now on.
  void install_swap(const image::ImageIndex<DefaultLimits>& next, int slot, hal::Micros now) noexcept {
    int kept = 0;
    last_swap_ = swap_guides(next, slot, now, kept);
    if (last_swap_ != SwapCheck::ok) {
      status_.log(hal::LogLevel::warning, LogLine() << "app: hot swap " << to_string(last_swap_));
      return;
    }
    ++swaps_;
    status_.log(hal::LogLevel::info, LogLine() << "app: hot swap: " << static_cast<std::uint32_t>(next.guide_count)
                                               << " guides (" << static_cast<std::uint32_t>(kept)
                                               << " kept their phase), image " << next.header.sequence << " on trial");
  }

  SwapCheck swap_ready() const noexcept {
    const AppState state = status_.state();
    if (state == AppState::fault || revert_pending_ || report_.missing_run > 0) return SwapCheck::fault_hold;
    if (state != AppState::running && state != AppState::disabled) return SwapCheck::not_ready;
    if (trial_) return SwapCheck::on_trial;
    if constexpr (!std::is_same_v<L, DefaultLimits>) return SwapCheck::not_supported;
    return SwapCheck::ok;
  }

  // For each guide of `next`, the running guide with its id (its cart is kept), else −1.
  std::array<int, L::kMaxGuides> carts_kept_by(const image::ImageIndex<L>& next) const noexcept {
    std::array<int, L::kMaxGuides> from{};
    from.fill(-1);
    for (int n = 0; n < next.guide_count; ++n) {
      for (int o = 0; o < engine_.guide_count(); ++o) {
        if (next.guides[idx(n)].id == source_->guide_id(o)) from[idx(n)] = o;
      }
    }
    return from;
  }

  // The checks again (things may have changed during the search), the attempt mark, the
  // set installed with the phases the search found.
  SwapCheck swap_guides(const image::ImageIndex<DefaultLimits>& next, int slot, hal::Micros now, int& kept) noexcept {
    if (const SwapCheck c = swap_ready(); c != SwapCheck::ok) return c;
    if constexpr (!std::is_same_v<L, DefaultLimits>) {
      (void)next, (void)slot, (void)now, (void)kept;
      return SwapCheck::not_supported;
    } else {
      const std::array<int, L::kMaxGuides> from = carts_kept_by(next);
      for (int n = 0; n < next.guide_count; ++n) kept += from[idx(n)] >= 0 ? 1 : 0;
      if (const SwapCheck a = source_->adopt(next, slot); a != SwapCheck::ok) return a;
      trial_ = true;  // from here on as if booted on trial
      healthy_cycles_ = 0;
      confirm_failed_ = false;
      const Status s = engine_.install_guides(
          next.guide_count,
          [this, &next, slot](int n, typename Engine::Model& out) noexcept {
            return source_->load_guide(next, slot, n, out);
          },
          from, swap_search_.phases());
      if (s != Status::ok) {
        status_.log(hal::LogLevel::error, LogLine() << "app: hot swap: guide refused: " << to_string(s));
        latch(FaultCause::boot_failed, now);  // torque off; the trial reverts to the previous image
        return SwapCheck::guide_refused;
      }
      tasks_.arm_all();  // guide indices may have moved
      escape_.reset();
      return SwapCheck::ok;
    }
  }

  // After the cycle's commands are out: a trial that ran long enough becomes permanent.
  void confirm_trial_if_due() noexcept {
    if (!trial_ || confirm_failed_ || status_.state() != AppState::running || !report_.complete) return;
    if (++healthy_cycles_ < config_.trial_confirm_cycles) return;
    if (source_->confirm()) {
      trial_ = false;
      status_.log(hal::LogLevel::info,
                  LogLine() << "app: trial image confirmed after " << healthy_cycles_ << " cycles");
    } else {
      confirm_failed_ = true;  // a NOR mark is written once: no retry; it stays a trial
      status_.log(hal::LogLevel::error, LogLine() << "app: trial image confirm failed: it reverts at the next boot");
    }
  }

  void watch_bus(hal::Micros now) noexcept {
    const BusPort::Change change = port_.watch();
    if (change == BusPort::Change::entered_bus_off) {
      report_.torque_permille.fill(0);  // torque off at once; after recovery: quick stop, zero torque
      latch(FaultCause::bus_off, now);
    } else if (change == BusPort::Change::left_bus_off) {
      status_.log(hal::LogLevel::warning, LogLine() << "app: CAN controller back from bus-off");
    }
  }

  void boot(hal::Micros now) noexcept {
    config_ = board_config_;  // a reverted trial's image left its drives and limits in it
    envelope_ = {};
    boot_result_ = source_->load(engine_);
    trial_ = boot_result_.trial;
    healthy_cycles_ = 0;
    confirm_failed_ = false;
    if (!boot_result_.ok || !engine_.configured() || engine_.guide_count() < 1) {
      status_.log(hal::LogLevel::error, LogLine() << "app: boot failed: code " << std::uint32_t{boot_result_.code}
                                                  << ": " << boot_result_.reason);
      if (boot_result_.ok) boot_result_ = {false, 0, "the model source left the engine without guides"};
      return latch(FaultCause::boot_failed, now);
    }
    take_torque_limits(config_, boot_result_.joint_limits);  // image_rules.hpp: the rules pvg pack checks too
    take_envelope(boot_result_.joint_limits);
    take_drives(config_, boot_result_.drives);
    if (boot_result_.loss_window_cycles != 0) {  // the image's window over the board's (validated with the image)
      config_.loss_window = {boot_result_.loss_window_cycles, boot_result_.loss_window_missing};
    }
    const std::uint32_t rate = engine_.params().tick_rate_hz;
    config_check_ = check_app_config(config_, engine_.chain().dof, rate, engine_.guide_count());
    if (config_check_ != ConfigCheck::ok) {
      status_.log(hal::LogLevel::error, LogLine() << "app: configuration rejected: " << to_string(config_check_));
      return latch(FaultCause::config_rejected, now);
    }
    const CycleTiming t = cycle_timing(config_, rate);
    telemetry_every_ = t.telemetry_every;
    tool_every_ = t.tool_every;
    escape_.configure(t.escape_cycles, config_.escape.weight, config_.escape.rearm_weight);
    timing_ = fault_timing(config_.hold_cycles, config_.ramp_done_us, config_.latch_us, t.period_us);
    loss_.configure(effective_loss_window(config_.loss_window, timing_.latch_cycle));
    stage_.configure(config_.joints, envelope_);
    pending_mode_ = engine_.mode();
    tasks_.arm_all();
    bus_.reset(config_.drives, config_.profile, t.period_us, t.deadline_us, config_.cyclic);
    status_.set(AppState::resetting_nodes, now);
  }

  // The model's joint limits as the position/velocity envelope.
  void take_envelope(const JointLimits<config::kMaxDof>& limits) noexcept {
    for (int j = 0; j < config_.drives && j < limits.dof; ++j) {
      const JointLimit& l = limits.joints[idx(j)];
      if (is_valid(l)) envelope_[idx(j)] = JointEnvelope<S>::from(l, config_.envelope);
    }
  }

  void wait_for_boot_up(hal::Micros now) noexcept {
    const int waiting = bus_.first_not_booted();
    if (waiting < 0) {
      for (int j = 0; j < config_.drives; ++j) bus_.start_setup(j, setup_values(config_, j), config_.sdo_timeout_us);
      status_.set(AppState::configuring_drives, now);
    } else if (now - status_.since_us() > config_.boot_timeout_us) {
      latch(FaultCause::boot_timeout, now, waiting);
    }
  }

  void configure_drives(hal::Micros now) noexcept {
    bool done = false;
    if (const int j = bus_.poll_setup(now, done); j >= 0) {
      status_.log(hal::LogLevel::error, describe_failure(j, bus_.drive(j).setup));
      return latch(FaultCause::sdo_failed, now, j);
    }
    if (!done) return;
    if (config_.cyclic == can::CyclicProfile::standard) {
      for (int j = 0; j < config_.drives; ++j) status_.log(hal::LogLevel::info, describe_drive(j, bus_.drive(j).setup));
    }
    for (int j = 0; j < config_.drives; ++j) {
      bus_.set_command_limits(j, command_limits(config_.joints[idx(j)].torque_limit_nm, engine_.params().torque_step_cap_nm,
                                                bus_.drive(j).setup.rated_torque_mnm()));
    }
    bus_.start_cyclic(now);
    hal_.watchdog.start(8 * bus_.period_us() > 20'000 ? 8 * bus_.period_us() : 20'000);
    status_.set(config_.enable_on_boot && !wait_for_host_ ? AppState::enabling_drives : AppState::disabled, now);
  }

  void dispatch(const hal::CanFrame& f, hal::Micros now) noexcept {
    const DriveBus::Event ev = bus_.on_frame(f, now);
    if (ev.kind == DriveBus::Event::Kind::consumed) return;  // most frames: feedback, SDO
    if (ev.kind == DriveBus::Event::Kind::heartbeat && ev.nmt == can::NmtState::boot_up &&
        status_.state() == AppState::resetting_nodes) {
      bus_.mark_booted(ev.drive);
    } else if (ev.kind == DriveBus::Event::Kind::emergency) {
      status_.log(hal::LogLevel::warning, describe_emergency(ev));
    }
    if (const FaultCause c = fault_of(ev, status_.state(), bus_.cyclic_running()); c != FaultCause::none) {
      const bool second_sender = c == FaultCause::duplicate_feedback || c == FaultCause::foreign_sender;
      if (!second_sender || config_.foreign_frames == Config::ForeignFrames::latch) latch(c, now, ev.drive);
    }
    if (ev.kind != DriveBus::Event::Kind::not_mine) return;  // a foreign frame is never acted on
    if (update_ != nullptr && update_->on_frame(f)) return;
    can::HostCommand c;
    const HostLinkServer::Accept a = host_.accept(f, c);
    if (a == HostLinkServer::Accept::fresh) on_host_command(c, now);
    if (a == HostLinkServer::Accept::not_mine) counters_.count(Counter::unknown_frame);
  }

  void on_host_command(const can::HostCommand& c, hal::Micros now) noexcept {
    const HostAction a = plan(c, {status_.state(), bus_.cyclic_running(), clears_on_enable(status_.fault(), port_.bus_off()),
                                  auth_ != nullptr});
    switch (a.kind) {
      case HostAction::Kind::set_mode: pending_mode_ = a.mode; break;
      case HostAction::Kind::enable:
        wait_for_host_ = false;
        status_.clear_fault();
        bus_.forget_missing_feedback();
        loss_.reset();
        status_.set(AppState::enabling_drives, now);
        break;
      case HostAction::Kind::disable: status_.set(AppState::disabled, now); break;
      case HostAction::Kind::send_counter: host_.send_counter(a.counter); break;
      case HostAction::Kind::dump_counters: host_.start_counter_dump(); break;
      case HostAction::Kind::send_freshness: host_.send_freshness(static_cast<can::SecuredLink>(a.counter)); break;
      case HostAction::Kind::none: break;
    }
    host_.answer(c, a.result);
  }

  void process_cycle(hal::Micros now) noexcept {
    if (config_.drive_heartbeat_ms != 0 && status_.state() != AppState::fault) {
      const int j = bus_.check_heartbeats(now, 1000ull * config_.heartbeat_timeout_ms);
      if (j >= 0) latch(FaultCause::heartbeat_lost, now, j);
    }
    if (report_.complete) report_.guide_scale = S(1);
    if (status_.state() == AppState::running && loss_.add(!report_.complete) && report_.missing_run < timing_.latch_cycle) {
      latch(FaultCause::feedback_intermittent, now);  // (a run as long as the latch is feedback_lost's)
    }
    switch (status_.state()) {
      case AppState::running: report_.complete ? run_cycle(now) : degrade(now); break;
      case AppState::enabling_drives: enable_cycle(now); break;
      case AppState::disabled: bus_.command_quiet(false); break;
      case AppState::fault: bus_.command_quiet(true); break;
      default: break;
    }
    bus_.send_commands();
    hal_.watchdog.kick();
    confirm_trial_if_due();
    if (telemetry_every_ != 0 && report_.index % telemetry_every_ == 0) send_telemetry();
    if (tool_every_ != 0 && report_.index % tool_every_ == 0 && status_.state() == AppState::running) {
      send_tool_telemetry();
    }
  }

  void run_cycle(hal::Micros now) noexcept {
    if (const int j = bus_.first_not_enabled(); j >= 0) {
      latch(FaultCause::drive_fault, now, j);  // it left Operation Enabled on its own
      return bus_.command_quiet(true);
    }
    report_.q_rad = stage_.measured(false);
    report_.qd_radps = stage_.measured(true);
    if (pending_mode_ != engine_.mode()) counters_.count(Counter::mode_changes);
    engine_.set_mode(pending_mode_);  // at this tick boundary; the step limits smooth it
    const typename Engine::Output& out = engine_.tick(report_.q_rad, report_.qd_radps);
    report_.ticked = true;
    int overspeed = -1;
    count_limits(counters_, out.faults,
                 stage_.run(out.torque_nm, out.gravity_nm, report_.q_rad, report_.qd_radps, overspeed));
    if (overspeed >= 0) {
      status_.log(hal::LogLevel::error, LogLine() << "app: joint " << static_cast<std::uint32_t>(overspeed + 1)
                                                  << " overspeed: above its velocity limit x overspeed factor");
      latch(FaultCause::overspeed, now, overspeed);
      return bus_.command_quiet(true);
    }
    bus_.command_operation_enabled();
    for (int n = 0; n < engine_.guide_count(); ++n) {
      const S s = out.phase[idx(n)];
      if (tasks_.completed(n, s, config_.task_complete_phase, config_.task_rearm_phase)) {
        counters_.count(Counter::task_complete);
        host_.send_event({can::HostEvent::task_complete, static_cast<std::uint8_t>(n), to_ten_thousandths(s)});
      }
    }
    if (escape_.escaped(engine_.mode(), out.weight.data(), engine_.guide_count())) {
      host_.send_event({can::HostEvent::escape, can::kNoGuide, 0});
    }
  }

  // Missing feedback while running: hold, ramp, latch (fault_reaction.hpp).
  void degrade(hal::Micros now) noexcept {
    const FaultDecision d = react_to_missing_feedback(timing_, report_.missing_run);
    if (d.reaction == Reaction::latch) {
      latch(FaultCause::feedback_lost, now);
      return bus_.command_quiet(true);
    }
    counters_.count(d.reaction == Reaction::hold ? Counter::hold_ticks : Counter::ramp_ticks);
    report_.guide_scale = stage_.ramp(d);
  }

  // Steps every drive towards Operation Enabled, preloading gravity compensation; the
  // engine's torque-step limit then starts from the preload.
  void enable_cycle(hal::Micros now) noexcept {
    const bool complete = report_.complete;
    const JointVector hold =
        complete ? Engine::Numerics::arm_state(engine_.chain(), stage_.measured(false), JointVector::Zero()).gravity_nm
                 : JointVector::Zero();
    bus_.step_towards_enabled();
    stage_.preload(hold, complete);
    const int not_enabled = bus_.first_not_enabled();
    if (complete && not_enabled < 0) {
      engine_.reset();  // carts to the start of their rails
      engine_.seed_torque(stage_.take_preload(hold));
      loss_.reset();
      status_.set(AppState::running, now);
    } else if (not_enabled >= 0 && now - status_.since_us() > config_.enable_timeout_us) {
      latch(FaultCause::drive_not_enabling, now, not_enabled);
      bus_.command_quiet(true);
    }
  }

  void send_telemetry() noexcept {
    const typename Engine::Output& out = engine_.last_output();
    host_.send_status(host_status(status_, engine_.mode(), engine_.guide_count(), bus_, report_.missing_run > 0,
                                  port_.error_passive()));
    host_.send_force({{to_centi_newton(out.force_n(0)), to_centi_newton(out.force_n(1)), to_centi_newton(out.force_n(2))}});
    for (int n = 0; n < engine_.guide_count(); ++n) {
      host_.send_guide({static_cast<std::uint8_t>(n), to_ten_thousandths(out.phase[idx(n)]),
                        to_ten_thousandths(out.weight[idx(n)])});
    }
  }

  // The tool point and its velocity (teaching): the last tick's, so only while running.
  void send_tool_telemetry() noexcept {
    const typename Engine::Output& out = engine_.last_output();
    host_.send_tool_position({{to_tenth_millimetre(out.tool_position_m(0)), to_tenth_millimetre(out.tool_position_m(1)),
                               to_tenth_millimetre(out.tool_position_m(2))}});
    host_.send_tool_velocity({{to_millimetre_per_s(out.tool_velocity_mps(0)), to_millimetre_per_s(out.tool_velocity_mps(1)),
                               to_millimetre_per_s(out.tool_velocity_mps(2))}});
  }

  AppHal hal_;
  Config board_config_;  // as constructed; config_ = it + what the image says
  Config config_;
  std::array<JointEnvelope<S>, kMaxDof> envelope_{};
  ModelSource<Engine>* source_;
  Counters counters_{};
  CycleReport report_{};
  AppStatus status_;
  BusPort port_;
  DriveBus bus_;
  HostLinkServer host_;
  CommandStage<S, kMaxDof> stage_;
  Engine engine_{};
  BootResult boot_result_{};
  ConfigCheck config_check_ = ConfigCheck::ok;
  std::uint32_t telemetry_every_ = 0;
  std::uint32_t tool_every_ = 0;
  EscapeWatch<S> escape_{};
  FaultTiming timing_{};
  LossWindow loss_{};
  GuideMode pending_mode_ = GuideMode::hard;
  TaskEvents<S, L::kMaxGuides> tasks_{};
  // Test and confirm.
  bool trial_ = false;
  bool revert_pending_ = false;
  bool wait_for_host_ = false;  // a trial reverted after a fault of the moving arm
  bool confirm_failed_ = false;
  std::uint32_t healthy_cycles_ = 0;
  std::uint32_t trial_reverts_ = 0;
  FaultCause reverted_fault_ = FaultCause::none;
  // Image update over the bus.
  UpdateSession* update_ = nullptr;
  CommandAuth* auth_ = nullptr;  // a MAC key is provisioned
  bool cycle_ran_ = false;  // this poll processed a control cycle
  std::uint32_t swaps_ = 0;
  SwapCheck last_swap_ = SwapCheck::ok;
  SwapSearch<S, L> swap_search_{};  // a hot swap's phase searches (guide_swap.hpp)
  const image::ImageIndex<DefaultLimits>* swap_next_ = nullptr;  // the committed image's index they search
  int swap_slot_ = -1;
};

// Compiled once, in core/src/instances (PVG_CORE_SCALARS), not in every file that runs an
// app; on the boards in the image that runs it (PVG_TICK_INLINE, core/CMakeLists.txt).
#if !PVG_TICK_INLINE
extern template class ControllerApp<float, DefaultLimits>;
extern template class ControllerApp<fixed::Scalar, DefaultLimits>;
#endif

}  // namespace pvg::app
