#include "pvg/host/socketcan_session.hpp"

#include <poll.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <stdexcept>

#include "pvg/app/counters.hpp"
#include "pvg/host/torque_limits.hpp"
#include "pvg/host/episode_monitor.hpp"
#include "pvg/host/host_link_client.hpp"
#include "pvg/host/image_inspect.hpp"
#include "pvg/host/mujoco_arm.hpp"
#include "pvg/host/mujoco_plant.hpp"
#include "pvg/host/sim_arm.hpp"
#include "pvg/host/socket_drives.hpp"
#include "pvg/image/validate.hpp"
#include "pvg/target_host/system.hpp"

namespace pvg::host {
namespace {

[[noreturn]] void fail(const std::string& why) { throw std::runtime_error(why); }

}  // namespace

struct SocketCanSession::World {
  const SimConfig* config = nullptr;
  SocketCanSessionConfig can;
  std::unique_ptr<image::ImageModel<>> model = std::make_unique<image::ImageModel<>>();
  std::unique_ptr<MujocoArm> arm;
  std::unique_ptr<MujocoPlant> plant;
  std::unique_ptr<SocketDrives> drives;
  HostLinkClient link;
  target_host::SteadyClock clock;
  double plant_time_s = 0;   // the arm's time: whole plant steps since the session began
  double max_lag_s = 0;      // how far the arm's time fell behind the clock at a wake
  std::uint64_t wakes = 0, plant_steps = 0;
  // During an episode:
  SimulatedPerson* person = nullptr;
  EpisodeMonitor* monitor = nullptr;
  SimulatedPerson::Wrench hand;
  bool episode_done = false;

  double now_s() { return static_cast<double>(clock.now_us()) * 1e-6; }

  GuideSample sample() const {
    const HostTelemetry& t = link.telemetry();
    GuideSample g;
    g.force_n = Vec3<double>(t.force_n[0], t.force_n[1], t.force_n[2]);
    g.force_norm_n = g.force_n.norm();
    g.phase = t.phase;
    g.weight = t.weight;
    return g;
  }

  // One wake: the arm up to the clock (the hand pushes before each step), then the
  // drives (they sample the arm at SYNC) and the host link.
  void advance() {
    const hal::Micros now_us = clock.now_us();
    const double now = static_cast<double>(now_us) * 1e-6;
    const double dt = arm->timestep_s();
    ++wakes;
    max_lag_s = std::max(max_lag_s, now - plant_time_s - dt);
    while (plant_time_s + dt <= now) {
      if (person) {
        hand = person->wrench(plant_time_s + dt, arm->tool_position(), arm->tool_velocity(), arm->tool_rotation(),
                              arm->tool_angular_velocity(), sample().force_n);
        arm->set_wrist_wrench(hand.force_n, hand.moment_nm);
      }
      plant->step(dt);
      plant_time_s += dt;
      ++plant_steps;
      if (monitor && !episode_done) episode_done = monitor->observe(plant_time_s, sample(), hand);
    }
    drives->poll(now_us);
    link.poll();
  }

  void sleep_until_frame_or_timer() {
    pollfd fds[2] = {{drives->native_handle(), POLLIN, 0}, {link.native_handle(), POLLIN, 0}};
    const timespec timeout{0, 1'000'000};  // the plant step and the drives' timers
    if (::ppoll(fds, 2, &timeout, nullptr) < 0 && errno != EINTR) fail(std::string("ppoll: ") + std::strerror(errno));
  }

  // Runs the world until `done()` or timeout_s; false on the timeout.
  template <class Done>
  bool run_until(Done done, double timeout_s) {
    const double end = now_s() + timeout_s;
    for (;;) {
      advance();
      if (done()) return true;
      if (can.stop_requested && can.stop_requested()) fail("stopped by a signal");
      if (now_s() >= end) return false;
      sleep_until_frame_or_timer();
    }
  }

  bool no_drive_enabled() const {
    for (int j = 0; j < drives->count(); ++j) {
      if (drives->drive(j).state() == can::cia402::PowerState::operation_enabled) return false;
    }
    return true;
  }

  app::AppState app_state() const {
    const auto& s = link.telemetry().status;
    return s ? s->state : app::AppState::booting;
  }
  std::string describe_app() const {
    const auto& s = link.telemetry().status;
    if (!s) return "no status from the app";
    return std::string("the app is ") + app::to_string(s->state) +
           (s->fault != app::FaultCause::none ? std::string(" (") + app::to_string(s->fault) + ")" : std::string());
  }

  // Sends a host command until the app acknowledges it (three tries); returns its answer.
  can::HostResult command(can::HostCommandKind kind, std::uint8_t argument, const char* what) {
    if (link.authenticated() && !link.freshness_known()) {  // once: the app's last accepted freshness
      for (int attempt = 0; attempt < 3 && !link.freshness_known(); ++attempt) {
        if (!link.request_freshness()) fail("the host link could not send read freshness");
        (void)run_until([&] { return link.freshness_known(); }, can.command_timeout_s);
      }
      if (!link.freshness_known()) {
        fail(std::string("the app did not answer read freshness (three tries; is its key area's MAC key the one given? ") +
             describe_app() + ")");
      }
    }
    for (int attempt = 0; attempt < 3; ++attempt) {
      if (!link.send(kind, argument)) fail(std::string("the host link could not send ") + what);
      if (run_until([&] { return link.last_ack().has_value(); }, can.command_timeout_s)) return *link.last_ack();
    }
    fail(std::string("the app did not acknowledge ") + what + " (three tries; " + describe_app() + ")");
  }

  void wait_for_state(app::AppState state, const char* why) {
    if (!run_until([&] { return app_state() == state; }, can.state_timeout_s)) {
      fail(std::string("the app did not reach ") + app::to_string(state) + " " + why + ": " + describe_app());
    }
  }
};

SocketCanSession::SocketCanSession(const SimConfig& config, const SocketCanSessionConfig& can)
    : w_(std::make_unique<World>()) {
  World& w = *w_;
  w.config = &config;
  w.can = can;
  SimArm loaded = load_sim_arm(config);
  const UrdfChain& robot = loaded.robot;
  if (const image::ImageCheck c = image::load_image(std::span<const std::uint8_t>(config.image), *w.model); !c.ok()) {
    fail("not a valid image: " + describe_image_error(c.error, config.image));
  }
  if (w.model->chain.dof != robot.chain.dof) {
    fail("the image's robot has " + std::to_string(w.model->chain.dof) + " joints, " + config.urdf_path + " has " +
         std::to_string(robot.chain.dof));
  }
  w.arm = std::move(loaded.arm);
  w.plant = std::make_unique<MujocoPlant>(*w.arm);

  SocketDrivesConfig dc;
  dc.iface = can.iface;
  dc.profile = can.fd ? can::BusProfile::fd : can::BusProfile::classic;
  dc.cyclic = can.cyclic;
  dc.rated_torque_nm = torque_limits_nm(robot);
  std::string err;
  w.drives = SocketDrives::open(dc, *w.plant, err);
  if (!w.drives) fail(err);
  if (std::string e = w.link.open(can.iface, dc.profile); !e.empty()) fail(e);
  if (can.mac_key) w.link.set_mac_key(*can.mac_key);
  w.plant_time_s = w.now_s();  // the arm's time starts with the drives' (loading took a while)
  w.advance();                 // the drives start their boot-up timers now
}

SocketCanSession::~SocketCanSession() = default;

void SocketCanSession::wait_for_app(double timeout_s) {
  World& w = *w_;
  const auto booted = [&] {
    const app::AppState s = w.app_state();
    return w.link.telemetry().status &&
           (s == app::AppState::running || s == app::AppState::disabled || s == app::AppState::fault);
  };
  if (!w.run_until(booted, timeout_s)) {
    fail(w.link.telemetry().status ? "the app did not finish booting: " + w.describe_app()
                                   : "no telemetry from an app on " + w.can.iface + " (is `pvg app --can " +
                                         w.can.iface + "` running, started after this?)");
  }
  if (w.link.telemetry().status->guides != w.model->guide_count) {
    fail("the app runs an image with " + std::to_string(w.link.telemetry().status->guides) + " guides; --image has " +
         std::to_string(w.model->guide_count));
  }
}

EpisodeResult SocketCanSession::run_episode(const EpisodeSpec& episode, const EpisodeLogs& logs) {
  World& w = *w_;
  const SimConfig& config = *w.config;
  const double start_s = w.now_s();
  // Brakes closed, the arm back at the ready pose, drives enabled: carts at their starts.
  if (w.app_state() != app::AppState::disabled) {
    (void)w.command(can::HostCommandKind::disable, 0, "disable");  // "not now" in a fault: enable clears it
    const bool stopped = w.run_until(
        [&] { return w.app_state() == app::AppState::disabled || w.app_state() == app::AppState::fault; },
        w.can.state_timeout_s);
    // Never move the arm under torque: the app switches state when it takes the command,
    // the drives only at the next SYNC that carries the new controlword.
    const bool braked = stopped && w.run_until([&] { return w.no_drive_enabled(); }, w.can.state_timeout_s);
    if (!braked) fail("the app did not disable the drives before the arm is reset: " + w.describe_app());
  }
  w.plant->reset_pose(ready_pose(*w.arm));
  if (const can::HostResult r = w.command(can::HostCommandKind::enable, 0, "enable"); r != can::HostResult::accepted) {
    fail("the app refused to enable the drives (result " + std::to_string(static_cast<int>(r)) + "; " + w.describe_app() +
         ")");
  }
  w.wait_for_state(app::AppState::running, "after enable");
  if (config.mode) {
    const auto mode = static_cast<std::uint8_t>(*config.mode);
    if (w.command(can::HostCommandKind::set_mode, mode, "set mode") != can::HostResult::accepted) {
      fail("the app refused the mode " + std::string(to_string(*config.mode)));
    }
    if (!w.run_until([&] { return w.link.telemetry().status->mode == mode; }, w.can.state_timeout_s)) {
      fail("the app did not take the mode " + std::string(to_string(*config.mode)));
    }
  }
  const double settle_end = w.now_s() + config.settle_s;
  w.run_until([&] { return w.now_s() >= settle_end; }, config.settle_s + 1);

  const double t0 = w.plant_time_s;
  SimulatedPerson person(config.person, config.tasks, episode, w.arm->tool_position(), w.arm->tool_rotation(), t0);
  EpisodeMonitor monitor(config, episode, *w.arm, *w.plant, person, guide_mean_paths(*w.model), t0, logs);
  const std::uint64_t complete0 = w.link.telemetry().task_complete_events;
  // The world refers to the person and the monitor only while this episode runs, also
  // when it ends by an exception (a signal, the app faulting a command).
  struct EpisodeScope {
    World& w;
    ~EpisodeScope() {
      w.person = nullptr;
      w.monitor = nullptr;
      w.arm->clear_wrist_wrench();
    }
  } scope{w};
  w.hand = {};
  w.person = &person;
  w.monitor = &monitor;
  w.episode_done = false;
  const double limit_s = person.motion_start_s() - t0 + episode.timeout_s + episode.hold_s + 5.0;
  const bool finished = w.run_until(
      [&] { return w.episode_done || w.app_state() == app::AppState::fault; }, limit_s);
  EpisodeResult res = monitor.finish(w.sample());
  res.task_complete_events = static_cast<std::uint32_t>(w.link.telemetry().task_complete_events - complete0);
  res.sim_time_s = w.now_s() - start_s;
  res.wall_time_s = res.sim_time_s;
  res.app_state = app::to_string(w.app_state());
  if (!finished) res.app_state += " (the episode did not end in time)";
  return res;
}

void SocketCanSession::disable_drives() {
  World& w = *w_;
  if (w.app_state() != app::AppState::running) return;
  try {
    (void)w.command(can::HostCommandKind::disable, 0, "disable");
    w.run_until([&] { return w.app_state() == app::AppState::disabled && w.no_drive_enabled(); },
                w.can.state_timeout_s);
  } catch (const std::runtime_error&) {
    // Leaving anyway: the app's own timeouts handle silent drives.
  }
}

std::string SocketCanSession::summary() const {
  const World& w = *w_;
  std::string out = w.drives->summary("pvg sim");
  char line[200];
  const HostTelemetry& t = w.link.telemetry();
  std::snprintf(line, sizeof line,
                "pvg sim: host link: %llu status frames, %llu bad frames; %llu wakes, %llu arm steps, behind the clock "
                "by up to %.1f ms\n",
                static_cast<unsigned long long>(t.status_frames), static_cast<unsigned long long>(t.bad_frames),
                static_cast<unsigned long long>(w.wakes), static_cast<unsigned long long>(w.plant_steps), 1e3 * w.max_lag_s);
  return out + line;
}

}  // namespace pvg::host
