// What a board keeps of a validated image: everything but the Gaussians. The header, the
// chain with its joint limits and drives, the controller parameters, and per guide its id,
// its Gaussian count and where its record is in the image. The Gaussians stay in the
// image's bytes (its flash slot) and are read back one guide at a time (read_guide) when
// the engine takes them: at boot (configure) and in a hot swap. So a board holds one copy
// of its guides, the engine's, and an index of ≈ 1.1 KB beside it instead of a second
// model (image::ImageModel, 11 KB at the default limits: what the host tools load).
//
// Reading back trusts the bytes because the validator passed them moments before: the
// caller reads from the slot it validated, which nothing writes until an update's begin
// erases it (and a running image's slot is never an update's). Each guide's head is read
// again and must name the same id and count, so a slot that changed anyway is refused
// (Status::model_unreadable), and the engine checks every value it takes (check_model).
//
// An image with the fixed-point form (fixed_form.hpp) gives the fixed-point engine its
// words as they are (read_fixed_setup, read_fixed_guide); without it the float values are
// converted (fixed/load.hpp, in double), unless the board is built without that loader.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "pvg/image/convert.hpp"
#include "pvg/image/fixed_form.hpp"
#include "pvg/image/format.hpp"
#include "pvg/image/model.hpp"
#include "pvg/image/source.hpp"

// A board built with PVG_FIXED_FORM_ONLY (an FPU-less one) has no float-to-fixed loader:
// its fixed-point engine takes a model only from an image's fixed-point form, and its
// ImagePolicy sets require_fixed_form so that the validator refuses an image without one.
#ifndef PVG_FIXED_FORM_ONLY
#define PVG_FIXED_FORM_ONLY 0
#endif

namespace pvg::image {

inline constexpr bool kFixedFormOnly = PVG_FIXED_FORM_ONLY != 0;

template <typename L = DefaultLimits>
struct ImageIndex : ImageSetup<L> {
  struct Guide {
    std::uint16_t id = 0;
    std::uint8_t gaussian_count = 0;
    std::uint32_t record_offset = 0;        // its GuideHead's offset in the image [bytes]
    std::uint32_t fixed_record_offset = 0;  // its FixedGuideHead's (with a fixed-point form)
  };

  std::array<Guide, L::kMaxGuides> guides{};
  std::uint32_t fixed_form_offset = 0;  // the fixed-point form's offset; 0: the image has none

  int find_guide(std::uint16_t id) const noexcept { return find_guide_by_id(*this, id); }
  bool has_fixed_form() const noexcept { return fixed_form_offset != 0; }

  // As ImageModel::configure, guide n's Gaussians read from `image` (the bytes this index
  // was validated from) into one guide's scratch model on the stack (≈ 1.2 KB).
  template <typename S, ByteSource Src>
  Status configure(GuideEngine<S, L>& engine, const Src& image) const noexcept;
};

// Guide n's model, read back from `image` (the bytes `index` was validated from): false
// when a read fails or its head no longer names the same id and Gaussian count.
template <typename L, ByteSource Src>
bool read_guide(const Src& image, const ImageIndex<L>& index, int n, GmrModel<float, L::kMaxGaussians>& out) noexcept {
  if (n < 0 || n >= index.guide_count) return false;
  const typename ImageIndex<L>::Guide& g = index.guides[static_cast<std::size_t>(n)];
  if (g.gaussian_count == 0 || g.gaussian_count > L::kMaxGaussians) return false;
  std::array<std::uint8_t, kGaussianBytes> buf{};  // the larger of the two records
  static_assert(kGaussianBytes >= kGuideHeadBytes);
  GuideHead head;
  if (!image.read(g.record_offset, std::span<std::uint8_t>(buf.data(), kGuideHeadBytes))) return false;
  wire::decode(std::span<const std::uint8_t>(buf.data(), kGuideHeadBytes), head);
  if (head.id != g.id || head.gaussian_count != g.gaussian_count) return false;
  for (int e = 0; e < g.gaussian_count; ++e) {
    const auto at = static_cast<std::uint32_t>(g.record_offset + kGuideHeadBytes + static_cast<std::size_t>(e) * kGaussianBytes);
    if (!image.read(at, std::span<std::uint8_t>(buf))) return false;
    Gaussian rec;
    wire::RawReader reader(buf.data());  // buf holds exactly one record: no bounds to check
    reader(rec);
    out.components[static_cast<std::size_t>(e)] = gaussian_from_record(rec);
  }
  out.count = g.gaussian_count;
  return true;
}

namespace detail {
template <wire::Record R, ByteSource Src>
bool read_record(const Src& image, std::uint64_t at, R& out) noexcept {
  std::array<std::uint8_t, wire::size_of<R>()> buf{};
  if (!image.read(static_cast<std::uint32_t>(at), std::span<std::uint8_t>(buf))) return false;
  wire::RawReader reader(buf.data());  // buf holds exactly one record
  reader(out);
  return true;
}
}  // namespace detail

// The fixed-point form's parameters and chain, read back from `image` (the bytes `index`
// was validated from): false when it has none or a read fails.
template <typename L, ByteSource Src>
bool read_fixed_setup(const Src& image, const ImageIndex<L>& index, fixed::Params& params,
                      fixed::Chain<L::kMaxDof>& chain) noexcept {
  if (!index.has_fixed_form() || index.chain.dof < 1 || index.chain.dof > L::kMaxDof) return false;
  std::uint64_t at = index.fixed_form_offset;
  FixedFormHead head;
  FixedParams p;
  if (!detail::read_record(image, at, head) || head.dof != index.chain.dof ||
      !detail::read_record(image, at + kFixedFormHeadBytes, p)) {
    return false;
  }
  params = fixed_params_from_record(p, index.params);
  at += kFixedFormHeadBytes + kFixedParamsBytes;
  const auto read_copy = [&](auto& copy) noexcept {
    FixedChainHead h;
    if (!detail::read_record(image, at, h)) return false;
    set_chain_head(copy, h);
    at += kFixedChainHeadBytes;
    for (int j = 0; j < index.chain.dof; ++j, at += kFixedJointBytes) {
      FixedJoint r;
      if (!detail::read_record(image, at, r)) return false;
      using F = std::remove_cvref_t<decltype(copy.joints[0].link_mass_kg)>;
      copy.joints[static_cast<std::size_t>(j)] = fixed_joint_from_record<F::kFracBits>(r);
    }
    copy.dof = index.chain.dof;
    return true;
  };
  chain = {};
  if (!read_copy(chain.kinematics) || !read_copy(chain.dynamics)) return false;
  chain.dof = index.chain.dof;
  return true;
}

// Guide n's fixed-point model, read back as read_guide reads the float one (its head must
// still name the same id and count).
template <typename L, ByteSource Src>
bool read_fixed_guide(const Src& image, const ImageIndex<L>& index, int n,
                      fixed::GuideModel<L::kMaxGaussians>& out) noexcept {
  if (n < 0 || n >= index.guide_count || !index.has_fixed_form()) return false;
  const typename ImageIndex<L>::Guide& g = index.guides[static_cast<std::size_t>(n)];
  if (g.gaussian_count == 0 || g.gaussian_count > L::kMaxGaussians) return false;
  FixedGuideHead head;
  if (!detail::read_record(image, g.fixed_record_offset, head)) return false;
  if (head.id != g.id || head.gaussian_count != g.gaussian_count) return false;
  for (int e = 0; e < g.gaussian_count; ++e) {
    FixedGaussian rec;
    const std::uint64_t at = g.fixed_record_offset + kFixedGuideHeadBytes + static_cast<std::uint64_t>(e) * kFixedGaussianBytes;
    if (!detail::read_record(image, at, rec)) return false;
    out.components[static_cast<std::size_t>(e)] = fixed_gaussian_from_record(rec);
  }
  out.count = g.gaussian_count;
  out.cov_scale = head.cov_scale;
  return true;
}

// A float guide in the engine's own form (GuideEngine<S, L>::Model), converted as
// configure_engine converts it; with PVG_FIXED_FORM_ONLY the fixed-point scalar has no
// conversion (Status::model_unreadable).
template <typename S, typename L>
Status compile_guide(const GmrModel<float, L::kMaxGaussians>& g, const ControllerParams<float>& params,
                     typename GuideEngine<S, L>::Model& out) noexcept {
  if constexpr (std::is_same_v<S, float>) {
    compile_gmr(g, out);
    return Status::ok;
  } else if constexpr (std::is_same_v<S, fixed::Scalar>) {
    if constexpr (kFixedFormOnly) {
      (void)g, (void)params, (void)out;
      return Status::model_unreadable;
    } else {
      const ControllerParams<double> pd = convert_params<double>(params);
      const fixed::LoadError e = fixed::to_fixed_model(convert_model<double>(g), pd.cov_floor_m2, out);
      if (e == fixed::LoadError::ok) return Status::ok;
      return e == fixed::LoadError::non_finite ? Status::non_finite_value : Status::invalid_parameter;
    }
  } else {
    compile_gmr(convert_model<S>(g), out);
    return Status::ok;
  }
}

// Guide n of `index` in the engine's own form, read back from `image`: the fixed-point
// form's words where the engine is fixed point and the image has them, else the float
// Gaussians, compiled (compile_guide). Status::model_unreadable when they do not read.
template <typename S, typename L, ByteSource Src>
Status load_engine_guide(const Src& image, const ImageIndex<L>& index, int n,
                         typename GuideEngine<S, L>::Model& out) noexcept {
  if constexpr (std::is_same_v<S, fixed::Scalar>) {
    if (index.has_fixed_form()) return read_fixed_guide(image, index, n, out) ? Status::ok : Status::model_unreadable;
  }
  GmrModel<float, L::kMaxGaussians> read;  // one guide's scratch (≈ 1.2 KB)
  if (!read_guide(image, index, n, read)) return Status::model_unreadable;
  return compile_guide<S, L>(read, index.params, out);
}

template <typename L>
template <typename S, ByteSource Src>
Status ImageIndex<L>::configure(GuideEngine<S, L>& engine, const Src& image) const noexcept {
  if constexpr (std::is_same_v<S, fixed::Scalar>) {
    if (has_fixed_form()) {
      fixed::Params p;
      fixed::Chain<L::kMaxDof> c;
      if (!read_fixed_setup(image, *this, p, c)) return Status::model_unreadable;
      if (const Status s = engine.configure(p, c); s != Status::ok) return s;
      engine.clear_guides();
      for (int n = 0; n < this->guide_count; ++n) {
        fixed::GuideModel<L::kMaxGaussians> m;
        if (!read_fixed_guide(image, *this, n, m)) return Status::model_unreadable;
        if (const Status a = engine.add_guide(m); a != Status::ok) return a;
      }
      return Status::ok;
    }
    if constexpr (kFixedFormOnly) return Status::model_unreadable;  // no loader on this board
  }
  if constexpr (!(kFixedFormOnly && std::is_same_v<S, fixed::Scalar>)) {
    GmrModel<float, L::kMaxGaussians> scratch;
    return configure_engine(engine, this->params, this->chain, this->guide_count,
                            [&](int n) noexcept -> const GmrModel<float, L::kMaxGaussians>* {
                              return read_guide(image, *this, n, scratch) ? &scratch : nullptr;
                            });
  }
}

}  // namespace pvg::image
