#include "pvg/host/params_json.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "pvg/host/atomic_write.hpp"

namespace pvg::host {
namespace {

using nlohmann::json;
constexpr const char* kFormat = "pvg-controller-params";
constexpr int kVersion = 1;

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// A gain matrix: a number (isotropic), [a, b, c] (diagonal) or 3 rows of 3.
bool gain_matrix(const json& j, Mat3<double>& out, std::string& why) {
  if (j.is_number()) {
    out = Mat3<double>::Identity() * j.get<double>();
    return true;
  }
  if (!j.is_array() || j.size() != 3) {
    why = "expected a number, a diagonal [a, b, c] or 3 rows of 3 numbers";
    return false;
  }
  if (j[0].is_number()) {
    out = Mat3<double>::Zero();
    for (std::size_t i = 0; i < 3; ++i) {
      if (!j[i].is_number()) {
        why = "diagonal entry " + std::to_string(i) + " is not a number";
        return false;
      }
      out(static_cast<int>(i), static_cast<int>(i)) = j[i].get<double>();
    }
    return true;
  }
  for (std::size_t r = 0; r < 3; ++r) {
    if (!j[r].is_array() || j[r].size() != 3) {
      why = "row " + std::to_string(r) + " is not 3 numbers";
      return false;
    }
    for (std::size_t c = 0; c < 3; ++c) {
      if (!j[r][c].is_number()) {
        why = "entry [" + std::to_string(r) + "][" + std::to_string(c) + "] is not a number";
        return false;
      }
      out(static_cast<int>(r), static_cast<int>(c)) = j[r][c].get<double>();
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
  if (validate_params(p) != Status::ok) return "the core's validate_params() refuses these parameters";
  return {};
}

std::string parse_params_json(const std::string& text, const std::string& source, ControllerParams<double>& params) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    return source + ": not valid JSON (byte " + std::to_string(e.byte) + ")";
  }
  if (!doc.is_object()) return source + ": top level must be an object";
  ControllerParams<double> p = params;
  const auto number = [&](const json& j, const std::string& key, double& out) -> std::string {
    if (!j.is_number()) return source + ": " + key + ": expected a number";
    out = j.get<double>();
    return {};
  };
  for (auto it = doc.begin(); it != doc.end(); ++it) {
    const std::string& key = it.key();
    const json& v = it.value();
    std::string err;
    if (key == "format") {
      if (!v.is_string() || v.get<std::string>() != kFormat) err = source + ": format: expected \"" + kFormat + "\"";
    } else if (key == "version") {
      if (!v.is_number_integer() || v.get<int>() != kVersion) {
        err = source + ": version: this pvg reads version " + std::to_string(kVersion);
      }
    } else if (key == "stiffness_n_per_m" || key == "damping_ns_per_m") {
      std::string why;
      if (!gain_matrix(v, key == "stiffness_n_per_m" ? p.stiffness_n_per_m : p.damping_ns_per_m, why)) {
        err = source + ": " + key + ": " + why;
      }
    } else if (key == "cov_floor_m2") {
      err = number(v, key, p.cov_floor_m2);
    } else if (key == "force_cap_n") {
      err = number(v, key, p.force_cap_n);
    } else if (key == "torque_step_cap_nm") {
      err = number(v, key, p.torque_step_cap_nm);
    } else if (key == "phase_regularisation_ns") {
      err = number(v, key, p.phase_regularisation_ns);
    } else if (key == "max_phase_rate_per_s") {
      err = number(v, key, p.max_phase_rate_per_s);
    } else if (key == "tick_rate_hz") {
      if (!v.is_number_unsigned()) {
        err = source + ": tick_rate_hz: expected a whole number of Hz";
      } else {
        p.tick_rate_hz = static_cast<std::uint32_t>(std::min<std::uint64_t>(v.get<std::uint64_t>(), 0xFFFFFFFFu));
      }
    } else if (key == "default_mode") {
      const std::string m = v.is_string() ? v.get<std::string>() : "";
      if (m == "zero") {
        p.default_mode = GuideMode::zero;
      } else if (m == "soft") {
        p.default_mode = GuideMode::soft;
      } else if (m == "hard") {
        p.default_mode = GuideMode::hard;
      } else {
        err = source + ": default_mode: expected \"zero\", \"soft\" or \"hard\"";
      }
    } else {
      err = source + ": " + key + ": unknown field";
    }
    if (!err.empty()) return err;
  }
  if (std::string e = check_params(p); !e.empty()) return source + ": " + e;
  params = p;
  return {};
}

std::string read_params_json(const std::string& path, ControllerParams<double>& params) {
  std::string text, error;
  if (!read_file(path, text, error)) return error;
  return parse_params_json(text, path, params);
}

std::string params_to_json(const ControllerParams<double>& p) {
  const auto rows = [](const Mat3<double>& m) {
    json r = json::array();
    for (int i = 0; i < 3; ++i) r.push_back({m(i, 0), m(i, 1), m(i, 2)});
    return r;
  };
  const json j = {{"format", kFormat},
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
  return j.dump(2) + "\n";
}

}  // namespace pvg::host
