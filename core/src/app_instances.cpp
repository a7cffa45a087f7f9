// Explicit instantiations of the controller app for the firmware's scalars, so the
// library carries its code and the cross build compiles it for the target. (A Cortex-M3
// library leaves this file out; its firmware instantiates the fixed-point app itself.)
#include "pvg/app/controller_app.hpp"
#include "pvg/app/image_boot.hpp"
#include "pvg/fixed/engine.hpp"

namespace pvg::app {
template class ControllerApp<float, DefaultLimits>;
template class ControllerApp<double, DefaultLimits>;
template class ControllerApp<fixed::Scalar, DefaultLimits>;
}  // namespace pvg::app

namespace pvg::app {
// The board's boot path: the app's engine configured from the newest valid image.
template BootResult ImageBoot<DefaultLimits>::load<float>(GuideEngine<float, DefaultLimits>&) noexcept;
template BootResult ImageBoot<DefaultLimits>::load<fixed::Scalar>(GuideEngine<fixed::Scalar, DefaultLimits>&) noexcept;
static_assert(EngineLoader<ImageBoot<DefaultLimits>, GuideEngine<float, DefaultLimits>>);
static_assert(EngineLoader<ImageBoot<DefaultLimits>, GuideEngine<fixed::Scalar, DefaultLimits>>);
}  // namespace pvg::app
