// The board's model source for the app: "load the newest valid image from the slots".
// It runs the A/B slot boot (pvg/image/slots.hpp: commit record + full validation, the
// highest sequence wins) into its model storage, an image::ImageIndex (everything but the
// Gaussians, which stay in the slot), and configures the app's engine from it, reading
// each guide's Gaussians back from the slot (image/index.hpp). So the engine's guides are
// the board's one copy of them. After that the running image is known by its header and
// guide ids (RunningImage, a few hundred bytes), and the storage is free: the update
// session's commit loads the uploaded image's index into it (model_storage()), and a hot
// swap reads that image's guides back from its slot (load_guide()).
//
// Test and confirm: a newly installed image boots as a trial (BootResult::trial, the slot's
// attempt mark written before it loads); confirm() writes its confirm mark. Loading again
// before the confirm passes the trial over and gives the previous image: that is how the
// app reverts a refused or failing trial.
//
// Trust (BoardTrust, docs/image-format.md "Signed images", "Anti-rollback"): with the
// board's key area every slot is judged under its keys (an unsigned, foreign-signed or
// badly signed image is an invalid slot, image::Reason 93..96), and with its security
// counter an image below the counter is one too (security_version_too_low). The counter
// is raised to the running image's security version only once that image is permanent:
// when its trial is confirmed (confirm mark first, then the raise, so a cut between them
// never strands a trial whose fallback the counter already refuses), and at any boot of a
// permanent image above the counter (finishing a raise a power cut interrupted, or the
// first image of a factory-fresh board).
//
// It is also the update session's store (UpdateStore): where an upload over the bus writes.
//
// On failure BootResult::code says why, for the log and the host:
//   0x8000 | slot 0 state << 4 | slot 1 state   no slot holds a valid committed image
//                                               (image::SlotState values; per-slot detail
//                                               in last_boot(), e.g. the image reason)
//   0x4000 | core Status                        the image loaded but the engine refused it
//   0x2000 | security::CounterStatus            the security counter could not be read
#pragma once

#include <array>
#include <cstdint>
#include <type_traits>

#include "pvg/app/boot.hpp"
#include "pvg/app/update_session.hpp"
#include "pvg/guide/engine.hpp"
#include "pvg/image/slots.hpp"
#include "pvg/keys/key_area.hpp"
#include "pvg/security/monotonic_counter.hpp"

namespace pvg::app {

// The board's trust anchors; either may be absent (null): no key area, no counter.
struct BoardTrust {
  const keys::TrustedKeys* keys = nullptr;       // read from the board's key area at start
  security::MonotonicCounter* counter = nullptr;  // mounted by every load()
};

// What the app needs of the running image once its engine is configured: the header
// (sequence, security version, the sections the hot swap compares) and the guides' ids.
template <int MaxGuides>
struct RunningImage {
  image::Header header{};
  std::array<std::uint16_t, MaxGuides> guide_ids{};
  int guide_count = 0;

  template <typename L>
  static RunningImage of(const image::ImageIndex<L>& m) noexcept {
    static_assert(L::kMaxGuides <= MaxGuides);
    RunningImage r;
    r.header = m.header;
    r.guide_count = m.guide_count;
    for (int n = 0; n < m.guide_count; ++n) r.guide_ids[static_cast<std::size_t>(n)] = m.guides[static_cast<std::size_t>(n)].id;
    return r;
  }
};

template <typename S, typename L = DefaultLimits>
class ImageBoot final : public ModelSource<GuideEngine<S, L>>, public UpdateStore {
 public:
  ImageBoot(hal::Flash& flash, image::SlotLayout layout, BoardTrust trust = {}) noexcept
      : slots_(flash, layout), trust_(trust) {}

  BootResult load(GuideEngine<S, L>& engine) noexcept override {
    std::uint32_t floor = 0;
    if (trust_.counter != nullptr) {
      counter_status_ = trust_.counter->mount();
      if (counter_status_ != security::CounterStatus::ok) {  // fail closed: the floor is unknown
        return {false, static_cast<std::uint16_t>(0x2000u | static_cast<unsigned>(counter_status_)),
                "security counter unreadable"};
      }
      floor = trust_.counter->value();
    }
    slots_.set_policy({trust_.keys, floor, kNeedsFixedForm});
    ++loads_;  // the storage is this boot's now: a committed upload's model in it is gone
    running_ = {};
    last_ = slots_.boot(model_);
    if (!last_.ok()) {
      const auto s0 = static_cast<unsigned>(last_.slots[0].state);
      const auto s1 = static_cast<unsigned>(last_.slots[1].state);
      return {false, static_cast<std::uint16_t>(0x8000u | (s0 << 4u) | s1), "no valid committed image in either slot"};
    }
    running_ = RunningImage<L::kMaxGuides>::of(model_);
    const Status s = model_.configure(engine, slots_.image_source(slots_.running_slot()));
    if (s != Status::ok) {
      BootResult refused{false, static_cast<std::uint16_t>(0x4000u | static_cast<std::uint16_t>(s)), to_string(s)};
      refused.trial = slots_.running_trial();
      return refused;
    }
    if (!slots_.running_trial()) raise_counter();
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

  // The confirm mark, then the counter raise. A raise that fails (or is cut) leaves the
  // image confirmed and the counter below it: the next boot raises it (see above), and
  // counter_status() says what failed.
  bool confirm() noexcept override {
    if (!slots_.confirm().ok()) return false;
    raise_counter();
    return true;
  }

  // The running image's security version (0 for a version-2 image).
  std::uint32_t security_version() const noexcept { return running_.header.security_version; }
  security::CounterStatus counter_status() const noexcept { return counter_status_; }

  std::uint16_t guide_id(int n) const noexcept override { return running_.guide_ids[static_cast<std::size_t>(n)]; }

  // Hot swap (guide_swap.hpp): same robot and parameters byte for byte, then the slot's
  // attempt mark; then `next` (the committed image's index, in this storage) is the
  // running image.
  SwapCheck adopt(const image::ImageIndex<DefaultLimits>& next, int slot) noexcept override {
    if constexpr (!std::is_same_v<L, DefaultLimits>) {
      (void)next;
      (void)slot;
      return SwapCheck::not_supported;
    } else {
      if (slots_.running_trial()) return SwapCheck::on_trial;
      if (!slots_.same_robot(slot, running_.header, next.header)) return SwapCheck::robot_differs;
      if (!slots_.adopt_trial(slot).ok()) return SwapCheck::mark_failed;
      running_ = RunningImage<L::kMaxGuides>::of(next);
      return SwapCheck::ok;
    }
  }

  // Guide n of `next`, an index this storage loaded from `slot`, read back from the slot
  // in the engine's form.
  Status load_guide(const image::ImageIndex<DefaultLimits>& next, int slot, int n,
                    typename GuideEngine<S, L>::Model& out) noexcept override {
    if constexpr (std::is_same_v<L, DefaultLimits>) {
      return image::load_engine_guide<S, L>(slots_.image_source(slot), next, n, out);
    } else {
      (void)next, (void)slot, (void)n, (void)out;
      return Status::model_unreadable;
    }
  }

  // The update session's view of the slots (update_session.hpp).
  image::UpdateResult update_area(std::uint32_t total_size, image::UpdateArea& out) noexcept override {
    return slots_.update_area(total_size, out);
  }
  image::UpdateResult start_seal(const image::UpdateArea& area, std::uint32_t total_size,
                                 image::SealJob<DefaultLimits>& job,
                                 image::ImageIndex<DefaultLimits>& scratch) noexcept override {
    if constexpr (std::is_same_v<L, DefaultLimits>) {
      seal_loads_ = loads_;
      return slots_.start_seal(area, total_size, job, &scratch);
    } else {  // the session's job and scratch model are DefaultLimits': no update on these slots
      (void)area, (void)total_size, (void)job, (void)scratch;
      return {image::UpdateStatus::bad_layout};
    }
  }
  image::UpdateResult finish_seal(const image::SealJob<DefaultLimits>& job,
                                  std::array<std::uint8_t, image::kCommitRecordBytes>& record,
                                  std::uint32_t& sequence) noexcept override {
    if constexpr (std::is_same_v<L, DefaultLimits>) {
      // A boot since start_seal reloaded the storage the job was filling: no verdict.
      if (seal_loads_ != loads_) return {image::UpdateStatus::no_update};
      return slots_.finish_seal(job, record, sequence);
    } else {
      (void)job, (void)record, (void)sequence;
      return {image::UpdateStatus::bad_layout};
    }
  }
  std::uint32_t running_sequence() const noexcept override {
    return slots_.running_slot() >= 0 ? slots_.running_sequence() : 0;
  }
  image::ImageIndex<DefaultLimits>* model_storage() noexcept override {
    if constexpr (std::is_same_v<L, DefaultLimits>) {
      return &model_;
    } else {
      return nullptr;
    }
  }
  std::uint32_t storage_loads() const noexcept override { return loads_; }

  const image::BootResult& last_boot() const noexcept { return last_; }
  // The running image (after load(), or a hot swap's adopt()); its header is zero when no
  // image loaded.
  const RunningImage<L::kMaxGuides>& running() const noexcept { return running_; }
  image::ImageSlots<L>& slots() noexcept { return slots_; }

 private:
  // Raises the counter to the running image's version and makes it the floor of every
  // judgement from now on (an update below it is refused before it is committed).
  void raise_counter() noexcept {
    if (trust_.counter == nullptr) return;
    if (security_version() > trust_.counter->value()) counter_status_ = trust_.counter->raise_to(security_version());
    slots_.set_policy({trust_.keys, trust_.counter->value(), kNeedsFixedForm});
  }

  // A fixed-point engine on a board without the float-to-fixed loader boots and takes
  // updates only from images that carry the fixed-point form (image/index.hpp).
  static constexpr bool kNeedsFixedForm = image::kFixedFormOnly && std::is_same_v<S, fixed::Scalar>;

  image::ImageSlots<L> slots_;
  BoardTrust trust_;
  image::ImageIndex<L> model_{};  // the one model storage: the boot's index, then an upload's
  RunningImage<L::kMaxGuides> running_{};
  std::uint32_t loads_ = 0;       // boots that loaded into model_
  std::uint32_t seal_loads_ = 0;  // loads_ when the current seal started
  image::BootResult last_{};
  security::CounterStatus counter_status_ = security::CounterStatus::ok;
};

// Compiled once, in core/src/instances.
extern template class ImageBoot<float, DefaultLimits>;
extern template class ImageBoot<fixed::Scalar, DefaultLimits>;

}  // namespace pvg::app
