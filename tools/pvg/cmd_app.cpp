// `pvg app`: the firmware's controller app (pvg/app/controller_app.hpp) as a Linux
// process on a SocketCAN interface. It boots the way a board does — the packed image
// is installed into the A/B slots of a simulated NOR flash and ImageBoot loads the
// newest valid one — then resets, configures and enables the drives on the bus and
// runs the closed loop in real time (CLOCK_MONOTONIC), until it has ticked --ticks
// times or gets SIGINT/SIGTERM. The drives are other processes (`pvg drives`, or real
// CiA 402 drives); a host talks to it over the host link (docs/can-protocol.md), and
// `pvg upload` sends it a new image into the inactive slot of that flash (in memory: a
// new process boots the --image again).
//
// Pacing: the loop sleeps in ppoll() on the socket until a frame arrives or the app's
// next deadline. It learns those from what the app sends: a SYNC at t means the
// feedback deadline at t + deadline and the next SYNC at t + period.
#include <poll.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "commands.hpp"
#include "process.hpp"
#include "pvg/app/controller_app.hpp"
#include "pvg/app/image_boot.hpp"
#include "pvg/app/update_session.hpp"
#include "pvg/can/sync.hpp"
#include "pvg/host/atomic_write.hpp"
#include "pvg/target_host/simulated_nor_flash.hpp"
#include "pvg/target_host/socketcan.hpp"
#include "pvg/target_host/system.hpp"

namespace pvg::cli {
namespace {

struct AppArgs {
  std::string can;
  std::string image_path;
  std::string bus = "fd";
  std::string profile = "standard";
  std::vector<double> torque_limits_nm;
  std::uint64_t ticks = 0;  // 0: until a signal
  std::uint32_t telemetry_hz = 50;
  std::uint32_t tool_telemetry_hz = 100;  // teaching: pvg record, pvg teach
  std::uint32_t escape_ms = 300;
  bool hot_swap = false;
  std::string ready_file;
  int rt_priority = 0;  // SCHED_FIFO priority; 0: the normal scheduler
  bool stop_on_fault = false;
};


constexpr const char* kCommand = "app";
[[noreturn]] void fail(const std::string& message) { cli::fail(kCommand, message); }

// The app's CAN port: the SocketCAN socket, noting when each SYNC went out.
class PacedPort final : public hal::Can {
 public:
  PacedPort(target_host::SocketCanPort& port, hal::Clock& clock) : port_(&port), clock_(&clock) {}
  hal::SendResult send(const hal::CanFrame& f) noexcept override {
    const hal::SendResult r = port_->send(f);
    std::uint8_t counter = 0;
    if (r == hal::SendResult::ok && can::decode_sync(f, counter)) {
      last_sync_us_ = clock_->now_us();
      ++syncs_;
    }
    return r;
  }
  bool receive(hal::CanFrame& f) noexcept override { return port_->receive(f); }
  hal::ErrorState error_state() noexcept override { return port_->error_state(); }
  std::uint64_t syncs() const { return syncs_; }
  hal::Micros last_sync_us() const { return last_sync_us_; }

 private:
  target_host::SocketCanPort* port_;
  hal::Clock* clock_;
  hal::Micros last_sync_us_ = 0;
  std::uint64_t syncs_ = 0;
};

using App = app::ControllerApp<float>;

// A flash large enough for two slots of this image, or of the largest one an upload
// may bring (4 KiB sectors).
hal::FlashGeometry flash_for(std::size_t image_bytes) {
  const std::uint32_t sector = 4096;
  const std::size_t largest = std::max(image_bytes, image::max_image_bytes<DefaultLimits>());
  const auto per_slot = static_cast<std::uint32_t>((largest + image::kTrailerAreaBytes) / sector + 2);
  return {.sector_size_bytes = sector, .sector_count = 2 * per_slot, .program_unit_bytes = 8};
}

struct Board {
  explicit Board(const hal::FlashGeometry& g) : flash(g), boot(flash, image::split_in_halves(g)) {}
  target_host::SimulatedNorFlash flash;
  app::ImageBoot<float> boot;
  target_host::SocketCanPort socket;
  target_host::SteadyClock clock;
  std::unique_ptr<PacedPort> port;
  std::unique_ptr<target_host::SimWatchdog> watchdog;
  target_host::StderrLog log;
  std::unique_ptr<App> app;
  std::unique_ptr<app::UpdateSession> update;  // uploads over the bus (pvg upload)
};

void install_image(Board& b, const std::string& bytes, const std::string& path) {
  image::ImageSlots<> installer(b.flash, image::split_in_halves(b.flash.geometry()));
  auto scratch = std::make_unique<image::ImageModel<>>();
  (void)installer.boot(*scratch);  // an erased flash: nothing runs yet
  const auto* data = reinterpret_cast<const std::uint8_t*>(bytes.data());
  const image::UpdateResult r = installer.install({data, bytes.size()});
  if (!r.ok()) {
    std::string why = image::to_string(r.status);
    if (r.status == image::UpdateStatus::invalid_image) {
      why += ": " + std::string(image::to_string(r.image.reason)) + " at byte " + std::to_string(r.image.offset);
    }
    fail(path + ": " + why);
  }
}

App::Config make_config(const AppArgs& a, int dof) {
  App::Config c;
  c.drives = dof;
  c.profile = a.bus == "classic" ? can::BusProfile::classic : can::BusProfile::fd;
  c.cyclic = parse_cyclic_profile(a.profile);
  if (c.profile == can::BusProfile::classic) c.rates.data_bps = c.rates.nominal_bps;
  c.telemetry_hz = a.telemetry_hz;
  c.tool_telemetry_hz = a.tool_telemetry_hz;
  c.escape.hold_ms = a.escape_ms;
  c.hot_swap = a.hot_swap;
  if (!a.torque_limits_nm.empty() && static_cast<int>(a.torque_limits_nm.size()) != dof) {
    fail("--torque-limits has " + std::to_string(a.torque_limits_nm.size()) + " values; the image's robot has " +
         std::to_string(dof) + " joints");
  }
  for (int j = 0; j < dof; ++j) {
    if (!a.torque_limits_nm.empty()) {
      c.joints[static_cast<std::size_t>(j)].torque_limit_nm = static_cast<float>(a.torque_limits_nm[static_cast<std::size_t>(j)]);
    }
  }
  return c;
}

// When the loop must look at the app again at the latest [µs, clock time].
hal::Micros next_wake(const App& app, const PacedPort& port, hal::Micros now) {
  constexpr hal::Micros kIdleUs = 1000;  // SDO, boot and heartbeat timeouts are tens of ms
  hal::Micros wake = now + kIdleUs;
  if (app.cyclic_running() && port.syncs() == 0) return now;  // NMT start went out: the first SYNC is due now
  if (app.cyclic_running()) {
    const hal::Micros sync = port.last_sync_us();
    const hal::Micros deadline = sync + std::uint64_t{app.period_us()} * app.config().feedback_deadline_permille / 1000;
    const hal::Micros next_sync = sync + app.period_us();
    if (deadline > now && deadline < wake) wake = deadline;
    if (next_sync > now && next_sync < wake) wake = next_sync;
    if (next_sync <= now) wake = now;  // due already
  }
  return wake;
}

// Faults no host command can clear (docs/can-protocol.md, host command 2).
bool permanent(app::FaultCause c) {
  return c == app::FaultCause::boot_failed || c == app::FaultCause::config_rejected || c == app::FaultCause::sdo_failed ||
         c == app::FaultCause::boot_timeout;
}

void print_summary(const Board& b, std::uint64_t ticks) {
  const App& app = *b.app;
  std::printf("pvg app: %llu engine ticks, %u cycles, %llu SYNC sent, state %s, fault %s, mode %d\n",
              static_cast<unsigned long long>(ticks), app.last_cycle().index,
              static_cast<unsigned long long>(b.port->syncs()), app::to_string(app.state()),
              app::to_string(app.fault_cause()), static_cast<int>(app.mode()));
  std::printf("pvg app: counters:");
  for (int k = 0; k < app::kCounterCount; ++k) {
    const auto c = static_cast<app::Counter>(k);
    std::printf(" %s=%u", app::to_string(c), app.counter(c));
  }
  std::printf("\npvg app: watchdog: %u expiries, longest gap between kicks %llu us; socket: %llu error frames, %llu dropped\n",
              b.watchdog->expiries(), static_cast<unsigned long long>(b.watchdog->longest_gap_us()),
              static_cast<unsigned long long>(b.socket.error_frames()),
              static_cast<unsigned long long>(b.socket.dropped_frames()));
  print_cpu_used("pvg app");
  std::fflush(stdout);
}

int run(const AppArgs& a) {
  std::string bytes, error;
  if (a.ready_file.empty()) {
    check_outputs(kCommand, {{"--image", a.image_path}}, {});
  } else {
    check_outputs(kCommand, {{"--image", a.image_path}}, {{"--ready-file", a.ready_file}});
  }
  if (!host::read_file(a.image_path, bytes, error, image::max_image_bytes<DefaultLimits>())) fail(error);
  auto board = std::make_unique<Board>(flash_for(bytes.size()));
  Board& b = *board;
  install_image(b, bytes, a.image_path);

  const bool fd = a.bus != "classic";
  if (std::string e = b.socket.open(a.can, fd); !e.empty()) fail(e);
  b.port = std::make_unique<PacedPort>(b.socket, b.clock);
  b.watchdog = std::make_unique<target_host::SimWatchdog>(b.clock);

  // The drive count is the image's: peek at the model the boot will load.
  auto peek = std::make_unique<image::ImageModel<>>();
  const image::ImageCheck check =
      image::load_image({reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()}, *peek);
  if (!check.ok()) fail(a.image_path + ": " + image::to_string(check.error.reason));
  b.app = std::make_unique<App>(
      app::AppHal{*b.port, b.clock, *b.watchdog, b.log},
      make_config(a, peek->chain.dof), b.boot);

  app::UpdateConfig uc;
  uc.profile = fd ? can::BusProfile::fd : can::BusProfile::classic;
  b.update = std::make_unique<app::UpdateSession>(b.flash, b.boot, uc);
  b.app->attach_update(*b.update);
  b.flash.set_timing(target_host::kMcuFlashTiming);  // uploads meet an MCU's erase and program times

  if (std::string e = set_rt_priority(a.rt_priority); !e.empty()) fail(e);
  stop_on_signals();
  std::uint64_t ticks = 0;
  std::uint32_t seen_cycle = 0;
  bool announced = false;
  std::uint32_t commits = 0;
  pollfd pfd{b.socket.native_handle(), POLLIN, 0};
  while (!stop_requested()) {
    b.app->poll();
    b.watchdog->check();
    const App::CycleReport& r = b.app->last_cycle();
    if (r.index != seen_cycle) {
      seen_cycle = r.index;
      if (r.ticked) ++ticks;
    }
    if (!announced && b.app->state() == app::AppState::running) {
      announced = true;
      std::printf("pvg app: running on %s: %d drives, %u Hz, %d guides, mode %d\n", a.can.c_str(),
                  b.app->config().drives, 1'000'000u / b.app->period_us(), b.app->engine().guide_count(),
                  static_cast<int>(b.app->mode()));
      std::fflush(stdout);
      if (!a.ready_file.empty()) {
        if (std::string e = host::write_file_atomically(a.ready_file, "running\n"); !e.empty()) fail(e);
      }
    }
    if (b.update->commits() != commits) {
      commits = b.update->commits();
      std::printf("pvg app: upload committed to slot %d: it runs on trial at the next boot\n", b.update->target_slot());
      std::fflush(stdout);
    }
    if (a.ticks != 0 && ticks >= a.ticks) break;
    if (b.app->state() == app::AppState::fault && (a.stop_on_fault || permanent(b.app->fault_cause()))) break;
    const hal::Micros now = b.clock.now_us();
    const hal::Micros wake = next_wake(*b.app, *b.port, now);
    const hal::Micros wait_us = wake > now ? wake - now : 0;
    const timespec timeout{static_cast<time_t>(wait_us / 1'000'000), static_cast<long>(wait_us % 1'000'000) * 1000};
    if (::ppoll(&pfd, 1, &timeout, nullptr) < 0 && errno != EINTR) fail(std::string("ppoll: ") + std::strerror(errno));
  }
  print_summary(b, ticks);
  if (b.app->state() == app::AppState::fault) {
    std::fprintf(stderr, "pvg app: ended with a latched fault: %s\n", app::to_string(b.app->fault_cause()));
    return 1;
  }
  if (a.ticks != 0 && ticks < a.ticks) {
    std::fprintf(stderr, "pvg app: stopped by a signal after %llu of %llu ticks\n", static_cast<unsigned long long>(ticks),
                 static_cast<unsigned long long>(a.ticks));
  }
  return 0;
}

}  // namespace

void add_app_command(CLI::App& cli) {
  auto* cmd = cli.add_subcommand(
      "app", "Run the controller app on a SocketCAN interface (the drives are other processes: pvg drives)");
  static AppArgs a;
  cmd->add_option("--can", a.can, "SocketCAN interface (vcan0, can0, ...)")->required();
  cmd->add_option("--image", a.image_path, "Flash image to boot (pvg pack)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--bus", a.bus, "Bus profile")->check(CLI::IsMember({"fd", "classic"}))->capture_default_str();
  cmd->add_option("--profile", a.profile, kProfileHelp)
      ->check(CLI::IsMember({"standard", "pvg-e2e"}))
      ->capture_default_str();
  cmd->add_option("--torque-limits", a.torque_limits_nm,
                  "Per-joint torque limit [N m], one per joint, comma separated: overrides the image's joint efforts")
      ->delimiter(',');
  cmd->add_option("--ticks", a.ticks, "Stop after this many engine ticks (0: run until SIGINT/SIGTERM)")
      ->transform(whole_number(0, INT64_MAX))
      ->capture_default_str();
  cmd->add_option("--telemetry", a.telemetry_hz, "Host-link telemetry rate [Hz]")
      ->transform(whole_number(0, 100000))
      ->capture_default_str();
  cmd->add_option("--tool-telemetry", a.tool_telemetry_hz,
                  "Tool position and velocity frames for teaching (pvg record, pvg teach) [Hz]; 0: off")
      ->transform(whole_number(0, 100000))
      ->capture_default_str();
  cmd->add_option("--escape-ms", a.escape_ms,
                  "Escape event after every weight stayed below 0.05 this long in soft mode [ms]; 0: off")
      ->transform(whole_number(0, 60000))
      ->capture_default_str();
  cmd->add_flag("--hot-swap", a.hot_swap,
                "An uploaded image with the running robot and parameters replaces the guides between two ticks "
                "(otherwise it runs from the next boot)");
  cmd->add_option("--rt-priority", a.rt_priority, "Run with SCHED_FIFO at this priority (1..99; 0: normal scheduling)")
      ->transform(whole_number(0, 99))
      ->capture_default_str();
  cmd->add_option("--ready-file", a.ready_file, "Written once the app is running (for scripts)");
  cmd->add_flag("--stop-on-fault", a.stop_on_fault,
                "Exit (code 1) when a fault latches, instead of waiting for the host's enable");
  cmd->callback([] {
    const int rc = run(a);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace pvg::cli
