// pack() and inspect(): the image writer and the image inspector (host/image), the same
// code as `pvg pack` and `pvg inspect --json`.
#include <pybind11/stl.h>

#include <optional>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "pvg/host/guide_set.hpp"
#include "pvg/host/image_inspect.hpp"
#include "pvg/host/image_writer.hpp"
#include "pvg/host/params_json.hpp"
#include "python_types.hpp"

namespace pvg::python {
namespace {

// Parameters: ControllerParams' defaults, then a JSON file (a path) or a dict of the same
// fields (docs/image-format.md, "Controller parameters file").
ControllerParams<double> params_from(const py::object& params) {
  ControllerParams<double> p;
  if (params.is_none()) return p;
  if (py::isinstance<py::dict>(params)) {
    const std::string text = py::cast<std::string>(py::module_::import("json").attr("dumps")(params));
    check(host::parse_params_json(text, "params", p));
  } else {
    check(host::read_params_json(py::cast<std::string>(py::str(params)), p));
  }
  return p;
}

py::bytes pack(const PyGuideSet& guides, const std::string& urdf, const py::object& params,
               std::optional<std::uint32_t> sequence, std::optional<std::uint64_t> created_unix_s,
               const std::string& root, const std::string& tip, bool board_check) {
  host::PackOptions options;
  options.params = params_from(params);
  options.sequence = sequence;
  options.created_unix_s = created_unix_s;
  options.guides_source = "the guide set";
  options.board_check = board_check;
  host::RobotSource robot{urdf.empty() ? default_urdf() : urdf, root, tip};
  std::vector<std::uint8_t> image;
  check(host::build_image(guides.set, robot, options, image));
  return py::bytes(reinterpret_cast<const char*>(image.data()), image.size());
}

py::object inspect(const py::bytes& image, const std::string& source) {
  const std::string_view bytes = image;
  const host::ImageReport report =
      host::inspect_image({reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()});
  return py::module_::import("json").attr("loads")(host::report_json(report, source));
}

}  // namespace

std::string default_urdf() { return std::string(PVG_DATA_DIR) + "/robots/panda_like.urdf"; }

ControllerParams<double> controller_params(const py::object& params) { return params_from(params); }

void bind_image(py::module_& m) {
  m.def("pack", &pack, py::arg("guides"), py::kw_only(), py::arg("urdf") = "", py::arg("params") = py::none(),
        py::arg("sequence") = py::none(), py::arg("created_unix_s") = py::none(), py::arg("root") = "panda_link0",
        py::arg("tip") = "panda_tcp", py::arg("board_check") = true,
        "A flash image of the guides, the robot (URDF; default: the bundled Panda) and controller parameters "
        "(a dict or a JSON file), as `pvg pack` writes it; raises pvg.Error with the writer's reason");
  m.def("inspect", &inspect, py::arg("image"), py::arg("source") = "<bytes>",
        "What `pvg inspect --json` reports for these image bytes, as a dict (verdict included)");
}

}  // namespace pvg::python
