#include "pvg/host/sim_session.hpp"

#include <algorithm>
#include <chrono>
#include <functional>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>

#include "pvg/app/controller_app.hpp"
#include "pvg/app/image_boot.hpp"
#include "pvg/canlog/protocol.hpp"
#include "pvg/canlog/write.hpp"
#include "pvg/gmr/evaluate.hpp"
#include "pvg/host/drive_rig.hpp"
#include "pvg/host/image_inspect.hpp"
#include "pvg/host/mujoco_arm.hpp"
#include "pvg/host/mujoco_plant.hpp"
#include "pvg/host/scripted_hand.hpp"
#include "pvg/host/urdf_chain.hpp"
#include "pvg/target_host/sim_bus.hpp"
#include "pvg/target_host/simulated_nor_flash.hpp"
#include "pvg/target_host/system.hpp"

namespace pvg::host {
namespace {

// 64 sectors of 4 KiB: two 128 KiB slots, room for the largest image the limits allow.
constexpr hal::FlashGeometry kFlash{.sector_size_bytes = 4096, .sector_count = 64, .program_unit_bytes = 8};
constexpr int kGuideSamples = 200;         // points per guide mean, for the distance to a guide
constexpr double kPlacingRadiusM = 0.03;   // the object on the goal's board this close to the goal: placing
constexpr const char* kIface = "simcan0";

void append_number(std::string& out, double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, ",%.6g", v);
  out += buf;
}

double distance_to_polyline(const std::vector<Vec3<double>>& pts, const Vec3<double>& p) {
  double best = 1e300;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const Vec3<double> ab = pts[i + 1] - pts[i];
    const double len2 = ab.squaredNorm();
    const double s = len2 > 0 ? std::clamp((p - pts[i]).dot(ab) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, (pts[i] + s * ab - p).squaredNorm());
  }
  return std::sqrt(best);
}

// The board a task's object is put on: the highest board top below the goal.
std::string goal_board(const CupboardSpec& c, const PersonTask& task) {
  int best = 0;
  for (int b = 0; b < 3; ++b) {
    if (c.board_top_z_m[b] < task.goal_m.z()) best = b;
  }
  return std::string(kCupboardPrefix) + "board" + std::to_string(best);
}

}  // namespace

std::optional<GuideMode> parse_mode(const std::string& t) {
  if (t == "hard") return GuideMode::hard;
  if (t == "soft") return GuideMode::soft;
  if (t == "zero") return GuideMode::zero;
  return std::nullopt;
}

EpisodeResult run_episode(const SimConfig& config, const EpisodeSpec& episode, const EpisodeLogs& logs) {
  const auto wall0 = std::chrono::steady_clock::now();
  // The robot, as the host tools load it, for the drives' ratings and the app's limits.
  UrdfChain robot;
  UrdfError uerr;
  if (!load_urdf_chain(config.urdf_path, config.world.root_link, config.world.tool_link, robot, uerr)) {
    throw std::runtime_error(uerr.message);
  }
  WorldSpec world = config.world;
  world.urdf_path = config.urdf_path;
  std::string err;
  const std::string mjcf = build_world_mjcf(world, err);
  if (mjcf.empty()) throw std::runtime_error(err);
  std::unique_ptr<MujocoArm> arm = MujocoArm::load(mjcf, err);
  if (!arm) throw std::runtime_error(err);
  const VecN<double, config::kMaxDof> ready = panda_ready_pose();
  arm->set_joint_positions(std::vector<double>(ready.data(), ready.data() + arm->dof()));
  MujocoPlant plant(*arm);

  // The flash, with the image installed as the host would over the update path.
  target_host::SimulatedNorFlash flash(kFlash);
  {
    image::ImageSlots<> installer(flash, image::split_in_halves(kFlash));
    image::ImageModel<> scratch;
    (void)installer.boot(scratch);  // empty flash: establishes the slots
    const image::UpdateResult r = installer.install(config.image);
    if (!r.ok()) {
      std::string why = image::to_string(r.status);
      if (!r.image.ok()) why += ": " + describe_image_error(r.image, config.image);
      throw std::runtime_error("the image does not install: " + why);
    }
  }

  target_host::SimBus bus(target_host::SimBusConfig{can::BitRates{}});
  target_host::SimCanPort& app_port = bus.attach("app");
  DriveRigConfig rc;
  rc.plant_step_s = arm->timestep_s();
  for (const auto& j : robot.joints) rc.rated_torque_mnm.push_back(static_cast<std::uint32_t>(j.effort_nm * 1000));
  DriveRig drives(bus, plant, rc);
  target_host::SimCanPort& host_port = bus.attach("host");
  target_host::SimClock clock(bus);
  target_host::SimWatchdog watchdog{hal::ClockRef(clock)};
  target_host::MemoryLog log;
  app::ImageBoot<> boot(flash, image::split_in_halves(kFlash));
  app::ControllerApp<float>::Config ac;
  ac.drives = robot.chain.dof;
  for (int j = 0; j < ac.drives; ++j) {
    ac.joints[static_cast<std::size_t>(j)].torque_limit_nm = static_cast<float>(robot.joints[static_cast<std::size_t>(j)].effort_nm);
  }
  app::ControllerApp<float> app(app::AppHal{hal::CanRef(app_port), hal::ClockRef(clock), hal::WatchdogRef(watchdog), hal::LogRef(log)},
                                ac, app::ModelSource<GuideEngine<float>>(boot));

  EpisodeResult res;
  res.seed = episode.seed;
  res.behaviour = to_string(episode.behaviour);
  if (logs.candump) {
    bus.set_monitor([&](const target_host::BusTraceEntry& e) {
      if (e.error) return;
      ++res.can_frames;
      *logs.candump += canlog::format_line(logs.time_offset_us + e.end_ns / 1000u, kIface, canlog::from_hal(e.frame));
      *logs.candump += '\n';
    });
  }

  std::uint64_t now_ns = 0;
  std::uint64_t next_plant_ns = 0;
  const std::uint64_t plant_ns = static_cast<std::uint64_t>(std::llround(arm->timestep_s() * 1e9));
  SimulatedPerson* person = nullptr;
  std::unique_ptr<SimulatedPerson> person_store;
  SimulatedPerson::Wrench hand;
  std::uint32_t seen_cycle = 0;
  const auto step = [&](const std::function<void()>& on_cycle) {
    now_ns += config.step_ns;
    bus.advance_to(now_ns);
    if (now_ns >= next_plant_ns) {  // the rig steps the arm in this advance: the hand pushes first
      next_plant_ns += plant_ns;
      if (person) {
        const double t = static_cast<double>(now_ns) * 1e-9;
        hand = person->wrench(t, arm->tool_position(), arm->tool_velocity(), arm->tool_rotation(), arm->tool_angular_velocity());
        arm->set_wrist_wrench(hand.force_n, hand.moment_nm);
      }
    }
    drives.advance_to(now_ns);
    app.poll();
    hal::CanFrame f;
    while (host_port.receive(f)) {
    }
    watchdog.check();
    if (app.last_cycle().index != seen_cycle) {
      seen_cycle = app.last_cycle().index;
      if (on_cycle) on_cycle();
    }
  };

  // Boot, bring the drives up, set the mode over the host link.
  const auto boot_end = static_cast<std::uint64_t>(config.boot_timeout_s * 1e9);
  while (app.state() != app::AppState::running && now_ns < boot_end) step({});
  if (app.state() != app::AppState::running) {
    throw std::runtime_error(std::string("the app did not reach running: ") + app::to_string(app.state()) + " / " +
                             app::to_string(app.fault_cause()) + (app.boot_result().ok ? "" : std::string(" (") + app.boot_result().reason + ")"));
  }
  if (config.mode) {
    if (host_port.send(can::encode_host_command(can::BusProfile::fd, {1, can::HostCommandKind::set_mode,
                                                                     static_cast<std::uint8_t>(*config.mode)})) != hal::SendResult::ok) {
      throw std::runtime_error("the host link refused the mode command");
    }
  }
  const std::uint64_t settle_end = now_ns + static_cast<std::uint64_t>(config.settle_s * 1e9);
  while (now_ns < settle_end) step({});
  if (config.mode && app.mode() != *config.mode) throw std::runtime_error("the app did not take the mode");

  // The guides' mean paths, as the board has them.
  const auto& model = boot.model();
  const int guides = model.guide_count;
  std::vector<std::vector<Vec3<double>>> guide_paths(static_cast<std::size_t>(guides));
  for (int n = 0; n < guides; ++n) {
    for (int i = 0; i <= kGuideSamples; ++i) {
      const float s = static_cast<float>(i) / kGuideSamples;
      const auto g = evaluate_gmr(model.guides[static_cast<std::size_t>(n)].gmr, s, 0.0f);
      guide_paths[static_cast<std::size_t>(n)].push_back(g.mean.cast<double>());
    }
  }

  const double t0 = static_cast<double>(now_ns) * 1e-9;
  person_store = std::make_unique<SimulatedPerson>(config.person, config.tasks, episode, arm->tool_position(),
                                                   arm->tool_rotation(), t0);
  person = person_store.get();
  const PersonTask& goal = person->goal_task();
  res.task = goal.name;
  const std::string board = goal_board(config.world.cupboard, goal);
  const std::uint32_t complete0 = app.counter(app::Counter::task_complete);
  res.max_weight.assign(static_cast<std::size_t>(guides), 0.0);
  res.dominant_from.assign(static_cast<std::size_t>(guides), -1.0);

  if (logs.csv && logs.csv->empty()) {
    std::string& h = *logs.csv;
    h = "episode,t_s";
    for (int j = 0; j < arm->dof(); ++j) h += ",q" + std::to_string(j);
    h += ",x,y,z,xi,yi,zi";
    for (int n = 0; n < guides; ++n) h += ",s" + std::to_string(n);
    for (int n = 0; n < guides; ++n) h += ",w" + std::to_string(n);
    h += ",fx,fy,fz,hx,hy,hz";
    for (int j = 0; j < arm->dof(); ++j) h += ",tau" + std::to_string(j);
    h += ",contacts,collision,error_m\n";
  }

  const double motion_start = person->motion_start_s();
  const double end_limit = motion_start + episode.timeout_s;
  double arrived_at = -1;
  double error_sum = 0, force_sum = 0;
  int error_count = 0;
  bool done = false;
  const auto on_cycle = [&] {
    const double t = static_cast<double>(now_ns) * 1e-9;
    const auto& out = app.engine().last_output();
    const Vec3<double> x = arm->tool_position();
    const Vec3<double> xd = arm->tool_velocity();
    ++res.cycles;
    // Contacts: a collision unless it is the object being put on the goal's board.
    const std::vector<Contact> contacts = arm->cupboard_contacts();
    bool collision = false;
    for (const Contact& c : contacts) {
      const bool placing = c.arm_geom == kObjectGeom && c.cupboard_geom == board && (x - goal.goal_m).norm() < kPlacingRadiusM;
      if (placing) continue;
      collision = true;
      if (res.first_contact.empty()) res.first_contact = c.arm_geom + "/" + c.cupboard_geom;
    }
    if (collision) {
      res.collided = true;
      ++res.collision_cycles;
    }
    const bool moving = t >= motion_start && arrived_at < 0;
    const double error = person->nominal_path().distance(x);
    if (moving) {
      error_sum += error;
      ++error_count;
      res.max_error_m = std::max(res.max_error_m, error);
    }
    double gdist = guides > 0 ? 1e300 : 0.0;
    for (const auto& p : guide_paths) gdist = std::min(gdist, distance_to_polyline(p, x));
    if (t >= motion_start) res.max_guide_distance_m = std::max(res.max_guide_distance_m, gdist);
    res.final_guide_distance_m = gdist;
    const double fn = static_cast<double>(out.force_n.norm());
    res.max_guide_force_n = std::max(res.max_guide_force_n, fn);
    force_sum += fn;
    res.max_hand_force_n = std::max(res.max_hand_force_n, hand.force_n.norm());
    for (int n = 0; n < guides; ++n) {
      res.max_weight[static_cast<std::size_t>(n)] =
          std::max(res.max_weight[static_cast<std::size_t>(n)], static_cast<double>(out.weight[static_cast<std::size_t>(n)]));
      double& from = res.dominant_from[static_cast<std::size_t>(n)];
      if (from < 0 && t >= motion_start && out.weight[static_cast<std::size_t>(n)] > 0.9f) {
        from = (t - motion_start) / person->motion_duration_s();
      }
    }
    if (arrived_at < 0 && t >= motion_start && (x - goal.goal_m).norm() < config.person.arrive_tolerance_m &&
        xd.norm() < config.person.arrive_speed_mps) {
      arrived_at = t;
    }
    if ((arrived_at >= 0 && t >= arrived_at + episode.hold_s) || t >= end_limit) done = true;

    if (logs.csv) {
      std::string& r = *logs.csv;
      r += std::to_string(logs.episode_index);
      append_number(r, t - t0);
      for (int j = 0; j < arm->dof(); ++j) append_number(r, plant.position_rad(j));
      for (int a = 0; a < 3; ++a) append_number(r, x(a));
      const Vec3<double> xi = person->intended(t);
      for (int a = 0; a < 3; ++a) append_number(r, xi(a));
      for (int n = 0; n < guides; ++n) append_number(r, static_cast<double>(out.phase[static_cast<std::size_t>(n)]));
      for (int n = 0; n < guides; ++n) append_number(r, static_cast<double>(out.weight[static_cast<std::size_t>(n)]));
      for (int a = 0; a < 3; ++a) append_number(r, static_cast<double>(out.force_n(a)));
      for (int a = 0; a < 3; ++a) append_number(r, hand.force_n(a));
      for (int j = 0; j < arm->dof(); ++j) append_number(r, plant.torques_nm()[static_cast<std::size_t>(j)]);
      r += "," + std::to_string(contacts.size()) + (collision ? ",1" : ",0");
      append_number(r, error);
      r += '\n';
    }
  };
  while (!done) step(on_cycle);

  const auto& out = app.engine().last_output();
  for (int n = 0; n < guides; ++n) {
    res.final_phase.push_back(static_cast<double>(out.phase[static_cast<std::size_t>(n)]));
    res.final_weight.push_back(static_cast<double>(out.weight[static_cast<std::size_t>(n)]));
  }
  res.completed = arrived_at >= 0;
  res.final_goal_distance_m = (arm->tool_position() - goal.goal_m).norm();
  res.motion_start_s = motion_start - t0;
  res.arrival_s = res.completed ? arrived_at - t0 : -1.0;
  res.execution_time_s = res.completed ? arrived_at - motion_start : episode.timeout_s;
  res.mean_error_m = error_count > 0 ? error_sum / error_count : 0.0;
  res.mean_guide_force_n = res.cycles > 0 ? force_sum / res.cycles : 0.0;
  res.task_complete_events = app.counter(app::Counter::task_complete) - complete0;
  res.sim_time_s = static_cast<double>(now_ns) * 1e-9;
  res.app_state = app::to_string(app.state());
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace pvg::host
