// The parts of `pvg._core` (module.cpp puts them together), one file each:
//   guides.cpp  GuideSet (JSON load/save, GMR evaluation) and train()
//   image.cpp   pack() and inspect()
//   engine.cpp  Engine: the core's tick in float, double or fixed point
//   logs.cpp    read_candump() and read_sim_log()
// Every error the C++ side reports (a message naming the file, line, field or option)
// is raised as pvg.Error with that message unchanged.
#pragma once

#include <pybind11/pybind11.h>

#include <stdexcept>
#include <string>

namespace pvg::python {

namespace py = pybind11;

// Raised as pvg.Error (a ValueError) with the message as given.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// Throws Error(message) unless it is empty: the host libraries' "" = success.
inline void check(const std::string& message) {
  if (!message.empty()) throw Error(message);
}

void bind_guides(py::module_& m);
void bind_image(py::module_& m);
void bind_engine(py::module_& m);
void bind_logs(py::module_& m);

}  // namespace pvg::python
