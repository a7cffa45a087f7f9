// GuideSet and train(): the guide-set JSON (host/model) and the training pipeline
// (host/train), with demonstrations from numpy arrays or CSV files.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cstdio>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "pvg/gmr/evaluate.hpp"
#include "pvg/host/guide_set.hpp"
#include "pvg/host/read_file.hpp"
#include "pvg/host/train/csv_reader.hpp"
#include "pvg/host/train/report.hpp"
#include "pvg/host/train/trainer.hpp"
#include "python_types.hpp"

namespace pvg::python {
namespace {

namespace train = host::train;
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

const host::Guide& guide_at(const PyGuideSet& g, int index) {
  if (index < 0 || index >= static_cast<int>(g.set.guides.size())) {
    throw py::index_error("guide index " + std::to_string(index) + " out of range (the set has " +
                          std::to_string(g.set.guides.size()) + " guides)");
  }
  return g.set.guides[static_cast<std::size_t>(index)];
}

py::object json_loads(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

// Demonstrations from numpy: each an (N, 4) array of t [s], x, y, z [m], as a CSV file's
// columns. Named `names[i]`, or demo_01, demo_02, ... (a guide is named after its
// members' common stem).
train::DemoSet demos_from_arrays(const py::list& arrays, const std::vector<std::string>& names, int min_samples) {
  if (!names.empty() && names.size() != arrays.size()) {
    throw Error("names: " + std::to_string(names.size()) + " names for " + std::to_string(arrays.size()) +
                " demonstrations");
  }
  train::DemoSet set;
  for (std::size_t i = 0; i < arrays.size(); ++i) {
    char fallback[32];
    std::snprintf(fallback, sizeof fallback, "demo_%02zu", i + 1);
    const std::string name = names.empty() ? std::string(fallback) : names[i];
    const std::string where = "demonstration " + std::to_string(i) + " ('" + name + "')";
    const Array a = py::cast<Array>(arrays[i]);
    if (a.ndim() != 2 || a.shape(1) != 4) {
      throw Error(where + ": expected an (N, 4) array of t [s], x, y, z [m], got shape " +
                  py::cast<std::string>(py::str(py::make_tuple(a.shape(0), a.ndim() > 1 ? a.shape(1) : 0))));
    }
    // Rendered as the CSV the reader takes and read by it: every check and message of a
    // file (finite values, time strictly increasing, too few samples, duplicates) holds
    // for arrays too, with the row as the line. %.17g keeps every double exactly.
    std::string csv = "t,x,y,z\n";
    char line[128];
    const auto r = a.unchecked<2>();
    for (py::ssize_t k = 0; k < a.shape(0); ++k) {
      std::snprintf(line, sizeof line, "%.17g,%.17g,%.17g,%.17g\n", r(k, 0), r(k, 1), r(k, 2), r(k, 3));
      csv += line;
    }
    train::CsvOptions options;
    options.min_samples = min_samples;
    train::DemoSet one;
    train::parse_demo_csv(csv, name, options, one);  // TrainError names "<name>:<line>" (line 2 = row 0)
    for (auto& d : one.demos) {
      d.name = name;
      set.demos.push_back(std::move(d));
    }
  }
  return set;
}

PyGuideSet train_guides(const py::object& demos, const std::vector<std::string>& names, int gaussians,
                        const std::string& select, int max_gaussians, int clusters, double cut_distance_m,
                        const std::string& phase, const std::string& linkage, int restarts, std::size_t samples,
                        double still_radius_m, int min_demos, int min_samples, std::uint64_t seed, int threads) {
  train::DemoSet set;
  if (py::isinstance<py::str>(demos) || py::hasattr(demos, "__fspath__")) {
    train::CsvOptions csv;
    csv.min_samples = min_samples;
    set = train::read_demonstrations({py::cast<std::string>(py::str(demos))}, csv);
  } else {
    set = demos_from_arrays(py::cast<py::list>(demos), names, min_samples);
  }
  train::TrainOptions o;
  if (clusters > 0) {
    o.cut = train::CutMode::clusters;
    o.clusters = static_cast<std::size_t>(clusters);
  } else if (cut_distance_m > 0) {
    o.cut = train::CutMode::distance;
    o.cut_distance_m = cut_distance_m;
  }
  o.selection.fixed_gaussians = gaussians;
  if (max_gaussians > 0) o.selection.max_gaussians = max_gaussians;
  if (restarts > 0) o.selection.restarts = restarts;
  if (!train::parse_criterion(select, o.selection.criterion)) throw Error("select=" + select + ": cv or bic");
  if (!train::parse_phase_mode(phase, o.phase)) throw Error("phase=" + phase + ": arc or time");
  if (!train::parse_linkage(linkage, o.linkage)) throw Error("linkage=" + linkage + ": average, complete or single");
  o.samples = samples;
  o.still_radius_m = still_radius_m;
  o.min_demos = min_demos;
  o.seed = seed;
  o.threads = threads;
  train::TrainResult result;
  {
    py::gil_scoped_release release;  // training takes seconds; other Python threads may run
    result = train::train_guides(set, o);
  }
  return PyGuideSet{std::move(result.guides), train::report_to_json(result)};
}

// μ_vm(s), J_vm(s) = dμ_vm/ds and Σ_vm(s) of one guide at each phase (eq. 18–20, the
// core's evaluate_gmr in double, no floor).
py::tuple evaluate(const PyGuideSet& g, const Array& phases, int guide) {
  host::CoreGmr model;
  check(host::precompute_gmr(guide_at(g, guide).gmm, model));
  const py::buffer_info in = phases.request();
  const auto n = static_cast<py::ssize_t>(in.size);
  py::array_t<double> mean({n, py::ssize_t{3}}), jac({n, py::ssize_t{3}}), cov({n, py::ssize_t{3}, py::ssize_t{3}});
  const double* s = static_cast<const double*>(in.ptr);
  auto m = mean.mutable_unchecked<2>();
  auto j = jac.mutable_unchecked<2>();
  auto c = cov.mutable_unchecked<3>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const GmrSample<double> out = evaluate_gmr(model, s[i], 0.0);
    for (int a = 0; a < 3; ++a) {
      m(i, a) = out.mean(a);
      j(i, a) = out.d_mean_ds(a);
      for (int b = 0; b < 3; ++b) c(i, a, b) = out.cov(a, b);
    }
  }
  return py::make_tuple(mean, jac, cov);
}

}  // namespace

void bind_guides(py::module_& m) {
  py::class_<PyGuideSet>(m, "GuideSet", "Trained guides: Gaussian mixtures over (s, x, y, z) (docs/guide-set-format.md)")
      .def_static(
          "load",
          [](const std::string& path) {
            PyGuideSet g;
            check(host::read_guide_set(path, g.set));
            return g;
          },
          py::arg("path"), "Read a guide-set JSON file; errors name the file and the JSON path")
      .def_static(
          "from_json",
          [](const std::string& text, const std::string& source) {
            PyGuideSet g;
            check(host::parse_guide_set(text, source, g.set));
            return g;
          },
          py::arg("text"), py::arg("source") = "<string>", "Parse guide-set JSON text")
      .def(
          "save", [](const PyGuideSet& g, const std::string& path) { check(host::write_guide_set(path, g.set)); },
          py::arg("path"), "Write the JSON file atomically (a failed write leaves the old file whole)")
      .def("to_json", [](const PyGuideSet& g) { return host::guide_set_to_json(g.set); })
      .def("__len__", [](const PyGuideSet& g) { return g.set.guides.size(); })
      .def_property_readonly("ids",
                             [](const PyGuideSet& g) {
                               std::vector<int> ids;
                               for (const auto& x : g.set.guides) ids.push_back(x.id);
                               return ids;
                             })
      .def_property_readonly("names",
                             [](const PyGuideSet& g) {
                               std::vector<std::string> names;
                               for (const auto& x : g.set.guides) names.push_back(x.name);
                               return names;
                             })
      .def_property_readonly("gaussians",
                             [](const PyGuideSet& g) {
                               std::vector<int> counts;
                               for (const auto& x : g.set.guides) counts.push_back(static_cast<int>(x.gmm.components.size()));
                               return counts;
                             })
      .def_property_readonly(
          "report",
          [](const PyGuideSet& g) -> py::object {
            if (g.report_json.empty()) return py::none();
            return json_loads(g.report_json);
          },
          "The training report (as `pvg train --report` writes it), or None for a loaded set")
      .def("evaluate", &evaluate, py::arg("s"), py::arg("guide") = 0,
           "(mean [m] (n,3), jacobian [m/phase] (n,3), covariance [m^2] (n,3,3)) of guide `guide` "
           "(an index) at the phases s, by the core's GMR (eq. 18-20, no floor)");

  m.def("train", &train_guides, py::arg("demos"), py::kw_only(), py::arg("names") = std::vector<std::string>{},
        py::arg("gaussians") = 0, py::arg("select") = train::criterion_name(train::SelectionOptions::kDefaultCriterion),
        py::arg("max_gaussians") = 0, py::arg("clusters") = 0, py::arg("cut_distance_m") = 0.0,
        py::arg("phase") = "arc", py::arg("linkage") = "average", py::arg("restarts") = 0,
        py::arg("samples") = train::TrainOptions::kDefaultSamples,
        py::arg("still_radius_m") = train::TrainOptions::kDefaultStillRadiusM,
        py::arg("min_demos") = train::TrainOptions::kDefaultMinDemos,
        py::arg("min_samples") = train::CsvOptions::kDefaultMinSamples, py::arg("seed") = 1, py::arg("threads") = 0,
        "Train guides as `pvg train` does. demos: a folder or CSV file, or a list of (N, 4) arrays "
        "(t [s], x, y, z [m]) named by `names`. 0 keeps a default (gaussians: chosen by `select`).");
}

}  // namespace pvg::python
