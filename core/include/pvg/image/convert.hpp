// Core models ↔ image records, field by field, in float32 (the stored scalar). Both the
// host writer (records from models) and the loader (models from records) use these,
// so a round trip is exact: each float is copied, never recomputed.
#pragma once

#include "pvg/robot/drive_spec.hpp"
#include "pvg/robot/joint_limits.hpp"
#include "pvg/gmr/model.hpp"
#include "pvg/guide/params.hpp"
#include "pvg/image/format.hpp"
#include "pvg/robot/chain.hpp"

namespace pvg::image {

namespace detail {
inline std::array<float, 3> to_array(const Vec3<float>& v) noexcept { return {v.x(), v.y(), v.z()}; }
inline Vec3<float> to_vec(const std::array<float, 3>& a) noexcept { return {a[0], a[1], a[2]}; }
inline std::array<float, 9> to_array(const Mat3<float>& m) noexcept {
  std::array<float, 9> a{};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) a[static_cast<std::size_t>(3 * r + c)] = m(r, c);
  }
  return a;
}
inline Mat3<float> to_mat(const std::array<float, 9>& a) noexcept {
  Mat3<float> m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m(r, c) = a[static_cast<std::size_t>(3 * r + c)];
  }
  return m;
}
}  // namespace detail

// ---- Chain ----
template <int MaxDof>
ChainHead chain_head_record(const ChainModel<float, MaxDof>& chain) noexcept {
  ChainHead h;
  h.dof = static_cast<std::uint8_t>(chain.dof);
  h.tool_point_m = detail::to_array(chain.tool_point_m);
  h.tool_rotation = detail::to_array(chain.tool_rotation);
  h.gravity_mps2 = detail::to_array(chain.gravity_mps2);
  return h;
}

inline Joint joint_record(const JointSpec<float>& j, const JointLimit& limit, const DriveSpec& drive = {}) noexcept {
  Joint r;
  r.drive_vendor_id = drive.vendor_id;
  r.drive_product_code = drive.product_code;
  r.drive_flags = drive.flags;
  r.drive_counts_per_rev = drive.counts_per_rev;
  r.drive_gear_num = drive.gear_num;
  r.drive_gear_den = drive.gear_den;
  r.lower_rad = limit.lower_rad;
  r.upper_rad = limit.upper_rad;
  r.velocity_radps = limit.velocity_radps;
  r.effort_nm = limit.effort_nm;
  r.origin_rotation = detail::to_array(j.origin_rotation);
  r.origin_position = detail::to_array(j.origin_position);
  r.axis = detail::to_array(j.axis);
  r.link_mass_kg = j.link_mass_kg;
  r.link_com_m = detail::to_array(j.link_com_m);
  return r;
}

inline DriveSpec drive_spec_from_record(const Joint& r) noexcept {
  return {r.drive_vendor_id, r.drive_product_code, r.drive_flags, r.drive_counts_per_rev, r.drive_gear_num,
          r.drive_gear_den};
}

inline JointLimit joint_limit_from_record(const Joint& r) noexcept {
  return {r.lower_rad, r.upper_rad, r.velocity_radps, r.effort_nm};
}

inline JointSpec<float> joint_from_record(const Joint& r) noexcept {
  JointSpec<float> j;
  j.origin_rotation = detail::to_mat(r.origin_rotation);
  j.origin_position = detail::to_vec(r.origin_position);
  j.axis = detail::to_vec(r.axis);
  j.link_mass_kg = r.link_mass_kg;
  j.link_com_m = detail::to_vec(r.link_com_m);
  return j;
}

// ---- Controller parameters ----
inline Params params_record(const ControllerParams<float>& p) noexcept {
  Params r;
  r.stiffness_n_per_m = detail::to_array(p.stiffness_n_per_m);
  r.damping_ns_per_m = detail::to_array(p.damping_ns_per_m);
  r.cov_floor_m2 = p.cov_floor_m2;
  r.force_cap_n = p.force_cap_n;
  r.torque_step_cap_nm = p.torque_step_cap_nm;
  r.phase_regularisation_ns = p.phase_regularisation_ns;
  r.max_phase_rate_per_s = p.max_phase_rate_per_s;
  r.tick_rate_hz = p.tick_rate_hz;
  r.default_mode = static_cast<std::uint8_t>(p.default_mode);
  r.loss_window_cycles = p.loss_window_cycles;
  r.loss_window_missing = p.loss_window_missing;
  return r;
}

// The mode byte must already be known valid (≤ GuideMode::hard).
inline ControllerParams<float> params_from_record(const Params& r) noexcept {
  ControllerParams<float> p;
  p.stiffness_n_per_m = detail::to_mat(r.stiffness_n_per_m);
  p.damping_ns_per_m = detail::to_mat(r.damping_ns_per_m);
  p.cov_floor_m2 = r.cov_floor_m2;
  p.force_cap_n = r.force_cap_n;
  p.torque_step_cap_nm = r.torque_step_cap_nm;
  p.phase_regularisation_ns = r.phase_regularisation_ns;
  p.max_phase_rate_per_s = r.max_phase_rate_per_s;
  p.tick_rate_hz = r.tick_rate_hz;
  p.default_mode = static_cast<GuideMode>(r.default_mode);
  p.loss_window_cycles = r.loss_window_cycles;
  p.loss_window_missing = r.loss_window_missing;
  return p;
}

// ---- Gaussians ----
inline Gaussian gaussian_record(const GmrComponent<float>& g) noexcept {
  Gaussian r;
  r.log_prior = g.log_prior;
  r.mean_s = g.mean_s;
  r.inv_var_s = g.inv_var_s;
  r.log_norm_s = g.log_norm_s;
  r.mean_x = detail::to_array(g.mean_x);
  r.slope = detail::to_array(g.slope);
  r.cond_cov = detail::to_array(g.cond_cov);
  return r;
}

inline GmrComponent<float> gaussian_from_record(const Gaussian& r) noexcept {
  GmrComponent<float> g;
  g.log_prior = r.log_prior;
  g.mean_s = r.mean_s;
  g.inv_var_s = r.inv_var_s;
  g.log_norm_s = r.log_norm_s;
  g.mean_x = detail::to_vec(r.mean_x);
  g.slope = detail::to_vec(r.slope);
  g.cond_cov = detail::to_mat(r.cond_cov);
  return g;
}

}  // namespace pvg::image
