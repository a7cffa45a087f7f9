// Conversion of the canonical (double) model, parameters and chain into the fixed-point
// representations, once, at load. Uses double arithmetic (soft-float on an FPU-less
// part): never call it on the tick path. Each refusal is a LoadError naming the reason.
#pragma once

#include <cmath>
#include <cstdint>

#include "pvg/fixed/chain.hpp"
#include "pvg/fixed/model.hpp"
#include "pvg/fixed/params.hpp"
#include "pvg/gmr/model.hpp"

namespace pvg::fixed {

enum class LoadError : std::uint8_t {
  ok = 0,
  empty_model,               // a guide with no Gaussians
  too_many_gaussians,        // more Gaussians than the model type holds
  non_finite,                // a NaN or infinity in the input
  phase_mean_out_of_range,   // μ_S outside [−0.5, 1.5]
  phase_too_narrow,          // σ_S < 1/128 (1/σ_S² > 16384): the J_vm terms γ_e would overflow
  phase_too_wide,            // σ_S > 256 (1/σ_S² < 2^−16)
  log_weight_out_of_range,   // |log π − ½ log(2π σ_S²)| ≥ 31
  position_out_of_range,     // |μ_X| > 2 m on some axis
  slope_out_of_range,        // |Σ_XS/σ_S²| > 16 m/phase on some axis
  covariance_out_of_range,   // a conditional-covariance entry beyond 0.5 m², or all zero
  covariance_range_too_wide, // largest covariance / floor > 1024: the sharp direction
                             // would keep too few bits (docs/fixed-point.md)
  parameter_out_of_range,    // a controller parameter invalid (validate_params) or beyond
                             // Q13.18 (gains ≤ 8191), or the floor outside [1e−6, 0.1] m²
  chain_out_of_range,        // a chain length beyond 4 m, a mass beyond 1000 kg, or
                             // Σ m·reach·|g| beyond 4096 Nm (gravity torques would saturate)
};

constexpr const char* to_string(LoadError e) noexcept {
  switch (e) {
    case LoadError::ok: return "ok";
    case LoadError::empty_model: return "the guide has no Gaussians";
    case LoadError::too_many_gaussians: return "more Gaussians than the fixed-point model holds";
    case LoadError::non_finite: return "a value is NaN or infinite";
    case LoadError::phase_mean_out_of_range: return "a Gaussian's phase mean is outside [-0.5, 1.5]";
    case LoadError::phase_too_narrow: return "a Gaussian's phase std is below 1/128";
    case LoadError::phase_too_wide: return "a Gaussian's phase std is above 256";
    case LoadError::log_weight_out_of_range: return "a Gaussian's log prior + log normaliser is beyond +-31";
    case LoadError::position_out_of_range: return "a Gaussian's mean position is beyond 2 m";
    case LoadError::slope_out_of_range: return "a Gaussian's regression slope is beyond 16 m/phase";
    case LoadError::covariance_out_of_range: return "a conditional covariance entry is beyond 0.5 m^2 (or all are zero)";
    case LoadError::covariance_range_too_wide: return "the largest covariance exceeds 1024 times the covariance floor";
    case LoadError::parameter_out_of_range: return "a controller parameter is outside the fixed-point range";
    case LoadError::chain_out_of_range: return "the robot chain is too long or too heavy for the fixed-point range";
  }
  return "unknown load error";
}

// Largest ratio of a guide's largest covariance entry to the floor (see LoadError).
inline constexpr double kMaxCovarianceToFloor = 1024.0;

// `cov_floor_m2` is the floor the model will be evaluated with (ControllerParams).
template <int MaxGaussians>
LoadError to_fixed_model(const GmrModel<double, MaxGaussians>& in, double cov_floor_m2,
                         GuideModel<MaxGaussians>& out) noexcept {
  using B = ModelBounds;
  if (in.count < 1) return LoadError::empty_model;
  if (in.count > MaxGaussians) return LoadError::too_many_gaussians;
  double max_cov = 0;
  for (int e = 0; e < in.count; ++e) {
    const auto& g = in.components[static_cast<std::size_t>(e)];
    if (!std::isfinite(g.log_prior) || !std::isfinite(g.mean_s) || !std::isfinite(g.inv_var_s) ||
        !std::isfinite(g.log_norm_s) || !g.mean_x.allFinite() || !g.slope.allFinite() ||
        !g.cond_cov.allFinite()) {
      return LoadError::non_finite;
    }
    if (!(g.mean_s >= B::kMinPhaseMean && g.mean_s <= B::kMaxPhaseMean)) return LoadError::phase_mean_out_of_range;
    if (g.inv_var_s > B::kMaxInvVarS) return LoadError::phase_too_narrow;
    if (!(g.inv_var_s * 65536.0 >= 1.0)) return LoadError::phase_too_wide;
    if (!(std::fabs(g.log_prior + g.log_norm_s) < B::kMaxLogCoef)) return LoadError::log_weight_out_of_range;
    if (!(g.mean_x.cwiseAbs().maxCoeff() <= B::kMaxPosition)) return LoadError::position_out_of_range;
    if (!(g.slope.cwiseAbs().maxCoeff() <= B::kMaxSlope)) return LoadError::slope_out_of_range;
    const double c = g.cond_cov.cwiseAbs().maxCoeff();
    if (!(c <= B::kMaxCovariance)) return LoadError::covariance_out_of_range;
    max_cov = c > max_cov ? c : max_cov;
  }
  if (!(max_cov > 0)) return LoadError::covariance_out_of_range;
  if (!(cov_floor_m2 > 0) || max_cov / cov_floor_m2 > kMaxCovarianceToFloor) {
    return LoadError::covariance_range_too_wide;
  }
  // The guide unit 2^−k m: largest entry · 4^k in [1/8, 1/2).
  int k = 0;
  while (k < B::kMaxCovScale && max_cov * std::ldexp(1.0, 2 * (k + 1)) < 0.5) ++k;

  GuideModel<MaxGaussians> m;
  m.count = in.count;
  m.cov_scale = k;
  bool ok = true;
  for (int e = 0; e < in.count; ++e) {
    const auto& a = in.components[static_cast<std::size_t>(e)];
    auto& b = m.components[static_cast<std::size_t>(e)];
    b.mean_s = Unit::from_double(a.mean_s);
    int exponent = 0;
    const double mantissa = std::frexp(a.inv_var_s, &exponent);  // in [½, 1)
    b.inv_var_mantissa = Unit::from_double(mantissa);
    b.inv_var_exponent = exponent;
    if (b.inv_var_mantissa.raw() == (1 << kUnitFracBits)) {  // rounded up to 1: renormalise
      b.inv_var_mantissa = Unit::from_raw(1 << (kUnitFracBits - 1));
      ++b.inv_var_exponent;
    }
    b.log_coef = Pose::from_double(a.log_prior + a.log_norm_s);
    b.mean_x = fixed::from_double<kPoseFracBits>(a.mean_x, ok);
    b.slope = fixed::from_double<kPoseFracBits>(a.slope, ok);
    const Mat3<double> scaled = a.cond_cov * std::ldexp(1.0, 2 * k);
    const Mat3<Unit> cov = fixed::from_double<kUnitFracBits>(Mat3<double>(0.5 * (scaled + scaled.transpose())), ok);
    for (int r = 0; r < 3; ++r) {
      for (int c = r; c < 3; ++c) b.cond_cov[upper_index(r, c)] = cov(r, c);
    }
  }
  if (!ok) return LoadError::covariance_out_of_range;  // unreachable with the bounds above
  out = m;
  return LoadError::ok;
}

inline LoadError to_fixed_params(const ControllerParams<double>& in, Params& out) noexcept {
  if (validate_params(in) != Status::ok) return LoadError::parameter_out_of_range;
  if (!(in.cov_floor_m2 >= FixedParamRanges::kMinCovFloor && in.cov_floor_m2 <= FixedParamRanges::kMaxCovFloor)) {
    return LoadError::parameter_out_of_range;
  }
  bool ok = true;
  Params p;
  p.stiffness_n_per_m = fixed::from_double<kScalarFracBits>(in.stiffness_n_per_m, ok);
  p.damping_ns_per_m = fixed::from_double<kScalarFracBits>(in.damping_ns_per_m, ok);
  p.cov_floor_m2 = Scalar::from_double(in.cov_floor_m2);
  p.cov_floor_q60 = floor_to_q60(in.cov_floor_m2);
  p.force_cap_n = Scalar::from_double(in.force_cap_n);
  p.torque_step_cap_nm = Scalar::from_double(in.torque_step_cap_nm);
  p.phase_regularisation_ns = Scalar::from_double(in.phase_regularisation_ns);
  p.max_phase_rate_per_s = Scalar::from_double(in.max_phase_rate_per_s);
  p.tick_rate_hz = in.tick_rate_hz;
  p.default_mode = in.default_mode;
  if (!ok || validate_params<Scalar>(p) != Status::ok) return LoadError::parameter_out_of_range;
  out = p;
  return LoadError::ok;
}

template <int MaxDof>
LoadError to_fixed_chain(const ChainModel<double, MaxDof>& in, Chain<MaxDof>& out) noexcept {
  constexpr double kMaxLength = 4.0;      // [m] per offset
  constexpr double kMaxMass = 1000.0;     // [kg] per link
  constexpr double kMaxMoment = 4096.0;   // Σ m · reach · |g| [Nm]
  if (in.dof < 1 || in.dof > MaxDof) return LoadError::chain_out_of_range;
  double reach = in.tool_point_m.norm();
  double mass = 0;
  for (int i = 0; i < in.dof; ++i) {
    const auto& j = in.joints[static_cast<std::size_t>(i)];
    if (!j.origin_rotation.allFinite() || !j.origin_position.allFinite() || !j.axis.allFinite() ||
        !std::isfinite(j.link_mass_kg) || !j.link_com_m.allFinite()) {
      return LoadError::non_finite;
    }
    if (!(j.origin_position.norm() <= kMaxLength && j.link_com_m.norm() <= kMaxLength)) {
      return LoadError::chain_out_of_range;
    }
    if (!(j.link_mass_kg >= 0 && j.link_mass_kg <= kMaxMass)) return LoadError::chain_out_of_range;
    reach += j.origin_position.norm() + j.link_com_m.norm();
    mass += j.link_mass_kg;
  }
  if (!in.gravity_mps2.allFinite() || !in.tool_point_m.allFinite()) return LoadError::non_finite;
  if (!(reach <= 2 * kMaxLength) || !(mass * reach * in.gravity_mps2.norm() <= kMaxMoment)) {
    return LoadError::chain_out_of_range;
  }
  Chain<MaxDof> c;
  c.kinematics = convert_chain<Pose>(in);
  c.dynamics = convert_chain<Scalar>(in);
  c.dof = in.dof;
  out = c;
  return LoadError::ok;
}

}  // namespace pvg::fixed
