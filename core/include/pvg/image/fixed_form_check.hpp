// The validator's checks of a fixed-point form (image/fixed_form.hpp) against the float32
// form it duplicates, record by record. The host's loader (fixed/load.hpp) rounds each
// float, widened to double, to the nearest word; Fixed::from_float makes that same word in
// integer arithmetic, so every word that is one value converted must be exactly that word,
// and each guide's covariance scale exactly the one the loader picks. Only the
// log-coefficient, a sum of two floats, is checked within one unit of its Q format (plus
// 2^−20 of it). So a form that passes is the image's content, already validated in float,
// and each word is also inside the ranges the fixed-point engine is proven for (the bounds
// fixed/load.hpp applies, and the engine's own parameter check). No double arithmetic
// (soft float on an FPU-less board, for the bounds). Returns Reason::ok or why not.
#pragma once

#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "pvg/fixed/load.hpp"
#include "pvg/fixed/numerics.hpp"
#include "pvg/gmr/table.hpp"
#include "pvg/image/convert.hpp"
#include "pvg/image/fixed_form.hpp"
#include "pvg/image/format.hpp"
#include "pvg/image/reason.hpp"
#include "pvg/math/scalar.hpp"

// PVG_FIXED_FORM_CHECK=0: a board whose engine never reads the fixed-point form (a float
// board: the M4F) checks only where the form is (its size against the guides), not its
// words, which it does not read and which the SHA-256 and the signature cover like every
// byte; the words' checks are 17 088 B of code there (validate_params and the Q-format
// checks; the M4F app test image at 6058f93). The host tools and every fixed-point board
// check them.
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

// float32 rounds a 31-bit word (the log-coefficient's check) and the float sum was itself
// rounded: 2^−20 of the value covers both with room. Also the slack of the bounds the host
// checks in double and this check in float (the chain's reach and moment).
inline constexpr float kRelativeSlack = pow2(-20);
inline constexpr float kMaxCovarianceToFloor = static_cast<float>(fixed::kMaxCovarianceToFloor);

// The smallest float whose value is ≥ v, the largest whose value is ≤ v (v > 0): a bound
// the host checks on double(f), exactly, in float.
consteval float float_at_least(double v) {
  const float f = static_cast<float>(v);
  return static_cast<double>(f) < v ? std::bit_cast<float>(std::bit_cast<std::uint32_t>(f) + 1u) : f;
}
consteval float float_at_most(double v) {
  const float f = static_cast<float>(v);
  return static_cast<double>(f) > v ? std::bit_cast<float>(std::bit_cast<std::uint32_t>(f) - 1u) : f;
}

// The word the loader makes of v.
template <int F>
bool exact(std::int32_t raw, float v) noexcept {
  return raw == Fixed<F>::from_float(v).raw();
}
template <int F, std::size_t N>
bool all_exact(const std::array<std::int32_t, N>& raw, const std::array<float, N>& v) noexcept {
  for (std::size_t k = 0; k < N; ++k) {
    if (!exact<F>(raw[k], v[k])) return false;
  }
  return true;
}

// raw · 2^−F is `expected` within one unit of Q.F (and its slack).
template <int F>
bool agrees(std::int32_t raw, float expected) noexcept {
  constexpr float unit = pow2(-F);
  return math::abs(static_cast<float>(raw) * unit - expected) <= unit + math::abs(expected) * kRelativeSlack;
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

template <typename L>
Reason check_params(const FixedParams& x, const Params& f) noexcept {
  constexpr int S = fixed::kScalarFracBits;
  // fixed::to_fixed_params' floor range, on the float's exact value.
  constexpr float kMinFloor = float_at_least(fixed::FixedParamRanges::kMinCovFloor);
  constexpr float kMaxFloor = float_at_most(fixed::FixedParamRanges::kMaxCovFloor);
  if (!(f.cov_floor_m2 >= kMinFloor && f.cov_floor_m2 <= kMaxFloor)) return Reason::fixed_form_out_of_range;
  if (!all_exact<S>(x.stiffness_n_per_m, f.stiffness_n_per_m) || !all_exact<S>(x.damping_ns_per_m, f.damping_ns_per_m) ||
      !exact<S>(x.cov_floor_m2, f.cov_floor_m2) || !exact<S>(x.force_cap_n, f.force_cap_n) ||
      !exact<S>(x.torque_step_cap_nm, f.torque_step_cap_nm) ||
      !exact<S>(x.phase_regularisation_ns, f.phase_regularisation_ns) ||
      !exact<S>(x.max_phase_rate_per_s, f.max_phase_rate_per_s) || x.cov_floor_q60 != q60_of(f.cov_floor_m2)) {
    return Reason::fixed_form_mismatch;
  }
  // The engine's own check (what configure applies): gains in range, the two floors one.
  if (GuideNumerics<fixed::Scalar, L>::validate(fixed_params_from_record(x, params_from_record(f))) != Status::ok) {
    return Reason::fixed_form_out_of_range;
  }
  return Reason::ok;
}

// ---- chain: each copy against the float records ----
template <int F>
bool chain_head_exact(const FixedChainHead& x, const ChainHead& f) noexcept {
  return all_exact<F>(x.tool_point_m, f.tool_point_m) && all_exact<F>(x.tool_rotation, f.tool_rotation) &&
         all_exact<F>(x.gravity_mps2, f.gravity_mps2);
}
template <int F>
bool joint_exact(const FixedJoint& x, const Joint& f) noexcept {
  return all_exact<F>(x.origin_rotation, f.origin_rotation) && all_exact<F>(x.origin_position, f.origin_position) &&
         all_exact<F>(x.axis, f.axis) && exact<F>(x.link_mass_kg, f.link_mass_kg) &&
         all_exact<F>(x.link_com_m, f.link_com_m);
}

// fixed::to_fixed_chain's bounds on the float chain, summed over the joints: each offset
// ≤ 4 m and mass ≤ 1000 kg (per joint), the reach ≤ 8 m and Σ m · reach · |g| ≤ 4096 Nm
// (at the end). The host checked them in double; float gets 2^−20 of slack (saturating
// sums, not undefined ones, are what lie beyond: docs/fixed-point.md).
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
// The covariance scale k fixed::to_fixed_model picks for a guide whose largest |C_e|
// entry is `max_cov_m2` (> 0): the largest k ≤ 15 with max · 4^(k+1) < ½ (exact in float:
// powers of two).
inline int cov_scale_for(float max_cov_m2) noexcept {
  int k = 0;
  float next = max_cov_m2 * 4.0f;  // max · 4^(k+1)
  while (k < fixed::ModelBounds::kMaxCovScale && next < 0.5f) {
    ++k;
    next *= 4.0f;
  }
  return k;
}

// A guide's head: its id and count the float guide's, its covariance scale the loader's
// for `max_cov_m2`, which must be > 0 and ≤ 1024 floors (`cov_limit_m2`).
inline Reason check_guide_head(const FixedGuideHead& x, std::uint16_t id, std::uint8_t count, float max_cov_m2,
                               float cov_limit_m2) noexcept {
  if (x.id != id || x.gaussian_count != count) return Reason::fixed_form_layout;
  if (!(max_cov_m2 > 0.0f && max_cov_m2 <= cov_limit_m2)) return Reason::fixed_form_out_of_range;
  if (x.cov_scale != cov_scale_for(max_cov_m2)) return Reason::fixed_form_mismatch;
  return Reason::ok;
}

// One Gaussian; `cov_unit` = 4^cov_scale (its covariances are stored in (2^−k m)²).
inline Reason check_gaussian(const FixedGaussian& x, const Gaussian& f, float cov_unit) noexcept {
  using B = fixed::ModelBounds;
  constexpr int U = fixed::kUnitFracBits;
  constexpr int P = fixed::kPoseFracBits;
  constexpr std::int32_t kHalf = std::int32_t{1} << (U - 1);  // ½ in Q1.30
  constexpr std::int64_t kLogCoef = limit_of<P>(B::kMaxLogCoef) - 1;  // the loader's |·| < 31
  constexpr std::int64_t kPosition = limit_of<P>(B::kMaxPosition);
  constexpr std::int64_t kSlope = limit_of<P>(B::kMaxSlope);
  constexpr std::int64_t kCovariance = limit_of<U>(B::kMaxCovariance);
  constexpr float kMaxInvVar = float_at_most(B::kMaxInvVarS);
  constexpr float kMinInvVar = float_at_least(1.0 / 65536.0);
  // Ranges first (the engine's arithmetic relies on them), then the words.
  if (x.inv_var_exponent < B::kMinInvVarExponent || x.inv_var_exponent > B::kMaxInvVarExponent ||
      x.inv_var_mantissa < kHalf || x.inv_var_mantissa >= 2 * kHalf || x.mean_s < -kHalf || x.mean_s > 3 * kHalf ||
      !within(x.log_coef, kLogCoef) || !all_within(x.mean_x, kPosition) || !all_within(x.slope, kSlope) ||
      !all_within(x.cond_cov, kCovariance) || !(f.inv_var_s <= kMaxInvVar && f.inv_var_s >= kMinInvVar)) {
    return Reason::fixed_form_out_of_range;
  }
  // 1/σ_S² as frexp splits it: a float's mantissa fits Q1.30 exactly.
  int exponent = 0;
  const float mantissa = std::frexp(f.inv_var_s, &exponent);
  if (x.inv_var_exponent != exponent || !exact<U>(x.inv_var_mantissa, mantissa) || !exact<U>(x.mean_s, f.mean_s) ||
      !agrees<P>(x.log_coef, f.log_prior + f.log_norm_s) || !all_exact<P>(x.mean_x, f.mean_x) ||
      !all_exact<P>(x.slope, f.slope)) {
    return Reason::fixed_form_mismatch;
  }
  // C_e · 4^k (exact in float), its upper triangle (the float C_e is exactly symmetric).
  for (int r = 0; r < 3; ++r) {
    for (int c = r; c < 3; ++c) {
      if (!exact<U>(x.cond_cov[upper_index(r, c)], f.cond_cov[static_cast<std::size_t>(3 * r + c)] * cov_unit)) {
        return Reason::fixed_form_mismatch;
      }
    }
  }
  return Reason::ok;
}

}  // namespace pvg::image::fixed_check
