#include "pvg/eds/read.hpp"
#include "pvg/eds/sim_drive_spec.hpp"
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
#include "pvg/host/app_rig.hpp"
#include "pvg/host/episode_monitor.hpp"
#include "pvg/host/image_inspect.hpp"
#include "pvg/host/mujoco_arm.hpp"
#include "pvg/host/mujoco_plant.hpp"
#include "pvg/host/sim_arm.hpp"
#include "pvg/host/torque_limits.hpp"
#include "pvg/target_host/simulated_nor_flash.hpp"

namespace pvg::host {
namespace {

// 64 sectors of 4 KiB: two 128 KiB slots, room for the largest image the limits allow.
constexpr hal::FlashGeometry kFlash{.sector_size_bytes = 4096, .sector_count = 64, .program_unit_bytes = 8};
constexpr const char* kIface = "simcan0";

}  // namespace

std::optional<GuideMode> parse_mode(const std::string& t) {
  if (t == "hard") return GuideMode::hard;
  if (t == "soft") return GuideMode::soft;
  if (t == "zero") return GuideMode::zero;
  return std::nullopt;
}

EpisodeResult run_episode(const SimConfig& config, const EpisodeSpec& episode, const EpisodeLogs& logs) {
  const auto wall0 = std::chrono::steady_clock::now();
  const SimArm loaded = load_sim_arm(config);
  const UrdfChain& robot = loaded.robot;
  MujocoArm* const arm = loaded.arm.get();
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

  // The factory installed it above; the board judges it under its own key area.
  app::ImageBoot<float> boot(flash, image::split_in_halves(kFlash),
                             {config.board_keys ? &*config.board_keys : nullptr, nullptr});
  AppRig<float>::Options options;
  options.rates = can::BitRates{};
  options.step_ns = config.step_ns;
  options.drives.plant_step_s = arm->timestep_s();
  options.drives.rated_torque_mnm = rated_torques_mnm(robot);
  {  // the drives stand for the ones the image names: their encoders
    auto model = std::make_unique<image::ImageModel<>>();
    if (image::load_image(config.image, *model).ok()) {
      for (int j = 0; j < model->drives.dof; ++j) {
        options.drives.joint_counts_per_rev.push_back(
            sim_counts_per_joint_rev(model->drives.drives[static_cast<std::size_t>(j)], options.drives.counts_per_rev));
      }
    }
  }
  if (!config.drive_eds.empty()) {
    const eds::EdsReadResult r = eds::read_eds_file(config.drive_eds);
    if (!r.errors.empty()) throw std::runtime_error("--eds: " + eds::to_string(r.errors));
    const eds::SimDriveSpec spec = eds::sim_drive_spec(r.description, 1);
    options.drives.objects = spec.objects;
    options.drives.vendor_id = spec.vendor_id;
    options.drives.product_code = spec.product_code;
    options.drives.revision = spec.revision;
  }
  auto board = app_config<float>(robot, options.profile, options.rates, config.cyclic);
  board.tool_telemetry_hz = config.tool_telemetry_hz;
  board.escape.hold_ms = config.escape_hold_ms;
  AppRig<float> rig(plant, boot, board, options);
  AppRig<float>::App& app = rig.app();

  // The candump log: frames are kept as they pass and formatted after the episode.
  struct PassedFrame {
    std::uint64_t end_ns;
    hal::CanFrame frame;
  };
  std::vector<PassedFrame> passed;
  if (logs.candump) {
    passed.reserve(1 << 16);
    rig.bus().set_monitor([&](const target_host::BusTraceEntry& e) {
      if (!e.error) passed.push_back({e.end_ns, e.frame});
    });
  }

  std::uint64_t next_plant_ns = 0;
  const std::uint64_t plant_ns = static_cast<std::uint64_t>(std::llround(arm->timestep_s() * 1e9));
  SimulatedPerson* person = nullptr;
  std::unique_ptr<SimulatedPerson> person_store;
  SimulatedPerson::Wrench hand;
  rig.before_drives([&] {
    if (rig.now_ns() < next_plant_ns) return;  // the rig steps the arm in this advance: the hand pushes first
    next_plant_ns += plant_ns;
    if (person) {
      const double t = static_cast<double>(rig.now_ns()) * 1e-9;
      hand = person->wrench(t, arm->tool_position(), arm->tool_velocity(), arm->tool_rotation(), arm->tool_angular_velocity(),
                            app.engine().last_output().force_n.cast<double>());
      arm->set_wrist_wrench(hand.force_n, hand.moment_nm);
    }
  });

  // Boot, bring the drives up, set the mode over the host link.
  const auto boot_end = static_cast<std::uint64_t>(config.boot_timeout_s * 1e9);
  while (app.state() != app::AppState::running && rig.now_ns() < boot_end) rig.step();
  if (app.state() != app::AppState::running) {
    std::string why;  // the app's first error line says where (drive, object, abort code)
    for (const std::string& line : rig.log().lines()) {
      if (line.rfind("error: ", 0) == 0) {
        why = ": " + line.substr(7);
        break;
      }
    }
    const image::SlotReport& slot = boot.last_boot().slots[0];
    if (slot.state == image::SlotState::invalid_image) why += ": the image: " + describe_image_error(slot.image, config.image);
    throw std::runtime_error(std::string("the app did not reach running: ") + app::to_string(app.state()) + " / " +
                             app::to_string(app.fault_cause()) +
                             (app.boot_result().ok ? "" : std::string(" (") + app.boot_result().reason + ")") + why);
  }
  if (config.mode && rig.send_host(can::HostCommandKind::set_mode, static_cast<std::uint8_t>(*config.mode)) !=
                         hal::SendResult::ok) {
    throw std::runtime_error("the host link refused the mode command");
  }
  const std::uint64_t settle_end = rig.now_ns() + static_cast<std::uint64_t>(config.settle_s * 1e9);
  while (rig.now_ns() < settle_end) rig.step();
  if (config.mode && app.mode() != *config.mode) throw std::runtime_error("the app did not take the mode");

  const double t0 = static_cast<double>(rig.now_ns()) * 1e-9;
  person_store = std::make_unique<SimulatedPerson>(config.person, config.tasks, episode, arm->tool_position(),
                                                   arm->tool_rotation(), t0);
  person = person_store.get();
  const std::uint32_t complete0 = app.counter(app::Counter::task_complete);
  EpisodeMonitor monitor(config, episode, *arm, plant, *person, guide_mean_paths(boot.model()), t0, logs);
  const auto sample = [&] {
    const auto& out = app.engine().last_output();
    GuideSample g;
    g.force_n = out.force_n.cast<double>();
    g.force_norm_n = static_cast<double>(out.force_n.norm());
    for (int n = 0; n < boot.model().guide_count; ++n) {
      g.phase[static_cast<std::size_t>(n)] = static_cast<double>(out.phase[static_cast<std::size_t>(n)]);
      g.weight[static_cast<std::size_t>(n)] = static_cast<double>(out.weight[static_cast<std::size_t>(n)]);
    }
    return g;
  };
  bool done = false;
  rig.on_cycle([&](const AppRig<float>::App::CycleReport&) {
    done = monitor.observe(static_cast<double>(rig.now_ns()) * 1e-9, sample(), hand);
  });
  while (!done) rig.step();

  EpisodeResult res = monitor.finish(sample());
  if (logs.candump) {
    logs.candump->reserve(logs.candump->size() + passed.size() * 48);
    for (const PassedFrame& p : passed) {
      canlog::append_line(*logs.candump, logs.time_offset_us + p.end_ns / 1000u, kIface, canlog::from_hal(p.frame));
      *logs.candump += '\n';
    }
  }
  res.can_frames = passed.size();
  res.task_complete_events = app.counter(app::Counter::task_complete) - complete0;
  res.sim_time_s = static_cast<double>(rig.now_ns()) * 1e-9;
  res.app_state = app::to_string(app.state());
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace pvg::host
