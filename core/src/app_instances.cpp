// Explicit instantiations of the controller app for the firmware's scalars, so the
// library carries its code and the cross build compiles it for the target.
#include "pvg/app/controller_app.hpp"

namespace pvg::app {
template class ControllerApp<float, DefaultLimits>;
template class ControllerApp<double, DefaultLimits>;
}  // namespace pvg::app
