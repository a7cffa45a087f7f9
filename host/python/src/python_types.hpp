// What the parts of the module share: the guide-set object, the bundled robot and the
// controller-parameters argument.
#pragma once

#include <pybind11/pybind11.h>

#include <string>

#include "pvg/guide/params.hpp"
#include "pvg/host/guide_set.hpp"

namespace pvg::python {

namespace py = pybind11;

// A trained or loaded guide set, and the training report when it came from train().
struct PyGuideSet {
  host::GuideSet set;
  std::string report_json;  // empty unless trained
};

// The bundled Panda-like arm (host/data/robots/panda_like.urdf in the source tree).
std::string default_urdf();

// ControllerParams' defaults, then `params`: None, a dict of the params-file fields, or
// the path of a params JSON file. Raises pvg.Error naming the field.
ControllerParams<double> controller_params(const py::object& params);

}  // namespace pvg::python
