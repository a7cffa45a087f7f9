// A guide's GMR model in the fixed-point formats (the fixed counterpart of
// pvg/gmr/model.hpp), made once at load by to_fixed_model() (load.hpp).
//
// Where the precision goes:
//   * μ_S is in Q1.30 and 1/σ_S² is a Q1.30 mantissa with a power-of-two exponent (like a
//     float: 31 significant bits whatever σ_S), so the log-weight −½(s−μ_S)²/σ_S² is exact
//     to ~1e−9 relative; log π + log-normaliser is one Q5.26 constant;
//   * positions and slopes are in Pose (Q5.26, 15 nm);
//   * the conditional covariances are stored in the guide's own length unit 2^−k m, chosen
//     so the largest entry is in [1/8, 1/2): a 2 mm guide keeps as many significant bits as
//     a 10 cm one (a plain Q format would keep 4e−6 m² at a few LSB).
#pragma once

#include <array>

#include "pvg/fixed/formats.hpp"
#include "pvg/gmr/table.hpp"

namespace pvg::fixed {

// Representable ranges; to_fixed_model() refuses a model outside them (LoadError).
struct ModelBounds {
  static constexpr double kMinPhaseMean = -0.5;   // μ_S [phase]
  static constexpr double kMaxPhaseMean = 1.5;
  static constexpr double kMaxInvVarS = 16384.0;  // 1/σ_S² [1/phase²]: σ_S ≥ 1/128
  static constexpr double kMaxLogCoef = 31.0;     // |log π − ½ log(2π σ_S²)|
  static constexpr double kMaxPosition = 2.0;     // |μ_X| per axis [m] (keeps |x_r − μ| < 4 m)
  static constexpr double kMaxSlope = 16.0;       // |Σ_XS/σ_S²| per axis [m/phase]
  static constexpr double kMaxCovariance = 0.5;   // |C_e| entries [m²] (σ ≤ 0.7 m)
  static constexpr int kMaxCovScale = 15;         // guide unit ≥ 2^−15 m
  static constexpr int kMinInvVarExponent = -16;  // 1/σ_S² ≥ 2^−17 (σ_S ≤ 362)
  static constexpr int kMaxInvVarExponent = 15;   // 1/σ_S² < 2^15
};

struct Gaussian {
  Unit mean_s{};                         // μ_S [phase]
  Unit inv_var_mantissa{};               // 1/σ_S² = mantissa · 2^exponent [1/phase²],
  int inv_var_exponent = 0;              //   mantissa in [½, 1)
  Pose log_coef{};                       // log π_e − ½ log(2π σ_S²)
  Vec3<Pose> mean_x{Vec3<Pose>::Zero()};  // μ_X [m]
  Vec3<Pose> slope{Vec3<Pose>::Zero()};   // Σ_XS / σ_S² [m/phase]
  // C_e · 4^cov_scale [m² in guide units], its upper triangle (upper_index: xx, xy, xz,
  // yy, yz, zz): the loader makes C_e exactly symmetric, and the rail reads no more.
  std::array<Unit, 6> cond_cov{};
};

template <int MaxGaussians>
struct GuideModel {
  std::array<Gaussian, MaxGaussians> components{};
  int count = 0;      // Gaussians in use, 1..MaxGaussians
  int cov_scale = 0;  // k: covariances are stored in units of (2^−k m)², 0..kMaxCovScale
};

}  // namespace pvg::fixed
