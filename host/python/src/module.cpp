// `pvg._core`: the C++ side of `import pvg` (docs/python.md).
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "pvg/host/train/error.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_core, m) {
  m.doc() = "pvg's host libraries and core, for Python (the package `pvg` wraps this module)";
  m.attr("__version__") = PVG_VERSION;
  m.attr("data_dir") = PVG_DATA_DIR;  // the bundled demonstrations, guides and robots (source tree)

  static py::exception<pvg::python::Error> error(m, "Error", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const pvg::python::Error& e) {
      error(e.what());
    } catch (const pvg::host::train::TrainError& e) {
      error(e.what());
    }
  });

  pvg::python::bind_guides(m);
  pvg::python::bind_image(m);
  pvg::python::bind_engine(m);
  pvg::python::bind_logs(m);
}
