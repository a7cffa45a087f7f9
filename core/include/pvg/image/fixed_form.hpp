// The fixed-point form of an image (header flag kFlagFixedForm): the fixed-point engine's
// parameters, chain and guides exactly as pvg/fixed/load.hpp makes them from the image's
// float32 values, converted once on the host (`pvg pack --fixed-form`), so that a board
// without an FPU copies them at boot instead of converting in soft double. The one
// definition of its bytes, used by the host writer and the validator (validate.hpp checks
// every word against the float form it duplicates). docs/image-format.md, "Fixed-point form".
//
// It follows the guides section, before the signature section and the trailer:
//   FixedFormHead, FixedParams,
//   FixedChainHead + `dof` FixedJoint in Pose (Q5.26: kinematics),
//   FixedChainHead + `dof` FixedJoint in Scalar (Q13.18: dynamics),
//   per guide, in the guides section's order: FixedGuideHead + `gaussian_count` FixedGaussian.
// Every value is the raw two's-complement word of its Q format (docs/fixed-point.md).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "pvg/fixed/chain.hpp"
#include "pvg/fixed/model.hpp"
#include "pvg/fixed/params.hpp"
#include "pvg/image/format.hpp"

namespace pvg::image {

// The Q formats of the words (Pose, Scalar, Unit and floor fraction bits, a byte each): a
// firmware built with other formats refuses the form (Reason::fixed_form_unsupported).
inline constexpr std::uint32_t kFixedFormats =
    (static_cast<std::uint32_t>(fixed::kPoseFracBits) << 24) | (static_cast<std::uint32_t>(fixed::kScalarFracBits) << 16) |
    (static_cast<std::uint32_t>(fixed::kUnitFracBits) << 8) | static_cast<std::uint32_t>(fixed::kFloorFracBits);

struct FixedFormHead {
  using IsWireRecord = void;
  std::uint32_t formats = kFixedFormats;
  std::uint8_t dof = 0;          // = the header's
  std::uint8_t guide_count = 0;  // = the header's
  std::array<std::uint8_t, 2> reserved{};  // zero
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.formats);
    io(r.dof);
    io(r.guide_count);
    io(r.reserved);
  }
};

// fixed::Params' scalars (tick rate, mode and loss window come from the float Params).
struct FixedParams {
  using IsWireRecord = void;
  std::array<std::int32_t, 9> stiffness_n_per_m{};  // Q13.18, row-major
  std::array<std::int32_t, 9> damping_ns_per_m{};   // Q13.18, row-major
  std::int32_t cov_floor_m2 = 0;                    // Q13.18
  std::uint64_t cov_floor_q60 = 0;                  // Q3.60
  std::int32_t force_cap_n = 0;                     // Q13.18
  std::int32_t torque_step_cap_nm = 0;              // Q13.18
  std::int32_t phase_regularisation_ns = 0;         // Q13.18
  std::int32_t max_phase_rate_per_s = 0;            // Q13.18
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.stiffness_n_per_m);
    io(r.damping_ns_per_m);
    io(r.cov_floor_m2);
    io(r.cov_floor_q60);
    io(r.force_cap_n);
    io(r.torque_step_cap_nm);
    io(r.phase_regularisation_ns);
    io(r.max_phase_rate_per_s);
  }
};

// A ChainModel's own fields in one Q format.
struct FixedChainHead {
  using IsWireRecord = void;
  std::array<std::int32_t, 3> tool_point_m{};
  std::array<std::int32_t, 9> tool_rotation{};  // row-major
  std::array<std::int32_t, 3> gravity_mps2{};
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.tool_point_m);
    io(r.tool_rotation);
    io(r.gravity_mps2);
  }
};

// A JointSpec in one Q format.
struct FixedJoint {
  using IsWireRecord = void;
  std::array<std::int32_t, 9> origin_rotation{};  // row-major
  std::array<std::int32_t, 3> origin_position{};
  std::array<std::int32_t, 3> axis{};
  std::int32_t link_mass_kg = 0;
  std::array<std::int32_t, 3> link_com_m{};
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.origin_rotation);
    io(r.origin_position);
    io(r.axis);
    io(r.link_mass_kg);
    io(r.link_com_m);
  }
};

struct FixedGuideHead {
  using IsWireRecord = void;
  std::uint16_t id = 0;             // = the float guide's
  std::uint8_t gaussian_count = 0;  // = the float guide's
  std::uint8_t cov_scale = 0;       // fixed::GuideModel::cov_scale
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.id);
    io(r.gaussian_count);
    io(r.cov_scale);
  }
};

// fixed::Gaussian: the guide's table as the fixed-point engine keeps it (64 B).
struct FixedGaussian {
  using IsWireRecord = void;
  std::int32_t mean_s = 0;            // Q1.30
  std::int32_t inv_var_mantissa = 0;  // Q1.30, in [½, 1)
  std::int32_t inv_var_exponent = 0;
  std::int32_t log_coef = 0;              // Q5.26
  std::array<std::int32_t, 3> mean_x{};   // Q5.26
  std::array<std::int32_t, 3> slope{};    // Q5.26
  std::array<std::int32_t, 6> cond_cov{};  // Q1.30 in guide units, upper triangle
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.mean_s);
    io(r.inv_var_mantissa);
    io(r.inv_var_exponent);
    io(r.log_coef);
    io(r.mean_x);
    io(r.slope);
    io(r.cond_cov);
  }
};

static_assert(wire::size_of<FixedFormHead>() == kFixedFormHeadBytes && wire::size_of<FixedParams>() == kFixedParamsBytes &&
              wire::size_of<FixedChainHead>() == kFixedChainHeadBytes && wire::size_of<FixedJoint>() == kFixedJointBytes &&
              wire::size_of<FixedGuideHead>() == kFixedGuideHeadBytes &&
              wire::size_of<FixedGaussian>() == kFixedGaussianBytes);

// ---- records ↔ fixed-point types, word for word ----
namespace detail {
template <int F>
std::array<std::int32_t, 3> raw3(const Vec3<Fixed<F>>& v) noexcept {
  return {v(0).raw(), v(1).raw(), v(2).raw()};
}
template <int F>
std::array<std::int32_t, 9> raw9(const Mat3<Fixed<F>>& m) noexcept {
  std::array<std::int32_t, 9> a{};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) a[static_cast<std::size_t>(3 * r + c)] = m(r, c).raw();
  }
  return a;
}
template <int F>
Vec3<Fixed<F>> vec3_of(const std::array<std::int32_t, 3>& a) noexcept {
  return Vec3<Fixed<F>>(Fixed<F>::from_raw(a[0]), Fixed<F>::from_raw(a[1]), Fixed<F>::from_raw(a[2]));
}
template <int F>
Mat3<Fixed<F>> mat3_of(const std::array<std::int32_t, 9>& a) noexcept {
  Mat3<Fixed<F>> m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m(r, c) = Fixed<F>::from_raw(a[static_cast<std::size_t>(3 * r + c)]);
  }
  return m;
}
}  // namespace detail

inline FixedParams fixed_params_record(const fixed::Params& p) noexcept {
  FixedParams r;
  r.stiffness_n_per_m = detail::raw9(p.stiffness_n_per_m);
  r.damping_ns_per_m = detail::raw9(p.damping_ns_per_m);
  r.cov_floor_m2 = p.cov_floor_m2.raw();
  r.cov_floor_q60 = static_cast<std::uint64_t>(p.cov_floor_q60);
  r.force_cap_n = p.force_cap_n.raw();
  r.torque_step_cap_nm = p.torque_step_cap_nm.raw();
  r.phase_regularisation_ns = p.phase_regularisation_ns.raw();
  r.max_phase_rate_per_s = p.max_phase_rate_per_s.raw();
  return r;
}

// As fixed::to_fixed_params makes them: the scalars from `r`, the tick rate and default
// mode from the image's float parameters (the loss window is the app's, not the engine's).
inline fixed::Params fixed_params_from_record(const FixedParams& r, const ControllerParams<float>& f) noexcept {
  fixed::Params p;
  p.stiffness_n_per_m = detail::mat3_of<fixed::kScalarFracBits>(r.stiffness_n_per_m);
  p.damping_ns_per_m = detail::mat3_of<fixed::kScalarFracBits>(r.damping_ns_per_m);
  p.cov_floor_m2 = fixed::Scalar::from_raw(r.cov_floor_m2);
  p.cov_floor_q60 = static_cast<std::int64_t>(r.cov_floor_q60);
  p.force_cap_n = fixed::Scalar::from_raw(r.force_cap_n);
  p.torque_step_cap_nm = fixed::Scalar::from_raw(r.torque_step_cap_nm);
  p.phase_regularisation_ns = fixed::Scalar::from_raw(r.phase_regularisation_ns);
  p.max_phase_rate_per_s = fixed::Scalar::from_raw(r.max_phase_rate_per_s);
  p.tick_rate_hz = f.tick_rate_hz;
  p.default_mode = f.default_mode;
  return p;
}

template <int F, int MaxDof>
FixedChainHead fixed_chain_head_record(const ChainModel<Fixed<F>, MaxDof>& c) noexcept {
  return {detail::raw3(c.tool_point_m), detail::raw9(c.tool_rotation), detail::raw3(c.gravity_mps2)};
}

template <int F>
FixedJoint fixed_joint_record(const JointSpec<Fixed<F>>& j) noexcept {
  return {detail::raw9(j.origin_rotation), detail::raw3(j.origin_position), detail::raw3(j.axis), j.link_mass_kg.raw(),
          detail::raw3(j.link_com_m)};
}

template <int F, int MaxDof>
void set_chain_head(ChainModel<Fixed<F>, MaxDof>& c, const FixedChainHead& r) noexcept {
  c.tool_point_m = detail::vec3_of<F>(r.tool_point_m);
  c.tool_rotation = detail::mat3_of<F>(r.tool_rotation);
  c.gravity_mps2 = detail::vec3_of<F>(r.gravity_mps2);
}

template <int F>
JointSpec<Fixed<F>> fixed_joint_from_record(const FixedJoint& r) noexcept {
  JointSpec<Fixed<F>> j;
  j.origin_rotation = detail::mat3_of<F>(r.origin_rotation);
  j.origin_position = detail::vec3_of<F>(r.origin_position);
  j.axis = detail::vec3_of<F>(r.axis);
  j.link_mass_kg = Fixed<F>::from_raw(r.link_mass_kg);
  j.link_com_m = detail::vec3_of<F>(r.link_com_m);
  return j;
}

inline FixedGaussian fixed_gaussian_record(const fixed::Gaussian& g) noexcept {
  FixedGaussian r;
  r.mean_s = g.mean_s.raw();
  r.inv_var_mantissa = g.inv_var_mantissa.raw();
  r.inv_var_exponent = g.inv_var_exponent;
  r.log_coef = g.log_coef.raw();
  r.mean_x = detail::raw3(g.mean_x);
  r.slope = detail::raw3(g.slope);
  for (std::size_t k = 0; k < r.cond_cov.size(); ++k) r.cond_cov[k] = g.cond_cov[k].raw();
  return r;
}

inline fixed::Gaussian fixed_gaussian_from_record(const FixedGaussian& r) noexcept {
  fixed::Gaussian g;
  g.mean_s = fixed::Unit::from_raw(r.mean_s);
  g.inv_var_mantissa = fixed::Unit::from_raw(r.inv_var_mantissa);
  g.inv_var_exponent = r.inv_var_exponent;
  g.log_coef = fixed::Pose::from_raw(r.log_coef);
  g.mean_x = detail::vec3_of<fixed::kPoseFracBits>(r.mean_x);
  g.slope = detail::vec3_of<fixed::kPoseFracBits>(r.slope);
  for (std::size_t k = 0; k < r.cond_cov.size(); ++k) g.cond_cov[k] = fixed::Unit::from_raw(r.cond_cov[k]);
  return g;
}

// The whole form, written by the host from the converted parameters, chain and guides
// (guide n: `guides[n]` with id `ids[n]`). Returns the bytes written, or 0 when `out` is
// too small (fixed_setup_bytes + Σ fixed_guide_bytes).
template <int MaxDof, int MaxGaussians>
std::size_t encode_fixed_form(const fixed::Params& params, const fixed::Chain<MaxDof>& chain,
                              std::span<const fixed::GuideModel<MaxGaussians>> guides,
                              std::span<const std::uint16_t> ids, std::span<std::uint8_t> out) noexcept {
  std::size_t total = fixed_setup_bytes(static_cast<std::size_t>(chain.dof));
  for (const auto& g : guides) total += fixed_guide_bytes(static_cast<std::size_t>(g.count));
  if (out.size() < total || ids.size() != guides.size()) return 0;
  wire::Writer w(out.first(total));
  FixedFormHead head;
  head.dof = static_cast<std::uint8_t>(chain.dof);
  head.guide_count = static_cast<std::uint8_t>(guides.size());
  w(head);
  w(fixed_params_record(params));
  const auto put_chain = [&](const auto& c) {
    w(fixed_chain_head_record(c));
    for (int j = 0; j < chain.dof; ++j) w(fixed_joint_record(c.joints[static_cast<std::size_t>(j)]));
  };
  put_chain(chain.kinematics);
  put_chain(chain.dynamics);
  for (std::size_t n = 0; n < guides.size(); ++n) {
    const auto& g = guides[n];
    w(FixedGuideHead{ids[n], static_cast<std::uint8_t>(g.count), static_cast<std::uint8_t>(g.cov_scale)});
    for (int e = 0; e < g.count; ++e) w(fixed_gaussian_record(g.components[static_cast<std::size_t>(e)]));
  }
  return total;
}

}  // namespace pvg::image
