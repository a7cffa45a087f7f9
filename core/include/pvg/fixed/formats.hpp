// The Q formats of the fixed-point engine, one per kind of quantity, and the few
// mixed-format operations between them (each rounds once, at the end).
//
//   Scalar  Q13.18  the engine's scalar: forces [N], torques [Nm], gains, phase, weights,
//                   J_vm [m/phase], joint angles and rates; range ±8192, LSB 3.8e−6
//   Pose    Q5.26   positions [m], rotations, axes, velocities [m/s] of the chain and the
//                   rails; range ±32, LSB 1.5e−8 m
//   Unit    Q1.30   phase offsets, responsibilities β, exp results, covariances in a
//                   guide's own length unit; range ±2, LSB 9.3e−10
//   log-domain values (log-weights, Mahalanobis distances, log-determinants) are 64-bit
//   integers in Q31.32 (suffix _q32), so no Gaussian weight ever saturates.
// docs/fixed-point.md explains the choice and the error budget.
#pragma once

#include <cstdint>

#include "pvg/math/fixed_eigen.hpp"
#include "pvg/math/linalg.hpp"

namespace pvg::fixed {

inline constexpr int kScalarFracBits = 18;
inline constexpr int kPoseFracBits = 26;
inline constexpr int kUnitFracBits = 30;

using Scalar = Fixed<kScalarFracBits>;
using Pose = Fixed<kPoseFracBits>;
using Unit = Fixed<kUnitFracBits>;

// a·b and acc + a·b for 32-bit operands: one SMULL / SMLAL on ARMv7-M. Written out
// because GCC, having proved a saturated 64-bit value fits 32 bits, still multiplies its
// 64-bit form (three multiplies and the carries) instead of the 32-bit one.
inline std::int64_t mul_wide(std::int32_t a, std::int32_t b) noexcept {
#if defined(__arm__) && defined(__thumb2__)
  std::uint32_t lo, hi;
  asm("smull %0, %1, %2, %3" : "=r"(lo), "=r"(hi) : "r"(a), "r"(b));
  return static_cast<std::int64_t>((static_cast<std::uint64_t>(hi) << 32) | lo);
#else
  return static_cast<std::int64_t>(a) * b;
#endif
}
inline void mac_wide(std::int64_t& acc, std::int32_t a, std::int32_t b) noexcept {
#if defined(__arm__) && defined(__thumb2__)
  auto lo = static_cast<std::uint32_t>(acc);
  auto hi = static_cast<std::uint32_t>(static_cast<std::uint64_t>(acc) >> 32);
  asm("smlal %0, %1, %2, %3" : "+r"(lo), "+r"(hi) : "r"(a), "r"(b));
  acc = static_cast<std::int64_t>((static_cast<std::uint64_t>(hi) << 32) | lo);
#else
  acc += static_cast<std::int64_t>(a) * b;
#endif
}

// a + b saturated to the 32-bit range: an add and a branch on overflow, where a 64-bit
// sum and its saturation take six.
inline std::int32_t add_sat32(std::int32_t a, std::int32_t b) noexcept {
  std::int32_t r;
  if (__builtin_add_overflow(a, b, &r)) return b < 0 ? -2147483647 - 1 : 2147483647;
  return r;
}
// a − b saturated to ±(2^31 − 1) (symmetric, so |a − b| < 2^31 always).
inline std::int32_t sub_sat32(std::int32_t a, std::int32_t b) noexcept {
  std::int32_t r;
  if (__builtin_sub_overflow(a, b, &r)) return b > 0 ? -2147483647 : 2147483647;
  return r == (-2147483647 - 1) ? -2147483647 : r;
}

// v · 2^−shift rounded half up (shift ≥ 1, |v| < 2^62): two instructions fewer than
// round_shift's ties away from zero, for the intermediate sums of the tick, where the
// direction of an exact tie does not matter.
constexpr std::int64_t round_half_up(std::int64_t v, int shift) noexcept {
  return (v + (std::int64_t{1} << (shift - 1))) >> shift;
}

// Σ aᵢ·bᵢ rounded once into Fixed<To> (then saturated). Each product is kept with To+12
// fractional bits (exact to far below To's LSB); the 64-bit sum cannot overflow while
// Σ|aᵢ·bᵢ| stays below 2^20 times the range of Fixed<To>.
template <int To, int A, int B, int N>
Fixed<To> dot(const Eigen::Matrix<Fixed<A>, N, 1>& a, const Eigen::Matrix<Fixed<B>, N, 1>& b,
              int count = N) noexcept {
  constexpr int kKeep = (A + B < To + 12) ? A + B : To + 12;
  std::int64_t acc = 0;
  for (int i = 0; i < count; ++i) {
    acc += fixed_detail::round_shift(static_cast<std::int64_t>(a(i).raw()) * b(i).raw(), A + B - kKeep);
  }
  return Fixed<To>::from_raw(fixed_detail::shift_to_raw(acc, kKeep - To));
}

// M·v with every row a dot() (one rounding per element).
template <int To, int A, int B>
Vec3<Fixed<To>> mat_vec(const Mat3<Fixed<A>>& m, const Vec3<Fixed<B>>& v) noexcept {
  Vec3<Fixed<To>> out;
  for (int r = 0; r < 3; ++r) out(r) = dot<To>(Vec3<Fixed<A>>(m.row(r).transpose()), v);
  return out;
}

template <int To, int From, int Rows, int Cols>
Eigen::Matrix<Fixed<To>, Rows, Cols> cast(const Eigen::Matrix<Fixed<From>, Rows, Cols>& m) noexcept {
  Eigen::Matrix<Fixed<To>, Rows, Cols> out;
  for (int r = 0; r < Rows; ++r) {
    for (int c = 0; c < Cols; ++c) out(r, c) = fixed_cast<To>(m(r, c));
  }
  return out;
}

// Load-time conversion of a double matrix; `ok` becomes false if a value saturated.
template <int To, int Rows, int Cols>
Eigen::Matrix<Fixed<To>, Rows, Cols> from_double(const Eigen::Matrix<double, Rows, Cols>& m, bool& ok) noexcept {
  Eigen::Matrix<Fixed<To>, Rows, Cols> out;
  const double limit = Fixed<To>::max().to_double();
  for (int r = 0; r < Rows; ++r) {
    for (int c = 0; c < Cols; ++c) {
      const double v = m(r, c);
      if (!(v < limit && v > -limit)) ok = false;
      out(r, c) = Fixed<To>::from_double(v);
    }
  }
  return out;
}

}  // namespace pvg::fixed
