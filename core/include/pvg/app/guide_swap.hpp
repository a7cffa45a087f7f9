// Hot swap: the guide set of an image an update just committed replaces the running one
// between two ticks, without a reboot (ControllerApp, AppConfig::hot_swap).
//
// When: after the commit, in the app's idle polls (those that run no control cycle), in
// two parts so that no poll runs longer than a bounded step, however many guides are new:
//   1. the search (SwapSearch below): for each new guide, its model loaded, then its
//      nearest-phase search (GuideEngine::PhaseSearch, 23 rail evaluations) at most
//      kSwapEvaluationsPerPoll rail evaluations a poll, against the hand as measured when
//      the search started. The running guides go on ticking meanwhile.
//   2. the install, in the next idle poll after the last search step: the checks below,
//      the attempt mark, and the new set written in place (GuideEngine::install_guides,
//      no search left in it), between two ticks as before.
// Kept carts take their phase at the install, so the ticks that passed during the search
// moved them as usual and nothing needs advancing. A new cart starts at the phase nearest
// the hand where it was when the search started: the search takes a few ms (8 new
// guides: 33 steps, one per idle poll, docs/can-protocol.md "Hot swap"), during which a
// hand at 1 m/s moves a few mm, less than the search's own 1/64 resolution along a rail;
// searching against the hand at install time instead would need the whole search in the
// install poll, which is what this avoids. A new upload that begins during the search
// cancels it (superseded): its model is the session's and about to be replaced. How:
//   - only the guides change. The new image's chain and params sections (robot, joint
//     limits, drives, controller parameters) must be byte-identical to the running image's;
//     otherwise it is refused (robot_differs) and runs from the next boot, as a trial.
//   - a guide whose id is in both sets keeps its cart's phase; a new guide's cart starts at
//     the phase whose rail point is nearest the hand (GuideEngine::swap_guides).
//   - the torque command is not reset: the engine's torque-step limit carries on from the
//     last tick's torque, so the torque moves by at most torque_step_cap_nm per tick.
//   - no allocation: the guides are written in place in the engine, each read back from
//     the committed image's slot (ModelSource::load_guide, the update session's index of
//     it saying where): a fixed-point engine takes the image's fixed-point form where it
//     has one, else each guide goes through one guide's float scratch model on the stack.
// Trial and confirm: the swapped-in image is the running trial, exactly as if it had been
// booted. Its slot's attempt mark is written before the guides change (ImageSlots::
// adopt_trial); after `trial_confirm_cycles` healthy cycles the app confirms it. A fault the
// app latches before that reverts it the way a booted trial reverts: torque off, the drives
// reset and the app boots again, which passes the started, unconfirmed trial over and runs
// the previous image. A reset or power cut before the confirm does the same at the next boot.
// A refused swap changes nothing running; the commit record stays, so the next boot
// trial-boots the new image (the behaviour without hot swap).
#pragma once

#include <array>
#include <cstdint>
#include <type_traits>

#include "pvg/guide/engine.hpp"
#include "pvg/image/index.hpp"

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
  superseded,       // a new upload began during the phase search: nothing changed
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
    case SwapCheck::superseded: return "cancelled: a new upload began during the phase search";
  }
  return "unknown swap result";
}

// Rail evaluations of a new guide's nearest-phase search per idle poll (≈ 2 500
// instructions each on the M4F: docs/can-protocol.md, "Hot swap").
inline constexpr int kSwapEvaluationsPerPoll = 8;

// Part 1 of a swap: the new guides' nearest-phase searches, one bounded step per idle poll.
// State: one guide model in the engine's scalar, the hand, the phases found.
template <typename S, typename L>
class SwapSearch {
 public:
  using Engine = GuideEngine<S, L>;
  static constexpr int kMaxGuides = Engine::kMaxGuides;

  // The searches for the guides of `next` whose from[n] is −1 (new), against the hand at
  // q_rad. `next` must stay put until done() (the update session's committed index).
  void start(const image::ImageIndex<L>& next, const std::array<int, kMaxGuides>& from,
             const typename Engine::JointVector& q_rad) noexcept {
    next_ = &next;
    from_ = from;
    q_rad_ = q_rad;
    hand_known_ = false;
    guide_ = 0;
    loaded_ = false;
    steps_ = 0;
    active_ = true;
  }
  void cancel() noexcept { active_ = false; }
  bool active() const noexcept { return active_; }

  // One step: the hand's forward kinematics, or one guide's model loaded (load_guide(n,
  // model): guide n of `next` in the engine's form, or why not), or at most
  // kSwapEvaluationsPerPoll rail evaluations. True once every new guide has its phase
  // (then active() stays true until the caller installs and cancels).
  template <typename LoadGuide>
  bool step(const Engine& engine, LoadGuide&& load_guide) noexcept {
    ++steps_;
    if (!hand_known_) {
      hand_ = engine.hand_at(q_rad_);
      hand_known_ = true;
      return skip_kept();
    }
    if (skip_kept()) return true;
    const auto n = static_cast<std::size_t>(guide_);
    if (!loaded_) {
      // A guide that does not load keeps phase 0: the install refuses it (guide_refused).
      if (load_guide(guide_, model_) != Status::ok) {
        phase_[n] = typename Engine::Phase{};
        ++guide_;
        return skip_kept();
      }
      search_ = {};
      loaded_ = true;
      return false;
    }
    if (engine.search_phase(search_, model_, hand_, kSwapEvaluationsPerPoll)) {
      phase_[n] = search_.phase();
      loaded_ = false;
      ++guide_;
    }
    return skip_kept();
  }

  const std::array<typename Engine::Phase, kMaxGuides>& phases() const noexcept { return phase_; }
  std::uint32_t steps() const noexcept { return steps_; }

 private:
  // Moves past guides that keep a cart; true when no guide is left to search.
  bool skip_kept() noexcept {
    while (guide_ < next_->guide_count && from_[static_cast<std::size_t>(guide_)] >= 0) ++guide_;
    return guide_ >= next_->guide_count;
  }

  const image::ImageIndex<L>* next_ = nullptr;
  std::array<int, kMaxGuides> from_{};
  typename Engine::JointVector q_rad_{};
  typename Engine::Arm hand_{};
  typename Engine::Model model_{};
  typename Engine::PhaseSearch search_{};
  std::array<typename Engine::Phase, kMaxGuides> phase_{};
  int guide_ = 0;
  std::uint32_t steps_ = 0;
  bool hand_known_ = false;
  bool loaded_ = false;
  bool active_ = false;
};

}  // namespace pvg::app
