// One episode of the paper's experiment, on the host target, in lockstep: the firmware
// app (float core, booted from a flash image in A/B slots of a simulated NOR flash)
// talks over the simulated CAN bus (HAL CAN interface) to seven simulated CiA 402
// drives, which drive the MuJoCo arm in front of the cupboard while the simulated person
// pushes it by the wrist. Everything advances by simulated time only, so the same
// inputs give the same bytes in every log. Each episode boots a fresh system: every
// episode starts from the ready pose with the guides' carts at their starts.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pvg/can/profile.hpp"
#include "pvg/guide/mode.hpp"
#include "pvg/keys/key_area.hpp"
#include "pvg/host/person.hpp"
#include "pvg/host/sim_world.hpp"

namespace pvg::host {

struct SimConfig {
  std::string urdf_path;                  // the arm (also what the image was packed from)
  std::vector<std::uint8_t> image;        // a packed flash image (`pvg pack`)
  std::optional<GuideMode> mode;          // sent over the host link; default: the image's
  std::uint64_t step_ns = 10'000;         // lockstep granularity of bus, drives and app [ns]
  can::CyclicProfile cyclic = can::CyclicProfile::standard;  // the drives' PDOs (`--profile`)
  // Standard profile: the EDS every simulated drive follows (objects, access, identity;
  // `pvg sim --eds`, default the bundled FD drive); empty: the built-in catalog. The rated
  // torques stay the URDF efforts.
  std::string drive_eds;
  WorldSpec world{};                      // urdf_path is filled from above
  PersonParams person{};
  std::vector<PersonTask> tasks = cupboard_person_tasks();
  double settle_s = 0.2;                  // running, before the person starts
  double boot_timeout_s = 1.0;
  // The board's key area (`pvg sim --keys`, pvg provision): the app boots the image under
  // it, so an unsigned, foreign-signed or badly signed image is refused; none: no keys.
  std::optional<keys::TrustedKeys> board_keys;
  // Teaching (app/config.hpp): the app's tool telemetry [Hz] and escape events [ms]; 0: off,
  // so the lockstep logs stay as they were unless asked.
  std::uint32_t tool_telemetry_hz = 0;
  std::uint32_t escape_hold_ms = 0;
};

struct EpisodeResult {
  std::string task;              // the goal task's name
  std::string behaviour;
  std::uint64_t seed = 0;
  bool completed = false;        // reached the goal within the timeout
  double execution_time_s = 0;   // motion start to arrival (the timeout if not completed)
  double mean_error_m = 0;       // tool distance from the person's own intended path, mean over the motion
  double mean_taught_error_m = 0;  // tool distance from the taught mean (the goal task's guide), likewise
  double max_error_m = 0;
  bool collided = false;         // arm or object touched the cupboard (placing excepted)
  int collision_cycles = 0;
  std::string first_contact;     // "arm_geom/cupboard_geom" of the first collision
  double final_goal_distance_m = 0;  // tool from the goal at the end
  double max_guide_distance_m = 0;  // worst distance of the tool from the nearest guide mean
  double final_guide_distance_m = 0;
  double max_guide_force_n = 0;  // |F_res|
  double mean_guide_force_n = 0;
  double max_hand_force_n = 0;
  std::vector<double> final_phase, final_weight, max_weight;
  // Per guide: when its weight first rose above 0.9 after the motion started, as a
  // fraction of the person's planned duration (−1: never).
  std::vector<double> dominant_from;
  double motion_start_s = 0;     // since the person took the tool (the CSV's t_s)
  double arrival_s = -1;         // likewise; −1 if it never arrived
  std::uint32_t cycles = 0;      // control cycles during the episode
  std::uint32_t task_complete_events = 0;
  std::uint64_t can_frames = 0;
  double sim_time_s = 0;         // simulated, boot included
  double wall_time_s = 0;
  std::string app_state;         // at the end ("running" unless something failed)
};

// Where an episode's logs go (either may be null). Rows are appended.
struct EpisodeLogs {
  std::string* csv = nullptr;         // one row per control cycle; header if empty
  std::string* candump = nullptr;     // every CAN frame, candump -L form
  std::uint64_t time_offset_us = 0;   // added to the candump timestamps
  int episode_index = 0;              // the CSV's first column
};

// Runs one episode; throws std::runtime_error naming the problem (bad URDF, image the
// app will not boot, a fault of the app during the episode is reported in app_state).
EpisodeResult run_episode(const SimConfig& config, const EpisodeSpec& episode, const EpisodeLogs& logs = {});

// "hard" | "soft" | "zero" (nullopt for anything else).
std::optional<GuideMode> parse_mode(const std::string& text);

}  // namespace pvg::host
