// read_candump() and read_sim_log(): the logs `pvg sim` writes, as columns of numpy
// arrays (the package turns them into structured arrays). A candump frame is classified
// with the protocol table the DBC comes from (host/canlog's protocol_classifier: the
// core's decoders, E2E CRC included); a sim-log column gets its unit in its name.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <charconv>
#include <cstring>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "pvg/canlog/parse.hpp"
#include "pvg/canlog/protocol.hpp"
#include "pvg/host/read_file.hpp"

namespace pvg::python {
namespace {

template <typename T>
py::array_t<T> column(const std::vector<T>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  if (!v.empty()) std::memcpy(a.mutable_data(), v.data(), v.size() * sizeof(T));
  return a;
}

py::dict read_candump(const std::string& path, const std::string& bus, int drives, const std::string& cyclic) {
  canlog::ProtocolOptions options;
  if (bus == "fd") {
    options.profile = can::BusProfile::fd;
  } else if (bus == "classic") {
    options.profile = can::BusProfile::classic;
  } else {
    throw Error("bus '" + bus + "': fd or classic");
  }
  if (cyclic == "pvg-e2e") {
    options.cyclic = can::CyclicProfile::pvg_e2e;
  } else if (cyclic == "standard") {
    options.cyclic = can::CyclicProfile::standard;
  } else {
    throw Error("cyclic '" + cyclic + "': pvg-e2e or standard");
  }
  if (drives < 1 || drives > 127) throw Error("drives " + std::to_string(drives) + ": 1..127");
  options.drives = drives;
  std::vector<canlog::Record> records;
  std::string error;
  if (!canlog::read_log_file(path, records, error)) throw Error(error);
  const canlog::Classifier classify = canlog::protocol_classifier(options);

  const std::size_t n = records.size();
  std::vector<double> time_s(n);
  std::vector<std::uint32_t> line(n), id(n);
  std::vector<std::uint8_t> length(n), node(n);
  std::vector<bool> extended(n), fd(n), brs(n), known(n);
  std::vector<std::string> kind(n);
  py::array_t<std::uint8_t> data({static_cast<py::ssize_t>(n), py::ssize_t{canlog::kMaxFdLength}});
  auto d = data.mutable_unchecked<2>();
  for (std::size_t i = 0; i < n; ++i) {
    const canlog::Record& r = records[i];
    time_s[i] = static_cast<double>(r.time_us) * 1e-6;
    line[i] = static_cast<std::uint32_t>(r.line);
    id[i] = r.frame.id;
    length[i] = r.frame.length;
    extended[i] = r.frame.extended;
    fd[i] = r.frame.fd;
    brs[i] = r.frame.bit_rate_switch;
    for (std::size_t b = 0; b < canlog::kMaxFdLength; ++b) {
      d(static_cast<py::ssize_t>(i), static_cast<py::ssize_t>(b)) = b < r.frame.length ? r.frame.data[b] : 0;
    }
    if (const auto k = classify(r.frame)) {
      kind[i] = k->name;
      node[i] = static_cast<std::uint8_t>(k->node);
      known[i] = true;
    }
  }
  py::dict out;
  out["time_s"] = column(time_s);
  out["line"] = column(line);
  out["id"] = column(id);
  out["extended"] = py::array(py::cast(extended)).attr("astype")("?");
  out["fd"] = py::array(py::cast(fd)).attr("astype")("?");
  out["brs"] = py::array(py::cast(brs)).attr("astype")("?");
  out["length"] = column(length);
  out["data"] = data;
  out["kind"] = py::cast(kind);
  out["node"] = column(node);
  out["protocol"] = py::array(py::cast(known)).attr("astype")("?");
  return out;
}

// A sim-log column's name with its unit (docs/simulation.md, the CSV): joint angles
// [rad], positions [m], forces [N], torques [N m]; phases and weights are pure numbers.
std::string with_unit(const std::string& c) {
  const auto numbered = [&](const char* stem) {
    const std::size_t n = std::strlen(stem);
    return c.size() > n && c.compare(0, n, stem) == 0 &&
           c.find_first_not_of("0123456789", n) == std::string::npos;
  };
  if (numbered("tau")) return c + "_nm";
  if (numbered("q")) return c + "_rad";
  if (numbered("s")) return c + "_phase";
  if (numbered("w")) return c + "_weight";
  if (c == "x" || c == "y" || c == "z" || c == "xi" || c == "yi" || c == "zi") return c + "_m";
  if (c == "fx" || c == "fy" || c == "fz" || c == "hx" || c == "hy" || c == "hz") return c + "_n";
  return c;  // episode, t_s, contacts, collision, error_m: named with their unit already
}

py::tuple read_sim_log(const std::string& path) {
  std::string text, error;
  if (!host::read_file(path, text, error)) throw Error(error);
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;
  std::size_t pos = 0, line_number = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string_view line(text.data() + pos, end - pos);
    pos = end + 1;
    ++line_number;
    if (line.empty()) continue;
    std::vector<std::string_view> fields;
    for (std::size_t a = 0;;) {
      const std::size_t b = line.find(',', a);
      fields.push_back(line.substr(a, b == std::string_view::npos ? std::string_view::npos : b - a));
      if (b == std::string_view::npos) break;
      a = b + 1;
    }
    if (names.empty()) {
      for (auto f : fields) names.push_back(with_unit(std::string(f)));
      columns.resize(names.size());
      continue;
    }
    if (fields.size() != names.size()) {
      throw Error(path + ":" + std::to_string(line_number) + ": " + std::to_string(fields.size()) + " fields, the header has " +
                  std::to_string(names.size()));
    }
    for (std::size_t k = 0; k < fields.size(); ++k) {
      double v = 0;
      const auto f = fields[k];
      const auto r = std::from_chars(f.data(), f.data() + f.size(), v);
      if (r.ec != std::errc() || r.ptr != f.data() + f.size()) {
        throw Error(path + ":" + std::to_string(line_number) + ": column " + std::to_string(k + 1) + " ('" + names[k] +
                    "'): '" + std::string(f) + "' is not a number");
      }
      columns[k].push_back(v);
    }
  }
  if (names.empty()) throw Error(path + ": empty (no header line)");
  py::list arrays;
  for (const auto& c : columns) arrays.append(column(c));
  return py::make_tuple(names, arrays);
}

}  // namespace

void bind_logs(py::module_& m) {
  m.def("_read_candump", &read_candump, py::arg("path"), py::arg("bus") = "fd", py::arg("drives") = 7,
        py::arg("cyclic") = "pvg-e2e");
  m.def("_read_sim_log", &read_sim_log, py::arg("path"));
}

}  // namespace pvg::python
