// Fixed-size linear algebra types for the core, and the few operations it needs
// written out so they run on any scalar (including fixed point) without Eigen's
// decompositions. Eigen comes in through this header only.
#pragma once

#include <Eigen/Core>

#include "pvg/math/scalar.hpp"

namespace pvg {

template <typename S>
using Vec3 = Eigen::Matrix<S, 3, 1>;
template <typename S>
using Mat3 = Eigen::Matrix<S, 3, 3>;
template <typename S, int N>
using VecN = Eigen::Matrix<S, N, 1>;

template <typename S>
Vec3<S> cross(const Vec3<S>& a, const Vec3<S>& b) noexcept {
  return Vec3<S>(a.y() * b.z() - a.z() * b.y(), a.z() * b.x() - a.x() * b.z(),
                 a.x() * b.y() - a.y() * b.x());
}

template <typename S>
bool all_finite(const Vec3<S>& v) noexcept {
  return math::is_finite(v.x()) && math::is_finite(v.y()) && math::is_finite(v.z());
}

// Cholesky factor of a symmetric 3x3 matrix, A = L Lᵀ. Fixed work; reports failure
// (a pivot ≤ min_pivot) instead of returning NaN, so the caller can degrade safely.
template <typename S>
struct Cholesky3 {
  Mat3<S> lower = Mat3<S>::Zero();
  bool ok = false;

  static Cholesky3 factor(const Mat3<S>& a, S min_pivot) noexcept {
    Cholesky3 c;
    Mat3<S>& l = c.lower;
    const S d0 = a(0, 0);
    if (!(min_pivot < d0)) return c;
    l(0, 0) = math::sqrt(d0);
    const S inv0 = math::reciprocal(l(0, 0));
    l(1, 0) = a(1, 0) * inv0;
    l(2, 0) = a(2, 0) * inv0;
    const S d1 = a(1, 1) - l(1, 0) * l(1, 0);
    if (!(min_pivot < d1)) return c;
    l(1, 1) = math::sqrt(d1);
    l(2, 1) = (a(2, 1) - l(2, 0) * l(1, 0)) * math::reciprocal(l(1, 1));
    const S d2 = a(2, 2) - l(2, 0) * l(2, 0) - l(2, 1) * l(2, 1);
    if (!(min_pivot < d2)) return c;
    l(2, 2) = math::sqrt(d2);
    c.ok = true;
    return c;
  }

  // y = L⁻¹ b (forward substitution); |y|² is the Mahalanobis distance bᵀA⁻¹b.
  Vec3<S> solve_lower(const Vec3<S>& b) const noexcept {
    Vec3<S> y;
    y(0) = b(0) / lower(0, 0);
    y(1) = (b(1) - lower(1, 0) * y(0)) / lower(1, 1);
    y(2) = (b(2) - lower(2, 0) * y(0) - lower(2, 1) * y(1)) / lower(2, 2);
    return y;
  }

  // log det A = 2 log(L₀₀ L₁₁ L₂₂): one log, not three. For the engine's Σ_vm the product
  // stays far inside float's range: each L_ii² ≥ λ_min ≥ the covariance floor ≥ 10⁻⁸ m²
  // (ParamRanges) and Σ_vm's entries are ≤ ~1.1 m² (image ranges), so 10⁻¹² … 10.
  S log_det() const noexcept { return math::cst<S>(2.0) * math::log(sqrt_det()); }
  // √det A = L₀₀ L₁₁ L₂₂, whose log log_det() doubles (blend_weights takes it so, in pairs).
  S sqrt_det() const noexcept { return lower(0, 0) * lower(1, 1) * lower(2, 2); }
};

}  // namespace pvg
