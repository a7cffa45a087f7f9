// Controller parameters: what an image's controller section carries. Ranges are
// checked by validate_params(); the defaults are the ones a fresh image gets.
#pragma once

#include <cstdint>

#include "pvg/guide/mode.hpp"
#include "pvg/math/linalg.hpp"
#include "pvg/status.hpp"

namespace pvg {

template <typename S>
struct ControllerParams {
  Mat3<S> stiffness_n_per_m{Mat3<S>::Identity() * math::cst<S>(400.0)};  // K, symmetric PD
  Mat3<S> damping_ns_per_m{Mat3<S>::Identity() * math::cst<S>(40.0)};    // B, symmetric PD
  S cov_floor_m2{math::cst<S>(2.5e-5)};        // added to Σ_vm: no guide sharper than 5 mm
  S force_cap_n{math::cst<S>(50.0)};           // |F_res| ≤ cap (ISO/TS 15066 hand: 140 N)
  S torque_step_cap_nm{math::cst<S>(1.0)};     // per joint, per tick (1000 Nm/s at 1 kHz)
  S phase_regularisation_ns{math::cst<S>(1e-3)};  // λ in ṡ = Jᵀ(...)/(JᵀBJ + λ) [N s]
  S max_phase_rate_per_s{math::cst<S>(5.0)};   // |ṡ| bound [1/s]
  std::uint32_t tick_rate_hz{1000};
  GuideMode default_mode{GuideMode::hard};
  // Intermittent feedback loss (app/loss_window.hpp): latch when more than
  // `loss_window_missing` of the last `loss_window_cycles` running cycles missed feedback;
  // both 0: the board's window (by default derived from its consecutive-loss latch).
  std::uint8_t loss_window_cycles{0};
  std::uint8_t loss_window_missing{0};
};

// Both 0, or 1 ≤ missing < cycles.
template <typename S>
constexpr bool loss_window_valid(const ControllerParams<S>& p) noexcept {
  if (p.loss_window_cycles == 0 && p.loss_window_missing == 0) return true;
  return p.loss_window_missing >= 1 && p.loss_window_missing < p.loss_window_cycles;
}

// Documented ranges (also what the image validator enforces).
struct ParamRanges {
  static constexpr double kMinGain = 0.0;           // K, B diagonals > 0
  static constexpr double kMaxStiffness = 5000.0;   // [N/m]
  static constexpr double kMaxDamping = 500.0;      // [N s/m]
  static constexpr double kMinCovFloor = 1e-8;      // [m²] (0.1 mm)
  static constexpr double kMaxCovFloor = 1e-1;      // [m²]
  static constexpr double kMaxForceCap = 150.0;     // [N]
  static constexpr double kMaxTorqueStep = 10.0;    // [Nm per tick]
  static constexpr std::uint32_t kMinTickRate = 100;    // [Hz]
  static constexpr std::uint32_t kMaxTickRate = 10000;  // [Hz]
};

namespace detail {
// Bounds come in as S, converted from the constexpr ranges where the call is written
// (folded at compile time), so no double arithmetic runs on a board.
template <typename S>
bool in_open_closed(S v, S lo, S hi) noexcept {
  return math::is_finite(v) && lo < v && !(hi < v);
}
template <typename S>
bool symmetric_with_positive_diagonal(const Mat3<S>& m, S max_diag) noexcept {
  for (int i = 0; i < 3; ++i) {
    if (!in_open_closed(m(i, i), math::cst<S>(ParamRanges::kMinGain), max_diag)) return false;
    for (int j = 0; j < 3; ++j) {
      if (!math::is_finite(m(i, j)) || !(m(i, j) == m(j, i))) return false;
    }
  }
  // Positive definite: a Cholesky factor exists.
  return Cholesky3<S>::factor(m, S(0)).ok;
}
}  // namespace detail

template <typename S>
Status validate_params(const ControllerParams<S>& p) noexcept {
  using detail::in_open_closed;
  const auto c = [](double v) { return math::cst<S>(v); };
  if (!detail::symmetric_with_positive_diagonal(p.stiffness_n_per_m, c(ParamRanges::kMaxStiffness)) ||
      !detail::symmetric_with_positive_diagonal(p.damping_ns_per_m, c(ParamRanges::kMaxDamping)) ||
      !in_open_closed(p.cov_floor_m2, c(ParamRanges::kMinCovFloor), c(ParamRanges::kMaxCovFloor)) ||
      !in_open_closed(p.force_cap_n, c(0.0), c(ParamRanges::kMaxForceCap)) ||
      !in_open_closed(p.torque_step_cap_nm, c(0.0), c(ParamRanges::kMaxTorqueStep)) ||
      !in_open_closed(p.phase_regularisation_ns, c(0.0), c(1e3)) ||
      !in_open_closed(p.max_phase_rate_per_s, c(0.0), c(1e3)) ||
      p.tick_rate_hz < ParamRanges::kMinTickRate || p.tick_rate_hz > ParamRanges::kMaxTickRate ||
      static_cast<std::uint8_t>(p.default_mode) > static_cast<std::uint8_t>(GuideMode::hard) || !loss_window_valid(p)) {
    return Status::invalid_parameter;
  }
  return Status::ok;
}

template <typename To, typename From>
ControllerParams<To> convert_params(const ControllerParams<From>& in) noexcept {
  const auto c = [](From v) { return math::cst<To>(math::to_double(v)); };
  ControllerParams<To> out;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      out.stiffness_n_per_m(i, j) = c(in.stiffness_n_per_m(i, j));
      out.damping_ns_per_m(i, j) = c(in.damping_ns_per_m(i, j));
    }
  }
  out.cov_floor_m2 = c(in.cov_floor_m2);
  out.force_cap_n = c(in.force_cap_n);
  out.torque_step_cap_nm = c(in.torque_step_cap_nm);
  out.phase_regularisation_ns = c(in.phase_regularisation_ns);
  out.max_phase_rate_per_s = c(in.max_phase_rate_per_s);
  out.tick_rate_hz = in.tick_rate_hz;
  out.default_mode = in.default_mode;
  out.loss_window_cycles = in.loss_window_cycles;
  out.loss_window_missing = in.loss_window_missing;
  return out;
}

}  // namespace pvg
