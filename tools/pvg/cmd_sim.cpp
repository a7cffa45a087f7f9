// `pvg sim`: the firmware app booted from an image on the host target, driving the MuJoCo
// arm through the simulated CAN bus and CiA 402 drives while the simulated person does
// a scenario. Lockstep and deterministic: the same image, mode, scenario and seed give
// the same bytes in both logs. Prints one line of metrics per episode, a summary and
// the real-time factor.
//
// With --can IFACE the app is not in this process: `pvg sim` is the world (arm, drives,
// person) on a SocketCAN interface, in real time, and the app is `pvg app --can IFACE`
// (or a controller board) on the same bus (host/sim socketcan_session.hpp).
#include <cstdio>
#include <memory>
#include <string>

#include "bundled_data.hpp"
#include "cli_support.hpp"
#include "commands.hpp"
#include "process.hpp"
#include "pvg/host/atomic_write.hpp"
#include "pvg/host/image_inspect.hpp"
#include "pvg/image/format.hpp"
#include "pvg/host/sim_scenario.hpp"
#include "pvg/host/sim_session.hpp"
#include "pvg/host/signing.hpp"
#include "pvg/host/socketcan_session.hpp"

namespace pvg::cli {

namespace {
struct SimArgs {
  std::string image_path;
  std::string urdf_path;
  std::string mode = "image";
  std::string csv_path, canlog_path;
  std::uint64_t step_us = 10;
  std::string can;          // multi-process mode: the SocketCAN interface
  std::string bus = "fd";
  std::string profile = "standard";
  std::string eds = cli::bundled_data("drives/pvg_fd_drive.eds");
  double app_timeout_s = 10;
  std::string ready_file;
  int rt_priority = 0;
  std::uint32_t tool_telemetry_hz = 0;  // lockstep app: teaching telemetry (AppConfig)
  std::uint32_t escape_ms = 0;
  host::ScenarioOptions scenario;
  host::PersonParams person;
  std::string keys_path;  // --keys BOARD
  std::string mac_key;    // --can: the board's host-command MAC key
};

[[noreturn]] void fail(const std::string& message) { cli::fail("sim", message); }

void run(const SimArgs& a) {
  std::vector<host::NamedFile> outputs;
  if (!a.csv_path.empty()) outputs.push_back({"--log", a.csv_path});
  if (!a.canlog_path.empty()) outputs.push_back({"--canlog", a.canlog_path});
  if (!a.ready_file.empty()) outputs.push_back({"--ready-file", a.ready_file});
  std::vector<host::NamedFile> inputs = {{"--image", a.image_path}, {"--urdf", a.urdf_path}};
  if (!a.keys_path.empty()) inputs.push_back({"--keys", a.keys_path});
  check_outputs("sim", inputs, outputs);
  host::SimConfig config;
  config.urdf_path = a.urdf_path;
  std::string bytes, error;
  if (!host::read_file(a.image_path, bytes, error, image::max_image_bytes<DefaultLimits>())) fail(error);
  config.image.assign(bytes.begin(), bytes.end());
  if (!a.keys_path.empty()) {
    keys::TrustedKeys board_keys;
    if (std::string e = host::read_key_area_file(a.keys_path, board_keys); !e.empty()) fail("--keys " + e);
    if (!a.can.empty()) fail("--keys: the board's key area is the app's (pvg sim --can runs the world only)");
    config.board_keys = board_keys;
  }
  if (a.mode != "image") config.mode = host::parse_mode(a.mode);
  config.step_ns = a.step_us * 1000;
  config.cyclic = parse_cyclic_profile(a.profile);
  if (config.cyclic == can::CyclicProfile::standard) config.drive_eds = a.eds;
  config.person = a.person;
  config.tool_telemetry_hz = a.tool_telemetry_hz;
  config.escape_hold_ms = a.escape_ms;
  if (!a.can.empty() && (a.tool_telemetry_hz != 0 || a.escape_ms != 0)) {
    fail("--tool-telemetry and --escape-ms set up the lockstep app; with --can they are pvg app's options");
  }
  std::vector<host::EpisodeSpec> episodes;
  try {
    episodes = host::scenario_episodes(a.scenario, static_cast<int>(config.tasks.size()));
  } catch (const std::invalid_argument& e) {
    fail(e.what());
  }
  // A bad image is named before anything runs (the simulated board would refuse it too).
  if (const host::ImageReport rep = host::inspect_image(config.image); !rep.ok()) {
    fail(a.image_path + ": not a valid image: " + host::describe_image_error(rep.verdict.error, config.image));
  }
  std::unique_ptr<host::SocketCanSession> bus;
  if (!a.mac_key.empty() && a.can.empty()) fail("--mac-key: for --can (the app in this process takes plain commands)");
  if (!a.can.empty()) {
    if (!a.canlog_path.empty()) fail("--canlog records the simulated bus; on " + a.can + " record it with candump -L");
    host::SocketCanSessionConfig sc;
    sc.iface = a.can;
    sc.fd = a.bus == "fd";
    sc.cyclic = config.cyclic;
    sc.stop_requested = [] { return stop_requested(); };
    if (!a.mac_key.empty()) {
      keys::MacKey key{};
      if (std::string e = read_mac_key(a.mac_key, key); !e.empty()) fail("--mac-key " + e);
      sc.mac_key = key;
    }
    try {
      bus = std::make_unique<host::SocketCanSession>(config, sc);
    } catch (const std::runtime_error& e) {
      fail(e.what());
    }
    if (std::string e = set_rt_priority(a.rt_priority); !e.empty()) fail(e);
    stop_on_signals();
    std::printf("pvg sim: the arm's drives listen on %s; waiting for the app\n", a.can.c_str());
    std::fflush(stdout);
    if (!a.ready_file.empty()) {
      if (std::string e = host::write_file_atomically(a.ready_file, "ready\n"); !e.empty()) fail(e);
    }
    try {
      bus->wait_for_app(a.app_timeout_s);
    } catch (const std::runtime_error& e) {
      fail(e.what());
    }
  }
  std::string csv, candump;
  double sim_s = 0, wall_s = 0, time_sum = 0, error_sum = 0;
  int collided = 0, completed = 0;
  std::printf("%-3s %-12s %-16s %5s %6s %9s %10s %9s %8s %6s  %s\n", "ep", "task", "behaviour", "done", "time_s",
              "err_cm", "max_err_cm", "collision", "maxF_N", "rtf", "final weights");
  for (std::size_t k = 0; k < episodes.size(); ++k) {
    host::EpisodeLogs logs;
    logs.csv = a.csv_path.empty() ? nullptr : &csv;
    logs.candump = a.canlog_path.empty() ? nullptr : &candump;
    logs.time_offset_us = static_cast<std::uint64_t>(sim_s * 1e6 + 0.5);
    logs.episode_index = static_cast<int>(k);
    host::EpisodeResult r;
    try {
      r = bus ? bus->run_episode(episodes[k], logs) : host::run_episode(config, episodes[k], logs);
    } catch (const std::exception& e) {
      if (bus) {
        bus->disable_drives();  // best effort: brakes closed before this process leaves
        std::fputs(bus->summary().c_str(), stderr);
      }
      fail(a.image_path + ": episode " + std::to_string(k) + ": " + e.what());
    }
    sim_s += r.sim_time_s;
    wall_s += r.wall_time_s;
    time_sum += r.execution_time_s;
    error_sum += r.mean_error_m;
    collided += r.collided ? 1 : 0;
    completed += r.completed ? 1 : 0;
    std::string weights;
    for (double w : r.final_weight) weights += (weights.empty() ? "" : " ") + std::to_string(w).substr(0, 5);
    std::printf("%-3zu %-12s %-16s %5s %6.2f %9.2f %10.2f %9s %8.1f %6.1f  %s%s\n", k, r.task.c_str(), r.behaviour.c_str(),
                r.completed ? "yes" : "no", r.execution_time_s, 100 * r.mean_error_m, 100 * r.max_error_m,
                r.collided ? "yes" : "no", r.max_guide_force_n, r.sim_time_s / r.wall_time_s, weights.c_str(),
                (r.collided ? "  first contact " + r.first_contact : std::string()).c_str());
    if (r.app_state != "running") std::printf("    the app ended in state %s\n", r.app_state.c_str());
  }
  if (bus) {
    bus->disable_drives();
    std::fputs(bus->summary().c_str(), stdout);
    print_cpu_used("pvg sim");
  }
  const double n = static_cast<double>(episodes.size());
  std::printf("summary: %zu episodes, completed %d, mean execution time %.2f s, mean position error %.2f cm, "
              "collisions %d (%.0f %%)\n",
              episodes.size(), completed, time_sum / n, 100 * error_sum / n, collided, 100.0 * collided / n);
  std::printf("real-time factor %.1f (%.2f s simulated in %.2f s)\n", sim_s / wall_s, sim_s, wall_s);
  if (!a.csv_path.empty()) {
    if (std::string e = host::write_file_atomically(a.csv_path, csv); !e.empty()) fail(e);
  }
  if (!a.canlog_path.empty()) {
    if (std::string e = host::write_file_atomically(a.canlog_path, candump); !e.empty()) fail(e);
  }
}
}  // namespace

void add_sim_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("sim", "Run a cupboard scenario: the app booted from an image, the MuJoCo arm, a simulated person");
  static SimArgs a;
  a.urdf_path = cli::bundled_data("robots/panda_like.urdf");
  cmd->add_option("--image", a.image_path, "Flash image (pvg pack)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--urdf", a.urdf_path, "Robot description the image was packed from")->check(CLI::ExistingFile)->capture_default_str();
  cmd->add_option("--mode", a.mode, "Guide mode, sent over the host link; 'image': the image's default")
      ->check(CLI::IsMember({"image", "zero", "soft", "hard"}))->capture_default_str();
  cmd->add_option("--scenario", a.scenario.name, "task | switch | escape | sequence")->capture_default_str();
  cmd->add_option("--task", a.scenario.task, "Task: 0 lower shelf, 1 upper shelf")
      ->transform(whole_number(0, 1))
      ->capture_default_str();
  cmd->add_option("--episodes", a.scenario.episodes, "Episodes (seeds seed, seed+1, ...)")
      ->transform(whole_number(1, 100000))
      ->capture_default_str();
  cmd->add_option("--seed", a.scenario.seed, "Seed of the first episode")
      ->transform(whole_number(0, UINT64_MAX))
      ->capture_default_str();
  cmd->add_option("--switch", a.scenario.switch_fraction, "switch/escape: when, as a fraction of the motion")->capture_default_str();
  cmd->add_option("--push", a.scenario.push_m, "escape: how far off the path the person pushes [m]")->capture_default_str();
  cmd->add_option("--timeout", a.scenario.timeout_s, "Per episode, after the motion starts [s]")->capture_default_str();
  cmd->add_option("--step-us", a.step_us, "Lockstep granularity [us] (not with --can: real time)")
      ->transform(whole_number(1, 1000))
      ->capture_default_str();
  cmd->add_option("--person-stiffness", a.person.stiffness_n_per_m, "The hand's stiffness [N/m]")->capture_default_str();
  cmd->add_option("--person-damping", a.person.damping_ns_per_m, "The hand's damping [N s/m]")->capture_default_str();
  cmd->add_option("--person-force", a.person.max_force_n, "The hand's largest force [N]")->capture_default_str();
  cmd->add_option("--person-drift", a.person.drift_m, "Sigma of the hand's path drift [m]")->capture_default_str();
  cmd->add_option("--person-duration", a.person.duration_s, "Nominal motion time [s]")->capture_default_str();
  cmd->add_option("--reach-turn", a.person.reach_turn_rad, "Tool turn from pointing down towards the cupboard [rad]")
      ->capture_default_str();
  cmd->add_option("--can", a.can,
                  "Multi-process: be the arm, drives and person on this SocketCAN interface; the app is `pvg app --can`");
  cmd->add_option("--bus", a.bus, "--can: bus profile")->check(CLI::IsMember({"fd", "classic"}))->capture_default_str();
  cmd->add_option("--eds", a.eds, "Standard profile: the EDS every simulated drive follows (lockstep; '' for the built-in)")
      ->capture_default_str();
  cmd->add_option("--profile", a.profile, kProfileHelp)
      ->check(CLI::IsMember({"standard", "pvg-e2e"}))
      ->capture_default_str();
  cmd->add_option("--app-timeout", a.app_timeout_s, "--can: how long to wait for the app's telemetry [s]")->capture_default_str();
  cmd->add_option("--ready-file", a.ready_file, "--can: written once the drives listen on the bus (for scripts)");
  cmd->add_option("--rt-priority", a.rt_priority, "--can: SCHED_FIFO priority (1..99; 0: normal scheduling)")
      ->transform(whole_number(0, 99))
      ->capture_default_str();
  cmd->add_option("--mac-key", a.mac_key,
                  "--can: the board's host-command MAC key (pvg keygen --mac): enable, disable and set mode authenticated")
      ->check(CLI::ExistingFile);
  cmd->add_option("--keys", a.keys_path,
                  "The board's key area (pvg provision): the app boots the image under it (lockstep only)");
  cmd->add_option("--tool-telemetry", a.tool_telemetry_hz,
                  "Lockstep: the app's tool telemetry for teaching (pvg record --candump) [Hz]; 0: off")
      ->transform(whole_number(0, 100000))
      ->capture_default_str();
  cmd->add_option("--escape-ms", a.escape_ms, "Lockstep: the app's escape event after this long with every weight low [ms]; 0: off")
      ->transform(whole_number(0, 60000))
      ->capture_default_str();
  cmd->add_option("--log", a.csv_path, "CSV log, one row per control cycle (--can: per arm step)");
  cmd->add_option("--canlog", a.canlog_path, "Every CAN frame, candump -L format");
  cmd->callback([] { run(a); });
}

}  // namespace pvg::cli
