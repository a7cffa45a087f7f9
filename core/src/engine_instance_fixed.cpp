// Explicit instantiation of the fixed-point engine (the scalar of FPU-less parts such as
// the Cortex-M3). Kept apart from the floating-point instances so a Cortex-M3 library
// contains no float or double engine (tools/check_soft_float.sh checks the tick path).
#include "pvg/fixed/engine.hpp"

namespace pvg {
template class GuideEngine<fixed::Scalar, DefaultLimits>;
}  // namespace pvg
