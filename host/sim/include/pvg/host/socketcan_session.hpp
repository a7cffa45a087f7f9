// The paper's setup as separate processes on a SocketCAN interface (`pvg sim --can`):
// this process is the world — the MuJoCo arm, a simulated CiA 402 drive per joint
// (nodes 1..joints on one socket, host/drives SocketDrives), the simulated person, and
// a host-link client — while the firmware app is another process on the same bus
// (`pvg app --can`, or a real controller board on a real bus). Paced by the monotonic
// clock: the arm is stepped up to the clock's time whenever the process wakes (a frame,
// or every millisecond), so it runs in real time and is not deterministic.
//
// Each episode the host link disables the drives (brakes close), the arm is put back
// at the ready pose, and the drives are enabled again — which puts the guides' carts
// at the starts of their rails — and the mode is set; then the person does the
// episode. The metrics are the lockstep session's (EpisodeMonitor), observed every
// plant step, with the guides' phases, weights and force from the app's telemetry as
// last received (50 Hz by default: `pvg app --telemetry`).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "pvg/keys/key_area.hpp"

#include "pvg/host/sim_session.hpp"

namespace pvg::host {

struct SocketCanSessionConfig {
  std::string iface;                          // vcan0, can0, ...
  bool fd = true;                             // the bus profile: CAN FD or classic CAN
  can::CyclicProfile cyclic = can::CyclicProfile::standard;  // the drives' PDOs (the app's `--profile`)
  double command_timeout_s = 0.5;             // for each host-link ack (three tries)
  double state_timeout_s = 5.0;               // for the app to reach a state it was asked for
  std::function<bool()> stop_requested;       // checked every wake; a stop ends the run
  std::optional<keys::MacKey> mac_key;        // the board's MAC key: commands go authenticated
};

class SocketCanSession {
 public:
  // Loads the world, opens the interface; from here the drives answer on the bus. Throws
  // std::runtime_error naming the problem (URDF, image, interface).
  SocketCanSession(const SimConfig& config, const SocketCanSessionConfig& can);
  ~SocketCanSession();
  SocketCanSession(const SocketCanSession&) = delete;
  SocketCanSession& operator=(const SocketCanSession&) = delete;

  // Waits for the app's telemetry and for it to finish booting (running, disabled or
  // fault). Throws std::runtime_error if it does not within timeout_s.
  void wait_for_app(double timeout_s);

  // One episode; throws std::runtime_error if the app does not follow the host link.
  EpisodeResult run_episode(const EpisodeSpec& episode, const EpisodeLogs& logs = {});

  // Asks the app to disable the drives (brakes close) before this process goes away
  // and its drives fall silent; best effort.
  void disable_drives();

  // The drives' counters, the host link's, and how far the arm fell behind the clock.
  std::string summary() const;

 private:
  struct World;
  std::unique_ptr<World> w_;
};

}  // namespace pvg::host
