// Controller parameters for the fixed-point engine: the common ones in the engine's
// scalar, plus the covariance floor at full precision. The floor sets the sharpest a
// guide can be; in Q13.18 the default 2.5e−5 m² would be 6.55 LSB (a 2 % error of the
// guides' width), so the likelihood uses this 64-bit copy instead.
#pragma once

#include <cstdint>

#include "pvg/fixed/formats.hpp"
#include "pvg/guide/params.hpp"

namespace pvg::fixed {

inline constexpr int kFloorFracBits = 60;  // cov_floor_q60: [m²] in Q3.60

constexpr std::int64_t floor_to_q60(double floor_m2) noexcept {
  return static_cast<std::int64_t>(floor_m2 * 1152921504606846976.0 + 0.5);  // · 2^60
}

struct Params : ControllerParams<Scalar> {
  // cov_floor_m2 at full precision; to_fixed_params() sets both from the same double.
  std::int64_t cov_floor_q60 = floor_to_q60(2.5e-5);
};

// The fixed engine accepts floors from 1 mm² ... its own limit is tighter than
// ParamRanges::kMinCovFloor because d (in σ units) must stay below 2048 in the 1 m
// workspace and the covariance range per guide must fit 30 bits (docs/fixed-point.md).
struct FixedParamRanges {
  static constexpr double kMinCovFloor = 1e-6;  // [m²] (σ ≥ 1 mm)
  static constexpr double kMaxCovFloor = 1e-1;  // [m²], as ParamRanges
};

}  // namespace pvg::fixed
