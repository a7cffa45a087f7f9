// What the app needs to know about the board and the drives, beyond the image: the
// joints' drives and limits, the bus, the fault-reaction timings and what to write
// into each drive at start. check_app_config() refuses a configuration that cannot be
// run safely, naming the reason.
#pragma once

#include <array>
#include <cstdint>

#include "pvg/can/busload.hpp"
#include "pvg/app/escape_watch.hpp"
#include "pvg/app/loss_window.hpp"
#include "pvg/can/cia402.hpp"
#include "pvg/math/scalar.hpp"
#include "pvg/safety/joint_envelope.hpp"

namespace pvg::app {

// How a drive's position and velocity counts become joint angles.
enum class EncoderUnits : std::uint8_t {
  counts,  // the app converts: counts_per_rev [counts per motor revolution] × gear ratio
  si,      // the drive converts (standard profile: 0x608F position encoder resolution =
           // counts_per_rev per motor revolution, 0x6091 gear ratio = gear_num : gear_den
           // motor : shaft revolutions, written at set-up) and reports counts_per_rev per
           // revolution of the joint
};

template <typename S>
struct JointDrive {
  // |τ| is never commanded above this [N m]; 0: the model's joint effort limit (the image's
  // URDF <limit effort>), anything else overrides it.
  S torque_limit_nm{S(0)};
  std::int32_t counts_per_rev = 1 << 20;   // encoder resolution of 0x6064 / 0x606C [counts/rev]
  std::int32_t gear_num = 1;               // motor revolutions per …
  std::int32_t gear_den = 1;               // … this many joint revolutions
  EncoderUnits units = EncoderUnits::counts;
  // Standard profile only: map the pvg E2E header in front of this drive's PDOs, and the
  // drive expected on this node (0x1018; not checked when check_identity is false).
  bool e2e = false;
  bool check_identity = false;
  std::uint32_t vendor_id = 0;
  std::uint32_t product_code = 0;
};

// A trial image (test and confirm, image_boot.hpp) is confirmed after this many control
// cycles in `running` with every drive's feedback in time: 1 s at 1 kHz.
inline constexpr std::uint32_t kTrialConfirmCycles = 1000;

template <typename S, int MaxDof>
struct AppConfig {
  int drives = 7;  // must equal the image's chain DOF; joint j is CANopen node j + 1
  std::array<JointDrive<S>, MaxDof> joints{};
  can::BusProfile profile = can::BusProfile::fd;
  can::CyclicProfile cyclic = can::CyclicProfile::pvg_e2e;  // what the cyclic frames carry
  // Standard profile on fd: every drive's RPDO on one shared frame (dummy mapping, which
  // the drives must support); false: one RPDO per drive.
  bool shared_command = true;
  can::BitRates rates{};
  std::uint32_t telemetry_hz = 50;  // status, force and guide frames
  // Teaching on the robot (`pvg record`, `pvg teach`): the tool position and velocity
  // frames at this rate [Hz] (0: not sent; 100 gives the bundled demonstrations' rate),
  // and the escape event (escape_watch.hpp; hold_ms 0: not reported). Both are off by
  // default, so an arm that is not taught has the bus schedule it always had; `pvg app`
  // turns them on.
  std::uint32_t tool_telemetry_hz = 0;
  EscapeConfig<S> escape{};

  // A cycle is processed as soon as every drive's feedback is in, or at this deadline
  // after SYNC with what is there.
  std::uint32_t feedback_deadline_permille = 800;  // of the SYNC period

  // Missing feedback: hold the last command for `hold_cycles` cycles, then ramp the guide
  // force down so that it is zero no later than `ramp_done_us` after the first missed
  // deadline, and latch a fault no later than `latch_us` after it.
  int hold_cycles = 3;
  std::uint32_t ramp_done_us = 10'000;
  std::uint32_t latch_us = 20'000;
  // Intermittent loss: more than N missing in any M running cycles latches
  // feedback_intermittent (loss_window.hpp; the default is derived from latch_us).
  LossWindowConfig loss_window{};

  // Frames that only a second sender can have sent (a drive's feedback twice with
  // different values in one cycle; a frame on an identifier only the app sends): latch
  // duplicate_feedback / foreign_sender, or only count them. Either way such a frame is
  // never acted on, and a contested cycle is not ticked.
  enum class ForeignFrames : std::uint8_t { latch, count };
  ForeignFrames foreign_frames = ForeignFrames::latch;

  // Written into every drive at start (SDO).
  can::cia402::LostCommReaction lost_comm_reaction = can::cia402::LostCommReaction::quick_stop;  // 0x6007
  std::uint16_t drive_heartbeat_ms = 100;       // 0x1017
  std::uint16_t drive_command_timeout_ms = 10;  // 0x1400:05: the drive's own deadline on commands
  // Consumer side, in the app.
  std::uint16_t heartbeat_timeout_ms = 300;
  std::uint32_t sdo_timeout_us = 20'000;        // per request; then one retry
  std::uint32_t boot_timeout_us = 2'000'000;    // reset communication → every boot-up message
  std::uint32_t enable_timeout_us = 200'000;    // NMT start → every drive Operation Enabled
  bool enable_on_boot = true;                   // false: stop in `disabled` until the host enables

  // Cycles a trial image must run healthily before the app confirms it (≥ 1).
  std::uint32_t trial_confirm_cycles = kTrialConfirmCycles;
  // Hot swap (guide_swap.hpp): a committed update whose robot and parameters equal the
  // running image's replaces the guides between two ticks and runs as the trial, instead
  // of waiting for the next boot. Off: the update runs from the next boot only.
  bool hot_swap = false;

  // The joints' position and velocity envelope around the model's joint limits.
  JointEnvelopeConfig envelope{};

  // "Task complete": a guide's phase rising through this; re-armed below the second.
  S task_complete_phase{math::cst<S>(0.9)};
  S task_rearm_phase{math::cst<S>(0.8)};
};

// Counts of 0x6064 per joint revolution, or 0 when the encoder settings are not valid
// (not positive, not a whole number, beyond 2³¹).
template <typename S>
constexpr std::int32_t joint_counts_per_rev(const JointDrive<S>& d) noexcept {
  if (d.counts_per_rev <= 0 || d.gear_num <= 0 || d.gear_den <= 0) return 0;
  if (d.units == EncoderUnits::si) return d.counts_per_rev;
  const std::int64_t scaled = std::int64_t{d.counts_per_rev} * d.gear_num;
  if (scaled % d.gear_den != 0 || scaled / d.gear_den > 0x7FFFFFFF) return 0;
  return static_cast<std::int32_t>(scaled / d.gear_den);
}

enum class ConfigCheck : std::uint8_t {
  ok = 0,
  drive_count,          // drives not 1..15, or not the chain's DOF
  torque_limit,         // a joint's torque limit not finite and > 0
  encoder,              // counts per revolution or gear ratio ≤ 0, or counts per joint revolution not whole
  bus_load,             // worst-case bus load above 70 % (see pvg busload)
  cycle_too_long,       // one cycle's frames do not fit the SYNC period
  bad_bus,              // bit rates zero, FD data rate below nominal
  deadline,             // the feedback deadline is earlier than the worst-case feedback time
  fault_timing,         // hold/ramp/latch not increasing, or the ramp longer than the latch
  telemetry_rate,       // telemetry rate zero or above the tick rate, or the tool rate above it
  tick_rate,            // the SYNC period is not a whole number of microseconds
  e2e_mixed,            // a shared command frame, but only some drives use the E2E header
  loss_window,          // the intermittent-loss window not 1 ≤ N < M ≤ 256 cycles
  escape,               // escape thresholds not 0 < weight < rearm_weight ≤ 1
};

constexpr const char* to_string(ConfigCheck c) noexcept {
  switch (c) {
    case ConfigCheck::ok: return "ok";
    case ConfigCheck::drive_count: return "drive count must be 1..15 and equal the chain's joints";
    case ConfigCheck::torque_limit:
      return "a joint torque limit is not a positive finite number (none configured and none in the model)";
    case ConfigCheck::encoder: return "a joint encoder resolution is not positive";
    case ConfigCheck::bus_load: return "worst-case bus load above 70 %";
    case ConfigCheck::cycle_too_long: return "one cycle's frames do not fit the SYNC period";
    case ConfigCheck::bad_bus: return "bus bit rates invalid";
    case ConfigCheck::deadline: return "feedback deadline shorter than the worst-case feedback time";
    case ConfigCheck::fault_timing: return "hold, ramp and latch times inconsistent";
    case ConfigCheck::telemetry_rate: return "telemetry rate zero or above the tick rate, or tool telemetry above it";
    case ConfigCheck::tick_rate: return "tick period is not a whole number of microseconds";
    case ConfigCheck::e2e_mixed: return "a shared command frame needs the E2E header on every drive or on none";
    case ConfigCheck::loss_window: return "intermittent-loss window must have 1 <= N < M <= 256 cycles";
    case ConfigCheck::escape: return "escape event needs 0 < weight < rearm weight <= 1";
  }
  return "?";
}

template <typename S, int MaxDof>
constexpr can::BusLoadConfig bus_load_config(const AppConfig<S, MaxDof>& c, std::uint32_t tick_rate_hz,
                                             int guides) noexcept {
  can::BusLoadConfig b;
  b.drives = c.drives;
  b.rate_hz = tick_rate_hz;
  b.profile = c.profile;
  b.cyclic = c.cyclic;
  b.shared_command = c.shared_command;
  for (int j = 0; j < c.drives && j < MaxDof; ++j) b.e2e = b.e2e || c.joints[static_cast<std::size_t>(j)].e2e;
  b.rates = c.rates;
  b.telemetry_hz = c.telemetry_hz;
  b.tool_telemetry_hz = c.tool_telemetry_hz;
  b.guides = guides;
  b.heartbeat_ms = c.drive_heartbeat_ms == 0 ? 1000 : c.drive_heartbeat_ms;
  return b;
}

template <typename S, int MaxDof>
ConfigCheck check_app_config(const AppConfig<S, MaxDof>& c, int chain_dof, std::uint32_t tick_rate_hz,
                             int guides) noexcept {
  if (c.drives < 1 || c.drives > can::kMaxDrives || c.drives > MaxDof || c.drives != chain_dof) {
    return ConfigCheck::drive_count;
  }
  for (int j = 0; j < c.drives; ++j) {
    const JointDrive<S>& d = c.joints[static_cast<std::size_t>(j)];
    if (!math::is_finite(d.torque_limit_nm) || !(S(0) < d.torque_limit_nm)) return ConfigCheck::torque_limit;
    if (joint_counts_per_rev(d) <= 0) return ConfigCheck::encoder;
    if (c.cyclic == can::CyclicProfile::standard && c.shared_command && c.profile == can::BusProfile::fd &&
        d.e2e != c.joints[0].e2e) {
      return ConfigCheck::e2e_mixed;
    }
  }
  if (tick_rate_hz == 0 || 1'000'000u % tick_rate_hz != 0) return ConfigCheck::tick_rate;
  if (c.telemetry_hz == 0 || c.telemetry_hz > tick_rate_hz || c.tool_telemetry_hz > tick_rate_hz) {
    return ConfigCheck::telemetry_rate;
  }
  if (!is_valid(c.escape)) return ConfigCheck::escape;
  const can::BusLoad load = can::compute_bus_load(bus_load_config(c, tick_rate_hz, guides));
  switch (can::check_bus_load(load)) {
    case can::BusLoadCheck::ok: break;
    case can::BusLoadCheck::bad_configuration: return ConfigCheck::bad_bus;
    case can::BusLoadCheck::over_limit: return ConfigCheck::bus_load;
    case can::BusLoadCheck::cycle_too_long: return ConfigCheck::cycle_too_long;
  }
  const std::uint64_t period_ns = 1'000'000'000ull / tick_rate_hz;
  if (c.feedback_deadline_permille >= 1000 || period_ns * c.feedback_deadline_permille / 1000 < load.feedback_ns) {
    return ConfigCheck::deadline;
  }
  const std::uint64_t period_us = 1'000'000ull / tick_rate_hz;
  if (c.hold_cycles < 0 || std::uint64_t(c.hold_cycles) * period_us >= c.ramp_done_us || c.ramp_done_us > c.latch_us) {
    return ConfigCheck::fault_timing;
  }
  const bool derived = c.loss_window.window_cycles == 0 && c.loss_window.max_missing == 0;
  if (!derived && !is_valid(c.loss_window)) return ConfigCheck::loss_window;
  return ConfigCheck::ok;
}

// What the app derives from the image's tick rate at boot (a configuration that passed
// check_app_config).
struct CycleTiming {
  std::uint32_t period_us = 1000;    // SYNC period
  std::uint32_t deadline_us = 800;   // feedback deadline after SYNC
  std::uint32_t telemetry_every = 0; // cycles between telemetry frames
  std::uint32_t tool_every = 0;      // cycles between tool frames (0: none)
  std::uint32_t escape_cycles = 0;   // ticks every weight must stay low (0: no escape events)
};

template <typename S, int MaxDof>
constexpr CycleTiming cycle_timing(const AppConfig<S, MaxDof>& c, std::uint32_t tick_rate_hz) noexcept {
  CycleTiming t;
  t.period_us = 1'000'000u / tick_rate_hz;
  t.deadline_us = static_cast<std::uint32_t>(std::uint64_t{t.period_us} * c.feedback_deadline_permille / 1000u);
  t.telemetry_every = tick_rate_hz / c.telemetry_hz;
  t.tool_every = c.tool_telemetry_hz == 0 ? 0 : tick_rate_hz / c.tool_telemetry_hz;
  // At least one tick when on (a hold shorter than the period is one tick).
  const std::uint64_t escape_cycles = (std::uint64_t{c.escape.hold_ms} * tick_rate_hz + 999u) / 1000u;
  t.escape_cycles = static_cast<std::uint32_t>(escape_cycles > 0xFFFFFFFFu ? 0xFFFFFFFFu : escape_cycles);
  return t;
}

}  // namespace pvg::app
