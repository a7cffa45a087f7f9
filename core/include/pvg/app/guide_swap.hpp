// Hot swap: the guide set of an image an update just committed replaces the running one
// between two ticks, without a reboot (ControllerApp, AppConfig::hot_swap).
//
// When: in the first poll after the commit that runs no control cycle (the update's idle
// time), so the ticks before and after are the normal ones: nothing is missed. How:
//   - only the guides change. The new image's chain and params sections (robot, joint
//     limits, drives, controller parameters) must be byte-identical to the running image's;
//     otherwise it is refused (robot_differs) and runs from the next boot, as a trial.
//   - a guide whose id is in both sets keeps its cart's phase; a new guide's cart starts at
//     the phase whose rail point is nearest the hand (GuideEngine::swap_guides).
//   - the torque command is not reset: the engine's torque-step limit carries on from the
//     last tick's torque, so the torque moves by at most torque_step_cap_nm per tick.
//   - no allocation: the guides are written in place in the engine, from the update
//     session's model of the committed image.
// Trial and confirm: the swapped-in image is the running trial, exactly as if it had been
// booted. Its slot's attempt mark is written before the guides change (ImageSlots::
// adopt_trial); after `trial_confirm_cycles` healthy cycles the app confirms it. A fault the
// app latches before that reverts it the way a booted trial reverts: torque off, the drives
// reset and the app boots again, which passes the started, unconfirmed trial over and runs
// the previous image. A reset or power cut before the confirm does the same at the next boot.
// A refused swap changes nothing running; the commit record stays, so the next boot
// trial-boots the new image (the behaviour without hot swap).
#pragma once

#include <cstdint>
#include <type_traits>

#include "pvg/guide/engine.hpp"
#include "pvg/image/model.hpp"

namespace pvg::app {

// The result of a swap attempt (ControllerApp::last_swap()).
enum class SwapCheck : std::uint8_t {
  ok = 0,
  fault_hold,       // a fault is latched, or feedback is missing (hold or ramp): not while holding
  not_ready,        // the app is not running or disabled (booting, setting drives up, enabling)
  not_supported,    // the model source has no A/B slots, or the app's Limits are not the session's
  on_trial,         // the running image is itself an unconfirmed trial
  robot_differs,    // the chain or params sections differ: that image needs a boot
  mark_failed,      // the slot's attempt mark did not write (or the slot is not a fresh trial)
  guide_refused,    // the engine refused a guide of the new set: latched, the trial reverts
};

constexpr const char* to_string(SwapCheck c) noexcept {
  switch (c) {
    case SwapCheck::ok: return "ok";
    case SwapCheck::fault_hold: return "refused: fault or feedback hold";
    case SwapCheck::not_ready: return "refused: the app is not running or disabled";
    case SwapCheck::not_supported: return "refused: no hot swap with this model source or these limits";
    case SwapCheck::on_trial: return "refused: the running image is an unconfirmed trial";
    case SwapCheck::robot_differs: return "refused: robot or parameters differ (runs from the next boot)";
    case SwapCheck::mark_failed: return "refused: the slot's attempt mark did not write";
    case SwapCheck::guide_refused: return "failed: the engine refused a guide (trial reverts)";
  }
  return "unknown swap result";
}

// Guide n of `image` in the engine's scalar, converted as ImageModel::configure converts it.
template <typename S, typename L>
Status load_swap_guide(const image::ImageModel<L>& image, int n, typename GuideEngine<S, L>::Model& out) noexcept {
  const auto& g = image.guides[static_cast<std::size_t>(n)].gmr;
  if constexpr (std::is_same_v<S, float>) {
    out = g;
    return Status::ok;
  } else if constexpr (std::is_same_v<S, fixed::Scalar>) {
    const ControllerParams<double> pd = convert_params<double>(image.params);
    const fixed::LoadError e = fixed::to_fixed_model(convert_model<double>(g), pd.cov_floor_m2, out);
    if (e == fixed::LoadError::ok) return Status::ok;
    return e == fixed::LoadError::non_finite ? Status::non_finite_value : Status::invalid_parameter;
  } else {
    out = convert_model<S>(g);
    return Status::ok;
  }
}

}  // namespace pvg::app
