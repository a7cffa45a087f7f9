// The validator's checks of a fixed-point form (image/fixed_form.hpp) against the float32
// form it duplicates, record by record. Each word must be its float value within one unit
// of its Q format (plus float32's own rounding): the host converts those very floats, in
// double, to the nearest word, so a form that passes is the image's content, already
// validated in float, and nothing else. And each word must be inside the ranges the
// fixed-point engine is proven for (the bounds fixed/load.hpp applies). Float arithmetic
// only (soft float on an FPU-less board), no double. Returns Reason::ok or why not.
#pragma once

#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "pvg/fixed/load.hpp"
#include "pvg/gmr/table.hpp"
#include "pvg/image/convert.hpp"
#include "pvg/image/fixed_form.hpp"
#include "pvg/image/format.hpp"
#include "pvg/image/reason.hpp"
#include "pvg/math/scalar.hpp"

// PVG_FIXED_FORM_CHECK=0: a board whose engine never reads the fixed-point form (a float
// board: the M4F) checks only where the form is (its size against the guides), not its
// words, which it does not read and which the SHA-256 and the signature cover like every
// byte; the words' checks are ≈ 16 KB of code there (validate_params and the Q-format
// checks). The host tools and every fixed-point board check them.
#ifndef PVG_FIXED_FORM_CHECK
#define PVG_FIXED_FORM_CHECK 1
#endif

namespace pvg::image::fixed_check {

inline constexpr bool kChecksFixedForm = PVG_FIXED_FORM_CHECK != 0;

// 2^e, exactly (|e| ≤ 126); evaluated at compile time where e is a constant.
constexpr float pow2(int e) noexcept {
  float v = 1.0f;
  for (; e > 0; --e) v *= 2.0f;
  for (; e < 0; ++e) v *= 0.5f;
  return v;
}

// float32 rounds the word (24 of its up to 31 bits) and the float value was itself
// rounded: 2^−20 of the value covers both with room.
inline constexpr float kRelativeSlack = pow2(-20);
inline constexpr float kMaxCovarianceToFloor = static_cast<float>(fixed::kMaxCovarianceToFloor);

// raw · 2^−F is `expected` within one unit of Q.F.
template <int F>
bool agrees(std::int32_t raw, float expected) noexcept {
  constexpr float unit = pow2(-F);
  return math::abs(static_cast<float>(raw) * unit - expected) <= unit + math::abs(expected) * kRelativeSlack;
}
template <int F, std::size_t N>
bool all_agree(const std::array<std::int32_t, N>& raw, const std::array<float, N>& expected) noexcept {
  for (std::size_t k = 0; k < N; ++k) {
    if (!agrees<F>(raw[k], expected[k])) return false;
  }
  return true;
}

// bound · 2^F as a word's limit; for compile-time bounds only (no double on the board).
template <int F>
consteval std::int64_t limit_of(double bound) {
  return static_cast<std::int64_t>(bound * static_cast<double>(std::int64_t{1} << F));
}
constexpr bool within(std::int32_t raw, std::int64_t limit) noexcept {
  const std::int64_t v = raw;
  return v <= limit && -v <= limit;
}
template <std::size_t N>
bool all_within(const std::array<std::int32_t, N>& raw, std::int64_t limit) noexcept {
  for (const std::int32_t v : raw) {
    if (!within(v, limit)) return false;
  }
  return true;
}

// ---- parameters ----
// A positive normal float v ≥ 2^−37 times 2^60, from its bits (a whole number; no
// float-to-64-bit conversion, which libgcc does in soft double).
inline std::uint64_t q60_of(float v) noexcept {
  const auto bits = std::bit_cast<std::uint32_t>(v);
  const std::uint64_t m = (bits & 0x7FFFFFu) | 0x800000u;
  const int shift = static_cast<int>((bits >> 23) & 0xFFu) - 150 + fixed::kFloorFracBits;
  return shift >= 0 ? m << shift : m >> -shift;
}

inline Reason check_params(const FixedParams& x, const Params& f) noexcept {
  constexpr int S = fixed::kScalarFracBits;
  if (!all_agree<S>(x.stiffness_n_per_m, f.stiffness_n_per_m) || !all_agree<S>(x.damping_ns_per_m, f.damping_ns_per_m) ||
      !agrees<S>(x.cov_floor_m2, f.cov_floor_m2) || !agrees<S>(x.force_cap_n, f.force_cap_n) ||
      !agrees<S>(x.torque_step_cap_nm, f.torque_step_cap_nm) ||
      !agrees<S>(x.phase_regularisation_ns, f.phase_regularisation_ns) ||
      !agrees<S>(x.max_phase_rate_per_s, f.max_phase_rate_per_s)) {
    return Reason::fixed_form_mismatch;
  }
  constexpr float kMinFloor = static_cast<float>(fixed::FixedParamRanges::kMinCovFloor);
  constexpr float kMaxFloor = static_cast<float>(fixed::FixedParamRanges::kMaxCovFloor);
  if (!(f.cov_floor_m2 >= kMinFloor && f.cov_floor_m2 <= kMaxFloor)) return Reason::fixed_form_out_of_range;
  // The Q3.60 floor of a float is exact: f · 2^60 is a whole number (fixed::floor_to_q60).
  if (x.cov_floor_q60 != q60_of(f.cov_floor_m2)) return Reason::fixed_form_mismatch;
  if (validate_params<fixed::Scalar>(fixed_params_from_record(x, params_from_record(f))) != Status::ok) {
    return Reason::fixed_form_out_of_range;
  }
  return Reason::ok;
}

// ---- chain: each copy against the float records ----
template <int F>
bool chain_head_agrees(const FixedChainHead& x, const ChainHead& f) noexcept {
  return all_agree<F>(x.tool_point_m, f.tool_point_m) && all_agree<F>(x.tool_rotation, f.tool_rotation) &&
         all_agree<F>(x.gravity_mps2, f.gravity_mps2);
}
template <int F>
bool joint_agrees(const FixedJoint& x, const Joint& f) noexcept {
  return all_agree<F>(x.origin_rotation, f.origin_rotation) && all_agree<F>(x.origin_position, f.origin_position) &&
         all_agree<F>(x.axis, f.axis) && agrees<F>(x.link_mass_kg, f.link_mass_kg) &&
         all_agree<F>(x.link_com_m, f.link_com_m);
}

// fixed::to_fixed_chain's bounds on the float chain, summed over the joints: each offset
// ≤ 4 m and mass ≤ 1000 kg (per joint), the reach ≤ 8 m and Σ m · reach · |g| ≤ 4096 Nm
// (at the end). The host checked them in double; float gets 2^−20 of slack.
struct ChainBounds {
  float reach_m = 0;
  float mass_kg = 0;
  static float norm(const std::array<float, 3>& v) noexcept {
    return math::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  }
  static constexpr float kMaxOffsetM = 4.0f * (1.0f + kRelativeSlack);
  static constexpr float kMaxMassKg = 1000.0f * (1.0f + kRelativeSlack);
  static constexpr float kMaxReachM = 8.0f * (1.0f + kRelativeSlack);
  static constexpr float kMaxMomentNm = 4096.0f * (1.0f + kRelativeSlack);
  void start(const ChainHead& head) noexcept {
    reach_m = norm(head.tool_point_m);
    mass_kg = 0;
  }
  bool add(const Joint& j) noexcept {
    const float offset = norm(j.origin_position);
    const float com = norm(j.link_com_m);
    if (!(offset <= kMaxOffsetM && com <= kMaxOffsetM && j.link_mass_kg <= kMaxMassKg)) return false;
    reach_m += offset + com;
    mass_kg += j.link_mass_kg;
    return true;
  }
  bool end(const ChainHead& head) const noexcept {
    return reach_m <= kMaxReachM && mass_kg * reach_m * norm(head.gravity_mps2) <= kMaxMomentNm;
  }
};

// ---- guides ----
// A guide's covariance scale k and its covariances' range against the floor (fixed::
// to_fixed_model: the largest entry ≤ 1024 floors, in float with its slack).
inline Reason check_guide_head(const FixedGuideHead& x, std::uint16_t id, std::uint8_t count) noexcept {
  if (x.id != id || x.gaussian_count != count) return Reason::fixed_form_layout;
  if (x.cov_scale > fixed::ModelBounds::kMaxCovScale) return Reason::fixed_form_out_of_range;
  return Reason::ok;
}

// One Gaussian; `cov_unit` = 4^cov_scale (its covariances are stored in (2^−k m)²) and
// `cov_limit_m2` = 1024 covariance floors.
inline Reason check_gaussian(const FixedGaussian& x, const Gaussian& f, float cov_unit, float cov_limit_m2) noexcept {
  using B = fixed::ModelBounds;
  constexpr int U = fixed::kUnitFracBits;
  constexpr int P = fixed::kPoseFracBits;
  constexpr std::int32_t kHalf = std::int32_t{1} << (U - 1);  // ½ in Q1.30
  constexpr std::int64_t kLogCoef = limit_of<P>(B::kMaxLogCoef);
  constexpr std::int64_t kPosition = limit_of<P>(B::kMaxPosition);
  constexpr std::int64_t kSlope = limit_of<P>(B::kMaxSlope);
  constexpr std::int64_t kCovariance = limit_of<U>(B::kMaxCovariance);
  constexpr float kMaxInvVar = static_cast<float>(B::kMaxInvVarS) * (1.0f + kRelativeSlack);
  // Ranges first (the engine's arithmetic relies on them), then agreement.
  if (x.inv_var_exponent < B::kMinInvVarExponent || x.inv_var_exponent > B::kMaxInvVarExponent ||
      x.inv_var_mantissa < kHalf || x.inv_var_mantissa >= 2 * kHalf || x.mean_s < -kHalf || x.mean_s > 3 * kHalf ||
      !within(x.log_coef, kLogCoef) || !all_within(x.mean_x, kPosition) || !all_within(x.slope, kSlope) ||
      !all_within(x.cond_cov, kCovariance)) {
    return Reason::fixed_form_out_of_range;
  }
  const float inv_var = std::ldexp(static_cast<float>(x.inv_var_mantissa), x.inv_var_exponent - U);
  if (!(inv_var <= kMaxInvVar &&
        inv_var * 65536.0f >= 1.0f - kRelativeSlack)) {
    return Reason::fixed_form_out_of_range;
  }
  for (const float c : f.cond_cov) {
    if (!(math::abs(c) <= cov_limit_m2)) return Reason::fixed_form_out_of_range;
  }
  if (!(math::abs(inv_var - f.inv_var_s) <= f.inv_var_s * kRelativeSlack) || !agrees<U>(x.mean_s, f.mean_s) ||
      !agrees<P>(x.log_coef, f.log_prior + f.log_norm_s) || !all_agree<P>(x.mean_x, f.mean_x) ||
      !all_agree<P>(x.slope, f.slope)) {
    return Reason::fixed_form_mismatch;
  }
  for (int r = 0; r < 3; ++r) {
    for (int c = r; c < 3; ++c) {
      if (!agrees<U>(x.cond_cov[upper_index(r, c)], f.cond_cov[static_cast<std::size_t>(3 * r + c)] * cov_unit)) {
        return Reason::fixed_form_mismatch;
      }
    }
  }
  return Reason::ok;
}

}  // namespace pvg::image::fixed_check
