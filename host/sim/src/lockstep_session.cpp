#include "pvg/host/lockstep_session.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "pvg/app/controller_app.hpp"
#include "pvg/app/image_boot.hpp"
#include "pvg/app/update_session.hpp"
#include "pvg/eds/read.hpp"
#include "pvg/eds/sim_drive_spec.hpp"
#include "pvg/host/app_rig.hpp"
#include "pvg/host/episode_monitor.hpp"
#include "pvg/host/image_inspect.hpp"
#include "pvg/host/image_uploader.hpp"
#include "pvg/host/mujoco_arm.hpp"
#include "pvg/host/mujoco_plant.hpp"
#include "pvg/host/sim_arm.hpp"
#include "pvg/host/torque_limits.hpp"
#include "pvg/target_host/simulated_nor_flash.hpp"

namespace pvg::host {
namespace {

// 64 sectors of 4 KiB: two 128 KiB slots, room for the largest image the limits allow.
constexpr hal::FlashGeometry kFlash{.sector_size_bytes = 4096, .sector_count = 64, .program_unit_bytes = 8};

// The rig's options for the drives that stand for the ones the image names.
AppRig<float>::Options rig_options(const SimConfig& config, const SimArm& loaded) {
  AppRig<float>::Options options;
  options.rates = can::BitRates{};
  options.step_ns = config.step_ns;
  options.drives.plant_step_s = loaded.arm->timestep_s();
  options.drives.rated_torque_mnm = rated_torques_mnm(loaded.robot);
  {  // their encoders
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
  return options;
}

// The flash, with the image installed as the host would over the update path.
void factory_install(target_host::SimulatedNorFlash& flash, const std::vector<std::uint8_t>& image) {
  image::ImageSlots<> installer(flash, image::split_in_halves(kFlash));
  auto scratch = std::make_unique<image::ImageModel<>>();
  (void)installer.boot(*scratch);  // empty flash: establishes the slots
  const image::UpdateResult r = installer.install(image);
  if (!r.ok()) {
    std::string why = image::to_string(r.status);
    if (!r.image.ok()) why += ": " + describe_image_error(r.image, image);
    throw std::runtime_error("the image does not install: " + why);
  }
}

}  // namespace

struct LockstepSession::World {
  SimConfig config;
  LockstepOptions options;
  SimArm loaded;
  MujocoArm* arm;
  MujocoPlant plant;
  target_host::SimulatedNorFlash flash{kFlash};
  std::unique_ptr<app::ImageBoot<float>> boot;
  std::unique_ptr<AppRig<float>> rig;
  AppRig<float>::App* app = nullptr;
  std::unique_ptr<app::UpdateSession> update;
  std::unique_ptr<ImageUploader> uploader;
  std::unique_ptr<image::ImageModel<>> model = std::make_unique<image::ImageModel<>>();  // the running image's
  std::function<void(const hal::CanFrame&, std::uint64_t)> listener;
  bool booted = false;

  std::uint64_t next_plant_ns = 0, plant_ns = 0;
  SimulatedPerson* person = nullptr;
  SimulatedPerson::Wrench hand;

  World(const SimConfig& c, const LockstepOptions& o)
      : config(c), options(o), loaded(load_sim_arm(config)), arm(loaded.arm.get()), plant(*arm) {
    factory_install(flash, config.image);
    if (!image::load_image(config.image, *model).ok()) throw std::runtime_error("the image does not load");
    // The factory installed it above; the board judges it under its own key area.
    boot = std::make_unique<app::ImageBoot<float>>(flash, image::split_in_halves(kFlash),
                                                   app::BoardTrust{config.board_keys ? &*config.board_keys : nullptr, nullptr});
    const AppRig<float>::Options ro = rig_options(config, loaded);
    auto board = app_config<float>(loaded.robot, ro.profile, ro.rates, config.cyclic);
    board.tool_telemetry_hz = config.tool_telemetry_hz;
    board.escape.hold_ms = config.escape_hold_ms;
    if (options.update) {
      board.hot_swap = true;
      board.trial_confirm_cycles = options.trial_confirm_cycles;
    }
    rig = std::make_unique<AppRig<float>>(plant, *boot, board, ro);
    app = &rig->app();
    if (options.update) {
      app::UpdateConfig uc;
      uc.profile = ro.profile;
      update = std::make_unique<app::UpdateSession>(flash, *boot, uc);
      app->attach_update(*update);
      UploadOptions up;
      up.profile = ro.profile;
      uploader = std::make_unique<ImageUploader>(rig->bus().attach("uploader"), up);
    }
    plant_ns = static_cast<std::uint64_t>(std::llround(arm->timestep_s() * 1e9));
    rig->before_drives([this] {
      if (uploader) uploader->poll(rig->now_us());
      if (rig->now_ns() < next_plant_ns) return;  // the rig steps the arm in this advance: the hand pushes first
      next_plant_ns += plant_ns;
      if (person) {
        const double t = static_cast<double>(rig->now_ns()) * 1e-9;
        hand = person->wrench(t, arm->tool_position(), arm->tool_velocity(), arm->tool_rotation(),
                              arm->tool_angular_velocity(), app->engine().last_output().force_n.cast<double>());
        arm->set_wrist_wrench(hand.force_n, hand.moment_nm);
      }
    });
  }

  GuideSample sample() const {
    const auto& out = app->engine().last_output();
    GuideSample g;
    g.force_n = out.force_n.cast<double>();
    g.force_norm_n = static_cast<double>(out.force_n.norm());
    for (int n = 0; n < model->guide_count; ++n) {
      g.phase[static_cast<std::size_t>(n)] = static_cast<double>(out.phase[static_cast<std::size_t>(n)]);
      g.weight[static_cast<std::size_t>(n)] = static_cast<double>(out.weight[static_cast<std::size_t>(n)]);
    }
    return g;
  }

  // Steps until `done()` or `timeout_s` of simulated time; whether it held.
  bool run_until(const std::function<bool()>& done, double timeout_s) {
    return rig->run_until(done, static_cast<std::uint64_t>(timeout_s * 1e6));
  }

  void boot_app() {
    // Boot, bring the drives up.
    const auto boot_end = static_cast<std::uint64_t>(config.boot_timeout_s * 1e9);
    while (app->state() != app::AppState::running && rig->now_ns() < boot_end) rig->step();
    if (app->state() != app::AppState::running) {
      std::string why;  // the app's first error line says where (drive, object, abort code)
      for (const std::string& line : rig->log().lines()) {
        if (line.rfind("error: ", 0) == 0) {
          why = ": " + line.substr(7);
          break;
        }
      }
      const image::SlotReport& slot = boot->last_boot().slots[0];
      if (slot.state == image::SlotState::invalid_image) why += ": the image: " + describe_image_error(slot.image, config.image);
      throw std::runtime_error(std::string("the app did not reach running: ") + app::to_string(app->state()) + " / " +
                               app::to_string(app->fault_cause()) +
                               (app->boot_result().ok ? "" : std::string(" (") + app->boot_result().reason + ")") + why);
    }
    booted = true;
  }

  bool no_drive_enabled() {
    for (int j = 0; j < app->config().drives; ++j) {
      if (rig->drives().drive(j).state() == can::cia402::PowerState::operation_enabled) return false;
    }
    return true;
  }

  // Brakes closed, the arm back at the ready pose, drives enabled: carts at their starts.
  void reset_arm() {
    if (app->state() != app::AppState::disabled) {
      if (rig->send_host(can::HostCommandKind::disable, 0) != hal::SendResult::ok) {
        throw std::runtime_error("the host link could not send disable");
      }
      // Never move the arm under torque: the drives switch at the SYNC that carries the
      // new controlword, after the app.
      if (!run_until([&] { return app->state() == app::AppState::disabled && no_drive_enabled(); }, 1.0)) {
        throw std::runtime_error(std::string("the app did not disable the drives: ") + app::to_string(app->state()));
      }
    }
    plant.reset_pose(ready_pose(*arm));
    if (rig->send_host(can::HostCommandKind::enable, 0) != hal::SendResult::ok) {
      throw std::runtime_error("the host link could not send enable");
    }
    if (!run_until([&] { return app->state() == app::AppState::running; }, 1.0)) {
      throw std::runtime_error(std::string("the app did not run again after enable: ") + app::to_string(app->state()) +
                               " / " + app::to_string(app->fault_cause()));
    }
  }
};

LockstepSession::LockstepSession(const SimConfig& config, const LockstepOptions& options)
    : w_(std::make_unique<World>(config, options)) {}

LockstepSession::~LockstepSession() = default;

void LockstepSession::on_frame(std::function<void(const hal::CanFrame&, std::uint64_t)> listener) {
  w_->listener = std::move(listener);
  if (!w_->listener) {
    w_->rig->bus().set_monitor({});
    return;
  }
  w_->rig->bus().set_monitor([this](const target_host::BusTraceEntry& e) {
    if (!e.error) w_->listener(e.frame, e.end_ns);
  });
}

void LockstepSession::set_person(const PersonParams& person) { w_->config.person = person; }

double LockstepSession::now_s() const { return static_cast<double>(w_->rig->now_ns()) * 1e-9; }

std::uint32_t LockstepSession::counter(app::Counter c) const { return w_->app->counter(c); }

EpisodeResult LockstepSession::run_episode(const EpisodeSpec& episode, const EpisodeLogs& logs,
                                           std::optional<GuideMode> mode_override) {
  World& w = *w_;
  const auto wall0 = std::chrono::steady_clock::now();
  const std::uint64_t start_ns = w.booted ? w.rig->now_ns() : 0;
  if (!w.booted) {
    w.boot_app();
  } else {
    w.reset_arm();
  }
  const std::optional<GuideMode> mode = mode_override ? mode_override : w.config.mode;
  if (mode && w.rig->send_host(can::HostCommandKind::set_mode, static_cast<std::uint8_t>(*mode)) != hal::SendResult::ok) {
    throw std::runtime_error("the host link refused the mode command");
  }
  const std::uint64_t settle_end = w.rig->now_ns() + static_cast<std::uint64_t>(w.config.settle_s * 1e9);
  while (w.rig->now_ns() < settle_end) w.rig->step();
  if (mode && w.app->mode() != *mode) throw std::runtime_error("the app did not take the mode");

  SimConfig config = w.config;  // what the monitor reports: this episode's mode
  config.mode = mode;
  const double t0 = static_cast<double>(w.rig->now_ns()) * 1e-9;
  SimulatedPerson person(config.person, config.tasks, episode, w.arm->tool_position(), w.arm->tool_rotation(), t0);
  w.person = &person;
  struct Scope {  // the world refers to the person only while this episode runs
    World& w;
    ~Scope() {
      w.person = nullptr;
      w.rig->on_cycle({});
      w.arm->clear_wrist_wrench();
      w.hand = {};
    }
  } scope{w};
  const std::uint32_t complete0 = w.app->counter(app::Counter::task_complete);
  EpisodeMonitor monitor(config, episode, *w.arm, w.plant, person, guide_mean_paths(*w.model), t0, logs);
  bool done = false;
  w.rig->on_cycle([&](const AppRig<float>::App::CycleReport&) {
    done = monitor.observe(static_cast<double>(w.rig->now_ns()) * 1e-9, w.sample(), w.hand);
  });
  while (!done) w.rig->step();

  EpisodeResult res = monitor.finish(w.sample());
  res.task_complete_events = w.app->counter(app::Counter::task_complete) - complete0;
  res.sim_time_s = static_cast<double>(w.rig->now_ns() - start_ns) * 1e-9;
  res.app_state = app::to_string(w.app->state());
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

SwapReport LockstepSession::upload_and_swap(std::span<const std::uint8_t> image, double timeout_s) {
  World& w = *w_;
  if (!w.uploader) throw std::runtime_error("this session has no update session (LockstepOptions::update)");
  if (!w.booted) w.boot_app();
  auto next = std::make_unique<image::ImageModel<>>();
  if (const image::ImageCheck c = image::load_image(image, *next); !c.ok()) {
    throw std::runtime_error("the new image: " + describe_image_error(c.error, image));
  }
  SwapReport r;
  r.bytes = image.size();
  const std::uint32_t swaps0 = w.app->swaps(), overruns0 = w.app->counter(app::Counter::overrun),
                      missing0 = w.app->counter(app::Counter::feedback_missing), cycles0 = w.app->last_cycle().index;
  const std::uint32_t commits0 = w.update->commits();
  const double t0 = now_s();
  w.uploader->start(image);
  double committed_s = -1;
  const bool swapped = w.run_until(
      [&] {
        if (committed_s < 0 && w.update->commits() != commits0) committed_s = now_s();
        return w.app->swaps() != swaps0 || (w.uploader->finished() && !w.uploader->ok()) ||
               (w.uploader->ok() && w.app->last_swap() != app::SwapCheck::ok);
      },
      timeout_s);
  if (w.uploader->finished() && !w.uploader->ok()) throw std::runtime_error("the upload failed: " + w.uploader->error());
  if (!swapped || w.app->swaps() == swaps0) {
    throw std::runtime_error(std::string("the uploaded image was not swapped in: ") + app::to_string(w.app->last_swap()));
  }
  r.upload_s = committed_s - t0;
  r.to_swap_s = now_s() - t0;
  w.model = std::move(next);
  r.guides = w.app->engine().guide_count();
  r.overruns = w.app->counter(app::Counter::overrun) - overruns0;
  r.feedback_missing = w.app->counter(app::Counter::feedback_missing) - missing0;
  r.cycles = w.app->last_cycle().index - cycles0;
  return r;
}

}  // namespace pvg::host
