// The seam between the app and whatever gives it its model. At boot the app asks a
// ModelSource to configure its GuideEngine (controller parameters, chain, guides);
// on a board that is "load the newest valid image from the flash slots" (ImageBoot), in
// tests it can be a model built directly. The source reports success or a numbered
// reason that the app logs and keeps (the numbering is the source's own), and the joints'
// limits that come with the model.
#pragma once

#include <cstdint>

#include "pvg/app/guide_swap.hpp"
#include "pvg/limits.hpp"
#include "pvg/robot/drive_spec.hpp"
#include "pvg/robot/joint_limits.hpp"

namespace pvg::app {

struct BootResult {
  bool ok = false;
  std::uint16_t code = 0;       // the source's own status value (0 when ok)
  const char* reason = "";      // static text naming the problem
  // The joints' limits the model comes with (an image carries them; dof 0: none, the
  // app then keeps its configuration's torque limits and runs no position/velocity envelope).
  JointLimits<config::kMaxDof> joint_limits{};
  // The joints' drives the image names (identity, E2E, encoder; dof 0: none).
  DriveSpecs<config::kMaxDof> drives{};
  // The image's intermittent-loss window (M cycles, N missing; 0 and 0: the board's).
  std::uint8_t loss_window_cycles = 0;
  std::uint8_t loss_window_missing = 0;
  // The model is on trial (test and confirm, image_boot.hpp): the app confirms it once it
  // ran healthily, and on any refusal or fault before that loads again, which gives the
  // previous model.
  bool trial = false;
};

// A HAL-style interface (docs/architecture.md, "Hardware interfaces"); the app holds the
// board's one source by reference and never deletes it.
template <typename Engine>
class ModelSource {
 public:
  virtual BootResult load(Engine& engine) noexcept = 0;
  // Makes the model of a trial load() permanent; false when that failed (it stays on
  // trial). A source that never gives a trial (a model built directly) keeps this default.
  virtual bool confirm() noexcept { return true; }
  // The id of the loaded model's guide n (an image's guide id); a source without ids keeps
  // this default, the index. A hot swap matches carts by it (guide_swap.hpp).
  virtual std::uint16_t guide_id(int n) const noexcept { return static_cast<std::uint16_t>(n); }
  // Hot swap (guide_swap.hpp): take `next`, the image an update just committed into `slot`,
  // as the loaded model and the running trial without a boot, when only its guides differ
  // from the loaded model's. ok, or why not; on ok guide_id() gives next's ids. A source
  // without slots keeps this default.
  virtual SwapCheck adopt(const image::ImageIndex<DefaultLimits>& next, int slot) noexcept {
    (void)next;
    (void)slot;
    return SwapCheck::not_supported;
  }
  // Hot swap: guide n of `next` (committed into `slot`) in the engine's own form, read
  // back from there (image::load_engine_guide); Status::model_unreadable when it does not
  // read, or the engine's refusal. A source without slots keeps this default.
  virtual Status load_guide(const image::ImageIndex<DefaultLimits>& next, int slot, int n,
                            typename Engine::Model& out) noexcept {
    (void)next, (void)slot, (void)n, (void)out;
    return Status::model_unreadable;
  }

 protected:
  ModelSource() = default;
  ModelSource(const ModelSource&) = default;
  ModelSource& operator=(const ModelSource&) = default;
  ~ModelSource() = default;
};

}  // namespace pvg::app
