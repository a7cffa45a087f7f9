// `pvg drives`: the simulated arm as a Linux process on a SocketCAN interface — one
// simulated CiA 402 drive per joint, each its own CAN node (1..joints), all moving one
// JointPlant (host/drives SocketDrives). The robot (chain, masses) comes from the same
// flash image the app boots, so the plant and the controller agree on the arm.
// Runs until SIGINT/SIGTERM (or --seconds), then prints each drive's counters.
//
// Pacing: the plant is integrated in fixed steps up to the clock's time
// (CLOCK_MONOTONIC) whenever the process wakes — on any frame, or every millisecond for
// the drives' own timers (boot-up, heartbeat, command deadline).
#include <poll.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "commands.hpp"
#include "process.hpp"
#include "pvg/eds/read.hpp"
#include "pvg/eds/sim_drive_spec.hpp"
#include "pvg/host/atomic_write.hpp"
#include "pvg/host/joint_plant.hpp"
#include "pvg/host/socket_drives.hpp"
#include "pvg/image/validate.hpp"
#include "pvg/target_host/system.hpp"

namespace pvg::cli {
namespace {

struct DrivesArgs {
  std::string can;
  std::string image_path;
  std::string bus = "fd";
  std::string profile = "standard";
  std::vector<std::string> eds;  // FILE (every joint) or J=FILE
  std::vector<double> q0_rad;
  std::vector<double> rated_torque_nm;
  double plant_step_s = 5e-4;
  double seconds = 0;  // 0: until a signal
  std::string ready_file;
  int rt_priority = 0;  // SCHED_FIFO priority; 0: the normal scheduler
};


constexpr const char* kCommand = "drives";
[[noreturn]] void fail(const std::string& message) { cli::fail(kCommand, message); }

// The Panda-like arm's "ready" pose, the bundled robot's usual start [rad].
constexpr double kReadyPose[7] = {0, -0.7853981633974483, 0, -2.356194490192345, 0, 1.5707963267948966, 0.7853981633974483};

host::JointPlant::Joints start_pose(const DrivesArgs& a, int dof) {
  host::JointPlant::Joints q = host::JointPlant::Joints::Zero();
  if (!a.q0_rad.empty()) {
    if (static_cast<int>(a.q0_rad.size()) != dof) {
      fail("--q0 has " + std::to_string(a.q0_rad.size()) + " values; the image's robot has " + std::to_string(dof) +
           " joints");
    }
    for (int j = 0; j < dof; ++j) q(j) = a.q0_rad[static_cast<std::size_t>(j)];
  } else if (dof == 7) {
    for (int j = 0; j < dof; ++j) q(j) = kReadyPose[j];
  }
  return q;
}

int run(const DrivesArgs& a) {
  std::string bytes, error;
  if (a.ready_file.empty()) {
    check_outputs(kCommand, {{"--image", a.image_path}}, {});
  } else {
    check_outputs(kCommand, {{"--image", a.image_path}}, {{"--ready-file", a.ready_file}});
  }
  if (!host::read_file(a.image_path, bytes, error, image::max_image_bytes<DefaultLimits>())) fail(error);
  auto model = std::make_unique<image::ImageModel<>>();
  const image::ImageCheck check =
      image::load_image({reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()}, *model);
  if (!check.ok()) {
    fail(a.image_path + ": " + image::to_string(check.error.reason) + " at byte " + std::to_string(check.error.offset));
  }
  const host::JointPlant::Chain chain = convert_chain<double>(model->chain);
  const int dof = chain.dof;
  if (!a.rated_torque_nm.empty() && static_cast<int>(a.rated_torque_nm.size()) != dof) {
    fail("--rated-torque has " + std::to_string(a.rated_torque_nm.size()) + " values; the image's robot has " +
         std::to_string(dof) + " joints");
  }
  if (!(a.plant_step_s > 0 && a.plant_step_s <= 1e-2)) fail("--plant-step must be in (0, 0.01] s");
  // --eds: the drives behave as their EDS says (objects, access, identity, rated torque).
  const std::vector<std::string> eds_of = per_joint_files(kCommand, "--eds", a.eds, dof);
  std::vector<std::optional<eds::SimDriveSpec>> specs(static_cast<std::size_t>(dof));
  for (int j = 0; j < dof; ++j) {
    const std::string& path = eds_of[static_cast<std::size_t>(j)];
    if (path.empty()) continue;
    eds::EdsReadResult r = eds::read_eds_file(path);
    if (!r.errors.empty()) {
      std::string text;
      for (const auto& d : r.errors) text += "\n  " + eds::to_string(d);
      fail("--eds: " + path + " is not a usable EDS:" + text);
    }
    specs[static_cast<std::size_t>(j)] = eds::sim_drive_spec(r.description, static_cast<std::uint8_t>(j + 1));
    if (a.bus == "fd" && !specs[static_cast<std::size_t>(j)]->can_fd) {
      fail("--eds: " + path + ": the drive has no CAN FD ([PvgDeviceInfo] CanFd=1); run it with --bus classic");
    }
  }
  const host::JointPlant::Joints q0 = start_pose(a, dof);
  host::JointPlant plant(chain, host::JointPlant::joints_from_chain(chain, q0), q0);

  host::SocketDrivesConfig dc;
  dc.iface = a.can;
  dc.profile = a.bus == "classic" ? can::BusProfile::classic : can::BusProfile::fd;
  dc.cyclic = parse_cyclic_profile(a.profile);
  // 0x6076 of each drive: the flag's values, else its EDS's default, else the image's joint
  // efforts (URDF <limit effort>).
  dc.rated_torque_nm = a.rated_torque_nm;
  if (dc.rated_torque_nm.empty()) {
    for (int j = 0; j < dof; ++j) {
      const auto& spec = specs[static_cast<std::size_t>(j)];
      dc.rated_torque_nm.push_back(spec && spec->rated_torque_mnm
                                       ? *spec->rated_torque_mnm / 1000.0
                                       : static_cast<double>(model->joint_limits.joints[static_cast<std::size_t>(j)].effort_nm));
    }
  }
  dc.customize = [&specs, &model](int j, host::SimDriveConfig& c) {
    // The encoder the image names (pvg pack --encoder): a drive that does not convert
    // reports counts × gear per joint revolution; one in SI units is told its resolution
    // at start-up (0x608F/0x6091).
    if (j < model->drives.dof) {
      c.counts_per_rev = host::sim_counts_per_joint_rev(model->drives.drives[static_cast<std::size_t>(j)], c.counts_per_rev);
    }
    const auto& spec = specs[static_cast<std::size_t>(j)];
    if (!spec) return;
    c.objects = spec->objects;
    c.vendor_id = spec->vendor_id;
    c.product_code = spec->product_code;
    c.revision = spec->revision;
  };
  std::string open_error;
  const std::unique_ptr<host::SocketDrives> drives = host::SocketDrives::open(dc, plant, open_error);
  if (!drives) fail(open_error);
  pollfd pfd{drives->native_handle(), POLLIN, 0};

  if (std::string e = set_rt_priority(a.rt_priority); !e.empty()) fail(e);
  stop_on_signals();
  target_host::SteadyClock clock;
  double plant_time_s = 0;
  bool announced = false;
  while (!stop_requested()) {
    const hal::Micros now = clock.now_us();
    if (a.seconds > 0 && static_cast<double>(now) * 1e-6 >= a.seconds) break;
    const double t_s = static_cast<double>(now) * 1e-6;
    while (plant_time_s + a.plant_step_s <= t_s) {
      plant.step(a.plant_step_s);
      plant_time_s += a.plant_step_s;
    }
    drives->poll(now);
    if (!announced) {
      announced = true;
      std::printf("pvg drives: %d drives (nodes 1..%d) on %s\n", dof, dof, a.can.c_str());
      std::fflush(stdout);
      if (!a.ready_file.empty()) {
        if (std::string e = host::write_file_atomically(a.ready_file, "ready\n"); !e.empty()) fail(e);
      }
    }
    const timespec timeout{0, 1'000'000};  // the drives' timers are milliseconds
    if (::ppoll(&pfd, 1, &timeout, nullptr) < 0 && errno != EINTR) {
      fail(std::string("ppoll: ") + std::strerror(errno));
    }
  }
  std::fputs(drives->summary("pvg drives").c_str(), stdout);
  print_cpu_used("pvg drives");
  std::fflush(stdout);
  return 0;
}

}  // namespace

void add_drives_command(CLI::App& cli) {
  auto* cmd = cli.add_subcommand(
      "drives", "Run simulated CiA 402 drives (one CAN node per joint) and their arm on a SocketCAN interface");
  static DrivesArgs a;
  cmd->add_option("--can", a.can, "SocketCAN interface (vcan0, can0, ...)")->required();
  cmd->add_option("--image", a.image_path, "Flash image whose robot the drives move (pvg pack)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--bus", a.bus, "Bus profile")->check(CLI::IsMember({"fd", "classic"}))->capture_default_str();
  cmd->add_option("--eds", a.eds,
                  "The drives' EDS (CiA 306): FILE for every joint or J=FILE for joint J; the simulated drive has "
                  "its objects, access, identity and rated torque (repeatable)");
  cmd->add_option("--profile", a.profile, kProfileHelp)
      ->check(CLI::IsMember({"standard", "pvg-e2e"}))
      ->capture_default_str();
  cmd->add_option("--q0", a.q0_rad, "Start pose [rad], one per joint, comma separated (default: the ready pose)")
      ->delimiter(',');
  cmd->add_option("--rated-torque", a.rated_torque_nm,
                  "Rated torque (object 0x6076) per joint [N m], comma separated (default: the image's joint efforts)")
      ->delimiter(',');
  cmd->add_option("--plant-step", a.plant_step_s, "Plant integration step [s]")->capture_default_str();
  cmd->add_option("--seconds", a.seconds, "Stop after this long (0: run until SIGINT/SIGTERM) [s]")->capture_default_str();
  cmd->add_option("--rt-priority", a.rt_priority, "Run with SCHED_FIFO at this priority (1..99; 0: normal scheduling)")
      ->transform(whole_number(0, 99))
      ->capture_default_str();
  cmd->add_option("--ready-file", a.ready_file, "Written once the drives listen on the bus (for scripts)");
  cmd->callback([] {
    const int rc = run(a);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace pvg::cli
