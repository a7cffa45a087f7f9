// GuideNumerics for the fixed-point engine scalar (pvg/guide/numerics.hpp): the model,
// parameter and chain representations of this folder and the fixed-point versions of
// each step. GuideEngine<fixed::Scalar, L> then runs the one generic algorithm on them.
#pragma once

#include <array>
#include <cstdint>

#include "pvg/fixed/cart.hpp"
#include "pvg/fixed/chain.hpp"
#include "pvg/fixed/gmr.hpp"
#include "pvg/fixed/likelihood.hpp"
#include "pvg/fixed/model.hpp"
#include "pvg/fixed/params.hpp"
#include "pvg/guide/numerics.hpp"

namespace pvg {

template <typename L>
struct GuideNumerics<fixed::Scalar, L> {
  using S = fixed::Scalar;
  static constexpr int kMaxGaussians = L::kMaxGaussians;
  static constexpr int kMaxDof = L::kMaxDof;

  using Model = fixed::GuideModel<kMaxGaussians>;
  using Source = Model;  // fixed::to_fixed_model has made it in the tick's form already
  using Params = fixed::Params;
  using Chain = fixed::Chain<kMaxDof>;
  using Arm = fixed::Arm<kMaxDof>;
  using Rail = fixed::Rail;
  using Likelihood = fixed::Likelihood;
  using JointVector = VecN<S, kMaxDof>;
  using Phase = fixed::Unit;  // Q1.30: the carts' phases integrate without drift
  using Step = fixed::CartStep;

  static Phase to_phase(S s) noexcept { return fixed_cast<fixed::kUnitFracBits>(s); }
  static S from_phase(Phase s) noexcept { return fixed_cast<fixed::kScalarFracBits>(s); }

  // validate_params, plus the precise floor: within the fixed range and equal to
  // cov_floor_m2 to within its rounding.
  static Status validate(const Params& params) noexcept {
    if (const Status s = validate_params<S>(params); s != Status::ok) return s;
    constexpr std::int64_t kMin = fixed::floor_to_q60(fixed::FixedParamRanges::kMinCovFloor);
    constexpr std::int64_t kMax = fixed::floor_to_q60(fixed::FixedParamRanges::kMaxCovFloor);
    const std::int64_t f = params.cov_floor_q60;
    if (f < kMin || f > kMax) return Status::invalid_parameter;
    const std::int64_t coarse = static_cast<std::int64_t>(params.cov_floor_m2.raw())
                                << (fixed::kFloorFracBits - fixed::kScalarFracBits);
    const std::int64_t tolerance = std::int64_t{1} << (fixed::kFloorFracBits - fixed::kScalarFracBits - 1);
    if (f - coarse > tolerance || coarse - f > tolerance) return Status::invalid_parameter;
    return Status::ok;
  }

  // 1/f rounded in Q13.18, by integer division (no floating point at configure).
  static S tick_period_s(std::uint32_t tick_rate_hz) noexcept {
    const std::uint32_t one = std::uint32_t{1} << fixed::kScalarFracBits;
    return S::from_raw(static_cast<std::int32_t>((one + tick_rate_hz / 2) / tick_rate_hz));
  }

  static void compile(const Source& source, Model& out) noexcept { out = source; }

  // Structural checks of a model made by fixed::to_fixed_model (which checks the ranges).
  static Status check_model(const Model& model) noexcept {
    if (model.count < 1) return Status::empty_guide;
    if (model.count > kMaxGaussians) return Status::too_many_gaussians;
    if (model.cov_scale < 0 || model.cov_scale > fixed::ModelBounds::kMaxCovScale) {
      return Status::invalid_parameter;
    }
    constexpr std::int32_t kHalf = std::int32_t{1} << (fixed::kUnitFracBits - 1);
    constexpr auto kMinMean = fixed::Unit::from_double(fixed::ModelBounds::kMinPhaseMean);
    constexpr auto kMaxMean = fixed::Unit::from_double(fixed::ModelBounds::kMaxPhaseMean);
    for (int e = 0; e < model.count; ++e) {
      const auto& g = model.components[static_cast<std::size_t>(e)];
      // 1/σ_S² = m·2^e with m in [½, 1) and e in range (to_fixed_model checks the finer bounds).
      if (g.inv_var_mantissa.raw() < kHalf || g.inv_var_exponent < fixed::ModelBounds::kMinInvVarExponent ||
          g.inv_var_exponent > fixed::ModelBounds::kMaxInvVarExponent) {
        return Status::invalid_parameter;
      }
      if (g.mean_s < kMinMean || kMaxMean < g.mean_s) return Status::invalid_parameter;
      // The rail's 32-bit conditional means rely on |a_e| ≤ kMaxSlope and |μ_X| ≤ kMaxPosition.
      constexpr auto kMaxSlope = fixed::Pose::from_double(fixed::ModelBounds::kMaxSlope);
      constexpr auto kMaxPosition = fixed::Pose::from_double(fixed::ModelBounds::kMaxPosition);
      for (int a = 0; a < 3; ++a) {
        if (kMaxSlope < abs(g.slope(a)) || kMaxPosition < abs(g.mean_x(a))) return Status::invalid_parameter;
      }
    }
    return Status::ok;
  }

  static Arm arm_state(const Chain& chain, const JointVector& q_rad, const JointVector& qd_radps) noexcept {
    return fixed::arm_state(chain, q_rad, qd_radps);
  }

  static Rail rail(const Model& model, Phase phase, const Params& params) noexcept {
    return fixed::evaluate_rail(model, phase, params.cov_floor_q60);
  }

  // The tick period is taken from params.tick_rate_hz exactly (see fixed/cart.hpp).
  static Step step(const Rail& rail, Phase phase, const Arm& arm, const Params& params, S /*dt_s*/) noexcept {
    return fixed::step_cart(rail, phase, arm.hand_position_m, arm.hand_velocity_mps, params);
  }

  // |x_r − μ_vm(s)|² in Pose units squared (comparable between phases, not converted): each
  // axis' difference saturated at ±2^30 so the sum of the three squares fits in 63 bits.
  static std::int64_t rail_distance_sq(const Rail& rail, const Arm& arm) noexcept {
    constexpr std::int64_t kMax = std::int64_t{1} << 30;
    std::int64_t sum = 0;
    for (int a = 0; a < 3; ++a) {
      std::int64_t d = std::int64_t{arm.hand_position_m[a].raw()} - std::int64_t{rail.mean_m[a].raw()};
      d = d > kMax ? kMax : (d < -kMax ? -kMax : d);
      sum += d * d;
    }
    return sum;
  }

  static Likelihood likelihood(const Rail& rail, const Arm& arm) noexcept {
    return fixed::likelihood(rail, arm.hand_position_m);
  }

  template <int MaxGuides>
  static std::array<S, MaxGuides> weights(const std::array<Likelihood, MaxGuides>& lik, int guide_count,
                                          GuideMode mode) noexcept {
    return fixed::blend_weights<MaxGuides>(lik, guide_count, mode);
  }

  static Vec3<S> cap(const Vec3<S>& force_n, S cap_n, TickFaults& faults) noexcept {
    return fixed::cap_force(force_n, cap_n, faults);
  }
};

}  // namespace pvg
