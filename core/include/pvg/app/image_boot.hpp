// The board's model source for the app: "load the newest valid image from the slots".
// It runs the A/B slot boot (pvg/image/slots.hpp: commit record + full validation, the
// highest sequence wins), keeps the loaded model in its own static storage and
// configures the app's engine from it.
//
// Test and confirm: a newly installed image boots as a trial (BootResult::trial, the slot's
// attempt mark written before it loads); confirm() writes its confirm mark. Loading again
// before the confirm passes the trial over and gives the previous image: that is how the
// app reverts a refused or failing trial.
//
// It is also the update session's store (UpdateStore): where an upload over the bus writes.
//
// On failure BootResult::code says why, for the log and the host:
//   0x8000 | slot 0 state << 4 | slot 1 state   no slot holds a valid committed image
//                                               (image::SlotState values; per-slot detail
//                                               in last_boot())
//   0x4000 | core Status                        the image loaded but the engine refused it
#pragma once

#include <cstdint>
#include <type_traits>

#include "pvg/app/boot.hpp"
#include "pvg/app/update_session.hpp"
#include "pvg/guide/engine.hpp"
#include "pvg/image/slots.hpp"

namespace pvg::app {

template <typename S, typename L = DefaultLimits>
class ImageBoot final : public ModelSource<GuideEngine<S, L>>, public UpdateStore {
 public:
  ImageBoot(hal::Flash& flash, image::SlotLayout layout) noexcept : slots_(flash, layout) {}

  BootResult load(GuideEngine<S, L>& engine) noexcept override {
    last_ = slots_.boot(model_);
    if (!last_.ok()) {
      const auto s0 = static_cast<unsigned>(last_.slots[0].state);
      const auto s1 = static_cast<unsigned>(last_.slots[1].state);
      return {false, static_cast<std::uint16_t>(0x8000u | (s0 << 4u) | s1), "no valid committed image in either slot"};
    }
    const Status s = model_.configure(engine);
    if (s != Status::ok) {
      BootResult refused{false, static_cast<std::uint16_t>(0x4000u | static_cast<std::uint16_t>(s)), to_string(s)};
      refused.trial = slots_.running_trial();
      return refused;
    }
    BootResult ok{true, 0, ""};
    ok.trial = slots_.running_trial();
    for (int j = 0; j < model_.joint_limits.dof && j < config::kMaxDof; ++j) {
      ok.joint_limits.joints[static_cast<std::size_t>(j)] = model_.joint_limits.joints[static_cast<std::size_t>(j)];
    }
    ok.joint_limits.dof = model_.joint_limits.dof < config::kMaxDof ? model_.joint_limits.dof : config::kMaxDof;
    for (int j = 0; j < model_.drives.dof && j < config::kMaxDof; ++j) {
      ok.drives.drives[static_cast<std::size_t>(j)] = model_.drives.drives[static_cast<std::size_t>(j)];
    }
    ok.drives.dof = model_.drives.dof < config::kMaxDof ? model_.drives.dof : config::kMaxDof;
    ok.loss_window_cycles = model_.params.loss_window_cycles;
    ok.loss_window_missing = model_.params.loss_window_missing;
    return ok;
  }

  bool confirm() noexcept override { return slots_.confirm().ok(); }

  std::uint16_t guide_id(int n) const noexcept override { return model_.guides[static_cast<std::size_t>(n)].id; }

  // Hot swap (guide_swap.hpp): same robot and parameters byte for byte, then the slot's
  // attempt mark; then `next` is the loaded model (an 11 KB copy at the default limits).
  SwapCheck adopt(const image::ImageModel<DefaultLimits>& next, int slot) noexcept override {
    if constexpr (!std::is_same_v<L, DefaultLimits>) {
      (void)next;
      (void)slot;
      return SwapCheck::not_supported;
    } else {
      if (slots_.running_trial()) return SwapCheck::on_trial;
      if (!slots_.same_robot(slot, model_.header, next.header)) return SwapCheck::robot_differs;
      if (!slots_.adopt_trial(slot).ok()) return SwapCheck::mark_failed;
      model_ = next;
      return SwapCheck::ok;
    }
  }

  // The update session's view of the slots (update_session.hpp).
  image::UpdateResult update_area(std::uint32_t total_size, image::UpdateArea& out) noexcept override {
    return slots_.update_area(total_size, out);
  }
  image::UpdateResult seal_update(const image::UpdateArea& area, std::uint32_t total_size,
                                  std::array<std::uint8_t, image::kCommitRecordBytes>& record, std::uint32_t& sequence,
                                  image::ImageModel<DefaultLimits>& scratch) noexcept override {
    if constexpr (std::is_same_v<L, DefaultLimits>) {
      return slots_.seal_update(area, total_size, record, sequence, &scratch);
    } else {  // the session's scratch model is DefaultLimits': validate without it
      (void)scratch;
      return slots_.seal_update(area, total_size, record, sequence);
    }
  }
  std::uint32_t running_sequence() const noexcept override {
    return slots_.running_slot() >= 0 ? slots_.running_sequence() : 0;
  }

  const image::BootResult& last_boot() const noexcept { return last_; }
  const image::ImageModel<L>& model() const noexcept { return model_; }
  image::ImageSlots<L>& slots() noexcept { return slots_; }

 private:
  image::ImageSlots<L> slots_;
  image::ImageModel<L> model_{};
  image::BootResult last_{};
};

// Compiled once, in core/src/instances.
extern template class ImageBoot<float, DefaultLimits>;
extern template class ImageBoot<fixed::Scalar, DefaultLimits>;

}  // namespace pvg::app
