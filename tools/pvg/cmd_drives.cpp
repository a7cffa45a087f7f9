// `pvg drives`: the simulated arm as a Linux process on a SocketCAN interface — one
// simulated CiA 402 drive (host/drives SimDrive) per joint, each its own CAN node
// (1..joints), all moving one JointPlant, like a multi-axis drive unit: the nodes share
// one socket, whose kernel filter passes only what some node accepts, and each frame
// read is handed to the nodes whose acceptance filter it passes (a socket per node
// costs a read per node per frame, which a VM at 250 MIPS notices). The robot (chain, masses) comes from
// the same flash image the app boots, so the plant and the controller agree on the arm.
// Runs until SIGINT/SIGTERM (or --seconds), then prints each drive's counters.
//
// Pacing: the plant is integrated in fixed steps up to the clock's time
// (CLOCK_MONOTONIC) whenever the process wakes — on any frame, or every millisecond for
// the drives' own timers (boot-up, heartbeat, command deadline).
#include <poll.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <deque>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "process.hpp"
#include "pvg/host/atomic_write.hpp"
#include "pvg/host/joint_plant.hpp"
#include "pvg/host/sim_drive.hpp"
#include "pvg/image/validate.hpp"
#include "pvg/target_host/socketcan.hpp"
#include "pvg/target_host/system.hpp"

namespace pvg::cli {
namespace {

struct DrivesArgs {
  std::string can;
  std::string image_path;
  std::string bus = "fd";
  std::vector<double> q0_rad;
  std::vector<double> rated_torque_nm;
  double plant_step_s = 5e-4;
  double seconds = 0;  // 0: until a signal
  std::string ready_file;
  int rt_priority = 0;  // SCHED_FIFO priority; 0: the normal scheduler
};


[[noreturn]] void fail(const std::string& message) {
  std::fprintf(stderr, "pvg drives: %s\n", message.c_str());
  throw CLI::RuntimeError(1);
}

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

can::NodeId node_of_joint(int joint) { return static_cast<can::NodeId>(joint + 1); }

// What a drive node accepts, as a real drive's acceptance filters would: NMT, SYNC, its
// command and its SDO requests.
bool accepts(can::NodeId node, bool fd, const hal::CanFrame& f) {
  if (f.extended) return false;
  return f.id == can::id::kNmt || f.id == can::id::kSync || f.id == (fd ? can::id::kCommandFd : can::id::rpdo1(node)) ||
         f.id == can::id::sdo_request(node);
}

// The same, for every node of the process, as the shared socket's kernel filter.
std::vector<can_filter> socket_filters(int nodes, bool fd) {
  const canid_t exact = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;  // standard data frames with this id
  std::vector<can_filter> out{{can::id::kNmt, exact}, {can::id::kSync, exact}};
  if (fd) out.push_back({can::id::kCommandFd, exact});
  for (int j = 0; j < nodes; ++j) {
    if (!fd) out.push_back({can::id::rpdo1(node_of_joint(j)), exact});
    out.push_back({can::id::sdo_request(node_of_joint(j)), exact});
  }
  return out;
}

// One node's hal::CanPort on the shared socket: sends go straight out, receives come
// from the node's inbox.
class NodePort {
 public:
  explicit NodePort(target_host::SocketCanPort& socket) : socket_(&socket) {}
  hal::SendResult send(const hal::CanFrame& f) noexcept { return socket_->send(f); }
  bool receive(hal::CanFrame& f) noexcept {
    if (inbox_.empty()) return false;
    f = inbox_.front();
    inbox_.pop_front();
    return true;
  }
  hal::ErrorState error_state() noexcept { return socket_->error_state(); }
  void deliver(const hal::CanFrame& f) { inbox_.push_back(f); }

 private:
  target_host::SocketCanPort* socket_;
  std::deque<hal::CanFrame> inbox_;
};

struct Node {
  std::unique_ptr<NodePort> port;
  std::unique_ptr<host::SimDrive> drive;
};

void print_summary(const std::vector<Node>& nodes, const target_host::SocketCanPort& socket) {
  for (const Node& n : nodes) {
    const host::SimDrive& d = *n.drive;
    const host::SimDriveCounters& c = d.counters();
    std::printf(
        "pvg drives: node %u: %s, NMT %u, applied %u, held %u, bad_crc %u, bad_format %u, stale %u, rpdo_timeouts %u, "
        "sdo %u (aborts %u), emcy %u (last %04X), feedback %u\n",
        static_cast<unsigned>(d.config().node), can::cia402::to_string(d.state()), static_cast<unsigned>(d.nmt_state()),
        c.commands_applied, c.commands_held, c.bad_crc, c.bad_format, c.stale_counter, c.rpdo_timeouts, c.sdo_requests,
        c.sdo_aborts, c.emcy_sent, static_cast<unsigned>(d.last_emcy_code()), c.feedback_sent);
  }
  std::printf("pvg drives: socket: %llu error frames, %llu dropped\n", static_cast<unsigned long long>(socket.error_frames()),
              static_cast<unsigned long long>(socket.dropped_frames()));
  print_cpu_used("pvg drives");
  std::fflush(stdout);
}

int run(const DrivesArgs& a) {
  std::string bytes, error;
  if (!host::read_file(a.image_path, bytes, error)) fail(error);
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
  const host::JointPlant::Joints q0 = start_pose(a, dof);
  host::JointPlant plant(chain, host::JointPlant::joints_from_chain(chain, q0), q0);

  const bool fd = a.bus != "classic";
  target_host::SocketCanPort socket;
  if (std::string e = socket.open(a.can, fd); !e.empty()) fail(e);
  if (std::string e = socket.set_receive_filters(socket_filters(dof, fd)); !e.empty()) fail(e);
  std::vector<Node> nodes(static_cast<std::size_t>(dof));
  for (int j = 0; j < dof; ++j) {
    Node& n = nodes[static_cast<std::size_t>(j)];
    n.port = std::make_unique<NodePort>(socket);
    host::SimDriveConfig c;
    c.node = node_of_joint(j);
    c.drives_on_bus = dof;
    c.profile = fd ? can::BusProfile::fd : can::BusProfile::classic;
    if (!a.rated_torque_nm.empty()) {
      c.rated_torque_mnm = static_cast<std::uint32_t>(a.rated_torque_nm[static_cast<std::size_t>(j)] * 1000.0 + 0.5);
    }
    n.drive = std::make_unique<host::SimDrive>(c, hal::CanRef(*n.port), plant, j);
  }
  pollfd pfd{socket.native_handle(), POLLIN, 0};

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
    hal::CanFrame f;
    while (socket.receive(f)) {
      for (int j = 0; j < dof; ++j) {
        if (accepts(node_of_joint(j), fd, f)) nodes[static_cast<std::size_t>(j)].port->deliver(f);
      }
    }
    for (Node& n : nodes) n.drive->poll(now);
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
  print_summary(nodes, socket);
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
  cmd->add_option("--q0", a.q0_rad, "Start pose [rad], one per joint, comma separated (default: the ready pose)")
      ->delimiter(',');
  cmd->add_option("--rated-torque", a.rated_torque_nm,
                  "Rated torque (object 0x6076) per joint [N m], comma separated (default 87 each)")
      ->delimiter(',');
  cmd->add_option("--plant-step", a.plant_step_s, "Plant integration step [s]")->capture_default_str();
  cmd->add_option("--seconds", a.seconds, "Stop after this long (0: run until SIGINT/SIGTERM) [s]")->capture_default_str();
  cmd->add_option("--rt-priority", a.rt_priority, "Run with SCHED_FIFO at this priority (1..99; 0: normal scheduling)")
      ->check(CLI::Range(0, 99))
      ->capture_default_str();
  cmd->add_option("--ready-file", a.ready_file, "Written once the drives listen on the bus (for scripts)");
  cmd->callback([] {
    const int rc = run(a);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace pvg::cli
