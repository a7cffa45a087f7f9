// Eigen support for Fixed<F>: NumTraits so fixed-size Eigen matrices of it work (the
// core only uses fixed-size matrices, coefficient-wise and product expressions).
// Include this, not <Eigen/Core> alone, wherever Eigen meets a Fixed scalar.
#pragma once

#include <Eigen/Core>

#include "pvg/math/fixed_math.hpp"

namespace Eigen {

template <int F>
struct NumTraits<pvg::Fixed<F>> : GenericNumTraits<pvg::Fixed<F>> {
  using Real = pvg::Fixed<F>;
  using NonInteger = pvg::Fixed<F>;
  using Literal = pvg::Fixed<F>;
  using Nested = pvg::Fixed<F>;
  enum {
    IsComplex = 0,
    IsInteger = 0,  // it models real numbers; integer-only Eigen paths must not apply
    IsSigned = 1,
    RequireInitialization = 0,  // trivially constructible, like double
    ReadCost = 1,
    AddCost = 2,  // add + saturate
    MulCost = 4,  // 64-bit multiply + round + saturate
  };
  static constexpr Real epsilon() noexcept { return Real::epsilon(); }
  static constexpr Real dummy_precision() noexcept { return Real::from_raw(1 << (F / 2)); }  // √LSB
  static constexpr Real highest() noexcept { return Real::max(); }
  static constexpr Real lowest() noexcept { return Real::lowest(); }
  static constexpr int digits10() noexcept { return 9; }
  static constexpr int digits() noexcept { return 31; }
};

}  // namespace Eigen
