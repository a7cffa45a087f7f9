// The paper's setup in one process, in lockstep, kept running across episodes: the
// firmware app (float core) boots once from a flash image in the A/B slots of a simulated
// NOR flash, on the simulated CAN bus with seven simulated CiA 402 drives, the MuJoCo arm
// and the simulated person. `run_episode` (sim_session.hpp) is one episode of a fresh
// session; `pvg experiment paper`'s VI-C runs many in one, and teaches a new guide into the
// running app the way `pvg teach` does on a bus: the app's tool telemetry is recorded,
// trained, packed, uploaded over the host link into the inactive slot and hot swapped in.
//
// Between two episodes, as `pvg sim --can` does it over a bus: the host link disables the
// drives (brakes close), the arm is put back at the ready pose, the drives are enabled
// again (which puts the guides' carts at their starts) and the episode's mode is set.
// Everything advances by simulated time only: the same inputs give the same bytes.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "pvg/app/counters.hpp"
#include "pvg/guide/mode.hpp"
#include "pvg/hal/can.hpp"
#include "pvg/host/sim_session.hpp"

namespace pvg::host {

struct LockstepOptions {
  bool update = false;  // attach an update session (host link 0x6A0/0x6A1) with hot swap on
  std::uint32_t trial_confirm_cycles = 1000;  // AppConfig::trial_confirm_cycles of a swapped-in image
};

// What an upload into the running app did.
struct SwapReport {
  std::size_t bytes = 0;
  double upload_s = 0;           // begin sent to the app's commit (record written) [s, simulated]
  double to_swap_s = 0;          // begin sent to the new guides running [s, simulated]
  int guides = 0;                // running after the swap
  std::uint32_t overruns = 0;    // control cycles late or skipped during the upload and swap
  std::uint32_t feedback_missing = 0;  // cycles with a drive's feedback missing, likewise
  std::uint32_t cycles = 0;      // control cycles during the upload and swap
};

class LockstepSession {
 public:
  // Loads the world and installs the image; the app boots at the first episode. Throws
  // std::runtime_error naming the problem (URDF, MuJoCo, an image that does not install).
  LockstepSession(const SimConfig& config, const LockstepOptions& options = {});
  ~LockstepSession();
  LockstepSession(const LockstepSession&) = delete;
  LockstepSession& operator=(const LockstepSession&) = delete;

  // Called with every frame that passes the bus, and when it ended [ns, simulated]. Set it
  // before the first episode to see the boot.
  void on_frame(std::function<void(const hal::CanFrame&, std::uint64_t end_ns)> listener);

  // One episode in `mode` (none: the configuration's). The first boots the app and brings
  // the drives up; the later ones reset the arm as above. EpisodeResult::sim_time_s and
  // wall_time_s count this episode (the first: the boot included). Throws
  // std::runtime_error if the app does not boot or follow the host link.
  EpisodeResult run_episode(const EpisodeSpec& episode, const EpisodeLogs& logs = {},
                            std::optional<GuideMode> mode = std::nullopt);

  // Uploads `image` into the running app (LockstepOptions::update) and steps until it is
  // hot swapped in. Throws std::runtime_error with the app's reason if it is refused, or if
  // no swap follows within timeout_s.
  SwapReport upload_and_swap(std::span<const std::uint8_t> image, double timeout_s = 10.0);

  // The simulated person of the next episodes.
  void set_person(const PersonParams& person);

  double now_s() const;
  std::uint32_t counter(app::Counter c) const;  // the app's

 private:
  struct World;
  std::unique_ptr<World> w_;
};

}  // namespace pvg::host
