// The numeric sanity an image's content must have, beyond the controller ranges of
// ParamRanges (pvg/guide/params.hpp). All checks run in float32, the scalar the
// image stores, so the verdict is the one the M4F reaches.
#pragma once

#include <array>

#include "pvg/math/linalg.hpp"

namespace pvg::image {

struct ImageRanges {
  // Chain.
  static constexpr double kMaxLengthM = 10.0;          // |coordinate| of origins, tool point, centres of mass [m]
  static constexpr double kMaxLinkMassKg = 100.0;      // per link [kg]; ≥ 0
  static constexpr double kMaxGravityMps2 = 20.0;      // |g| [m/s²]
  static constexpr double kUnitTolerance = 1e-4;       // | |axis|² − 1 |, |RᵀR − I| entries, |det R − 1|
  // Gaussians.
  static constexpr double kMinMeanPhase = -1.0;        // μ_S [phase]; the phase runs over [0, 1]
  static constexpr double kMaxMeanPhase = 2.0;
  static constexpr double kMaxInvPhaseVariance = 1.01e8;  // 1/σ_S²: σ_S² ≥ 1e-8 as training enforces, + rounding
  static constexpr double kMaxSlope = 1e3;             // |Σ_XS/σ_S²| entries [m/phase]
  static constexpr double kMaxCovarianceM2 = 1.0;      // |C_e| entries [m²]
  static constexpr double kNormaliserTolerance = 1e-4;  // |log_norm_s − ½ log(1/(2π σ_S²))|
  static constexpr double kPriorSumTolerance = 1e-5;   // |Σ π_e − 1|, summed in float32
  static constexpr double kMaxConditionNumber = 1e6;   // λ_max/λ_min of C_e, eigenvalues in float32
};

// Eigenvalues of a symmetric 3×3 matrix by cyclic Jacobi rotations: only +, ×, /, √,
// so it runs on any scalar; accurate in the relative sense for positive definite
// matrices, which is what a condition-number test needs. Bounded work: at most
// kSweeps sweeps of 3 rotations.
template <typename S>
std::array<S, 3> symmetric_eigenvalues(Mat3<S> a) noexcept {
  constexpr int kSweeps = 12;
  constexpr int kPairs[3][2] = {{0, 1}, {0, 2}, {1, 2}};
  for (int sweep = 0; sweep < kSweeps; ++sweep) {
    if (a(0, 1) == S(0) && a(0, 2) == S(0) && a(1, 2) == S(0)) break;
    for (const auto& pq : kPairs) {
      const int p = pq[0], q = pq[1], r = 3 - p - q;
      const S apq = a(p, q);
      if (apq == S(0)) continue;
      // Rotation angle φ that zeroes a(p, q): θ = cot 2φ, t = tan φ (the smaller root).
      const S theta = (a(q, q) - a(p, p)) / (S(2) * apq);
      const S abs_theta = math::abs(theta);
      S t;
      if (abs_theta > math::cst<S>(1e15)) {
        t = S(1) / (S(2) * theta);  // θ² would overflow; t ≈ 1/(2θ)
      } else {
        t = S(1) / (abs_theta + math::sqrt(theta * theta + S(1)));
        if (theta < S(0)) t = -t;
      }
      const S c = S(1) / math::sqrt(t * t + S(1));
      const S s = t * c;
      const S arp = a(r, p), arq = a(r, q);
      a(p, p) -= t * apq;
      a(q, q) += t * apq;
      a(p, q) = a(q, p) = S(0);
      a(r, p) = a(p, r) = c * arp - s * arq;
      a(r, q) = a(q, r) = s * arp + c * arq;
    }
  }
  return {a(0, 0), a(1, 1), a(2, 2)};
}

}  // namespace pvg::image
