#include "pvg/host/params_json.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "pvg/host/atomic_write.hpp"
#include "pvg/host/json_reader.hpp"

namespace pvg::host {
namespace {

constexpr const char* kFormat = "pvg-controller-params";
constexpr int kVersion = 1;

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// A gain matrix: a number (isotropic), [a, b, c] (diagonal) or 3 rows of 3.
bool gain_matrix(JsonReader& rd, const Json& j, const JsonPointer& at, Mat3<double>& out) {
  if (j.is_number()) {
    double v = 0;
    if (!rd.number(j, at, v)) return false;
    out = Mat3<double>::Identity() * v;
    return true;
  }
  if (!j.is_array() || j.size() != 3) return rd.fail(at, "expected a number, a diagonal [a, b, c] or 3 rows of 3 numbers");
  if (!j[0].is_array()) {
    out = Mat3<double>::Zero();
    for (std::size_t i = 0; i < 3; ++i) {
      if (!rd.number(j[i], at / i, out(static_cast<int>(i), static_cast<int>(i)))) return false;
    }
    return true;
  }
  for (std::size_t r = 0; r < 3; ++r) {
    if (!j[r].is_array() || j[r].size() != 3) return rd.fail(at / r, "expected a row of 3 numbers");
    for (std::size_t c = 0; c < 3; ++c) {
      if (!rd.number(j[r][c], at / r / c, out(static_cast<int>(r), static_cast<int>(c)))) return false;
    }
  }
  return true;
}

std::string matrix_range(const char* field, const Mat3<double>& m, double max) {
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(m(i, k))) return std::string(field) + ": not finite";
      if (m(i, k) != m(k, i)) return std::string(field) + ": not symmetric";
    }
    if (!(m(i, i) > ParamRanges::kMinGain && m(i, i) <= max)) {
      return std::string(field) + ": diagonal " + number_text(m(i, i)) + " is outside (0, " + number_text(max) + "]";
    }
  }
  if (!Cholesky3<double>::factor(m, 0.0).ok) return std::string(field) + ": not positive definite";
  return {};
}

std::string scalar_range(const char* field, double v, double lo, double hi, const char* unit) {
  if (std::isfinite(v) && v > lo && v <= hi) return {};
  return std::string(field) + ": " + number_text(v) + " is outside (" + number_text(lo) + ", " + number_text(hi) +
         "] " + unit;
}

}  // namespace

std::string check_params(const ControllerParams<double>& p) {
  using R = ParamRanges;
  for (const std::string& e :
       {matrix_range("stiffness_n_per_m", p.stiffness_n_per_m, R::kMaxStiffness),
        matrix_range("damping_ns_per_m", p.damping_ns_per_m, R::kMaxDamping),
        scalar_range("cov_floor_m2", p.cov_floor_m2, R::kMinCovFloor, R::kMaxCovFloor, "m²"),
        scalar_range("force_cap_n", p.force_cap_n, 0.0, R::kMaxForceCap, "N"),
        scalar_range("torque_step_cap_nm", p.torque_step_cap_nm, 0.0, R::kMaxTorqueStep, "Nm per tick"),
        scalar_range("phase_regularisation_ns", p.phase_regularisation_ns, 0.0, 1e3, "N s"),
        scalar_range("max_phase_rate_per_s", p.max_phase_rate_per_s, 0.0, 1e3, "1/s")}) {
    if (!e.empty()) return e;
  }
  if (p.tick_rate_hz < R::kMinTickRate || p.tick_rate_hz > R::kMaxTickRate) {
    return "tick_rate_hz: " + std::to_string(p.tick_rate_hz) + " is outside [" + std::to_string(R::kMinTickRate) +
           ", " + std::to_string(R::kMaxTickRate) + "] Hz";
  }
  if (!loss_window_valid(p)) {
    return "loss_window_missing: " + std::to_string(p.loss_window_missing) + " of loss_window_cycles " +
           std::to_string(p.loss_window_cycles) + ": expected both 0 (the board's window) or 1 <= missing < cycles";
  }
  if (validate_params(p) != Status::ok) return "the core's validate_params() refuses these parameters";
  return {};
}

std::string parse_params_json(const std::string& text, const std::string& source, ControllerParams<double>& params) {
  Json doc;
  if (std::string e = parse_json(text, source, doc); !e.empty()) return e;
  if (!doc.is_object()) return source + ": (top level): expected an object";
  ControllerParams<double> p = params;
  JsonReader rd(source);
  const JsonPointer top;
  for (const auto& [key, v] : doc.items()) {
    const JsonPointer at = top / key;
    bool ok = true;
    if (key == "format") {
      std::string f;
      ok = rd.string(v, at, f) && (f == kFormat || rd.fail(at, std::string("expected \"") + kFormat + "\""));
    } else if (key == "version") {
      ok = rd.version(v, at, kVersion);
    } else if (key == "stiffness_n_per_m") {
      ok = gain_matrix(rd, v, at, p.stiffness_n_per_m);
    } else if (key == "damping_ns_per_m") {
      ok = gain_matrix(rd, v, at, p.damping_ns_per_m);
    } else if (key == "cov_floor_m2") {
      ok = rd.number(v, at, p.cov_floor_m2);
    } else if (key == "force_cap_n") {
      ok = rd.number(v, at, p.force_cap_n);
    } else if (key == "torque_step_cap_nm") {
      ok = rd.number(v, at, p.torque_step_cap_nm);
    } else if (key == "phase_regularisation_ns") {
      ok = rd.number(v, at, p.phase_regularisation_ns);
    } else if (key == "max_phase_rate_per_s") {
      ok = rd.number(v, at, p.max_phase_rate_per_s);
    } else if (key == "tick_rate_hz") {
      std::int64_t hz = 0;
      ok = rd.integer(v, at, ParamRanges::kMinTickRate, ParamRanges::kMaxTickRate, hz);
      if (ok) p.tick_rate_hz = static_cast<std::uint32_t>(hz);
    } else if (key == "loss_window_cycles" || key == "loss_window_missing") {
      std::int64_t n = 0;
      ok = rd.integer(v, at, 0, 255, n);
      if (ok) (key == "loss_window_cycles" ? p.loss_window_cycles : p.loss_window_missing) = static_cast<std::uint8_t>(n);
    } else if (key == "default_mode") {
      std::string m;
      ok = rd.string(v, at, m);
      if (ok && m == "zero") {
        p.default_mode = GuideMode::zero;
      } else if (ok && m == "soft") {
        p.default_mode = GuideMode::soft;
      } else if (ok && m == "hard") {
        p.default_mode = GuideMode::hard;
      } else if (ok) {
        ok = rd.fail(at, "expected \"zero\", \"soft\" or \"hard\"");
      }
    } else {
      ok = rd.fail(at, "unknown field");
    }
    if (!ok) return rd.error();
  }
  if (std::string e = check_params(p); !e.empty()) return source + ": /" + e;
  params = p;
  return {};
}

std::string read_params_json(const std::string& path, ControllerParams<double>& params) {
  std::string text, error;
  if (!read_file(path, text, error)) return error;
  return parse_params_json(text, path, params);
}

std::string params_to_json(const ControllerParams<double>& p) {
  using nlohmann::json;
  const auto rows = [](const Mat3<double>& m) {
    json r = json::array();
    for (int i = 0; i < 3; ++i) r.push_back({m(i, 0), m(i, 1), m(i, 2)});
    return r;
  };
  json j = {{"format", kFormat},
                  {"version", kVersion},
                  {"stiffness_n_per_m", rows(p.stiffness_n_per_m)},
                  {"damping_ns_per_m", rows(p.damping_ns_per_m)},
                  {"cov_floor_m2", p.cov_floor_m2},
                  {"force_cap_n", p.force_cap_n},
                  {"torque_step_cap_nm", p.torque_step_cap_nm},
                  {"phase_regularisation_ns", p.phase_regularisation_ns},
                  {"max_phase_rate_per_s", p.max_phase_rate_per_s},
                  {"tick_rate_hz", p.tick_rate_hz},
                  {"default_mode", to_string(p.default_mode)}};
  if (p.loss_window_cycles != 0 || p.loss_window_missing != 0) {  // written only when the image sets one
    j["loss_window_cycles"] = p.loss_window_cycles;
    j["loss_window_missing"] = p.loss_window_missing;
  }
  return j.dump(2) + "\n";
}

}  // namespace pvg::host
