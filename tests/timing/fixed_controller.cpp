#include "fixed_controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pvg::bench {

FixedController::FixedController(const ChainModel<double, kDof>& chain,
                                 const std::vector<GmrModel<double, kGaussians>>& guides,
                                 const ControllerParams<double>& p)
    : dof_(chain.dof), guides_(static_cast<int>(guides.size())) {
  for (int i = 0; i < dof_; ++i) {
    const auto& j = chain.joints[static_cast<std::size_t>(i)];
    joints_[static_cast<std::size_t>(i)] = {j.origin_rotation, j.origin_position, j.axis, j.link_com_m, j.link_mass_kg};
  }
  tool_point_ = chain.tool_point_m;
  gravity_ = chain.gravity_mps2;
  for (int n = 0; n < guides_; ++n) {
    const auto& m = guides[static_cast<std::size_t>(n)];
    Guide& g = guide_[static_cast<std::size_t>(n)];
    g.count = m.count;
    for (int e = 0; e < m.count; ++e) {
      const auto& c = m.components[static_cast<std::size_t>(e)];
      g.gaussians[static_cast<std::size_t>(e)] = {c.log_prior, c.mean_s, c.inv_var_s, c.log_norm_s,
                                                  c.mean_x,    c.slope,  c.cond_cov};
    }
  }
  stiffness_ = p.stiffness_n_per_m;
  damping_ = p.damping_ns_per_m;
  cov_floor_ = p.cov_floor_m2;
  force_cap_ = p.force_cap_n;
  torque_step_ = p.torque_step_cap_nm;
  lambda_ = p.phase_regularisation_ns;
  max_rate_ = p.max_phase_rate_per_s;
  dt_ = 1.0 / p.tick_rate_hz;
  mode_ = p.default_mode;
  reset();
}

void FixedController::reset() {
  phase_.fill(0.0);
  previous_torque_.setZero();
}

auto FixedController::tick(const JointVector& q, const JointVector& qd) -> const Output& {
  // Robot chain: joint positions and axes, link centres of mass, the hand.
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  std::array<Eigen::Vector3d, kDof> joint_pos, joint_axis, link_com;
  for (int i = 0; i < dof_; ++i) {
    const auto ii = static_cast<std::size_t>(i);
    const Joint& j = joints_[ii];
    p += r * j.origin_position;
    r = r * j.origin_rotation;
    joint_pos[ii] = p;
    joint_axis[ii] = r * j.axis;
    r = r * Eigen::AngleAxisd(q(i), j.axis).toRotationMatrix();
    link_com[ii] = p + r * j.com;
  }
  const Eigen::Vector3d hand = p + r * tool_point_;
  Eigen::Matrix<double, 3, kDof> jac = Eigen::Matrix<double, 3, kDof>::Zero();
  for (int i = 0; i < dof_; ++i) {
    const auto ii = static_cast<std::size_t>(i);
    jac.col(i) = joint_axis[ii].cross(hand - joint_pos[ii]);
  }
  const Eigen::Vector3d hand_vel = jac * qd;
  JointVector gravity_torque = JointVector::Zero();
  double mass = 0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (int i = dof_ - 1; i >= 0; --i) {
    const auto ii = static_cast<std::size_t>(i);
    mass += joints_[ii].mass;
    moment += joints_[ii].mass * link_com[ii];
    gravity_torque(i) = -joint_axis[ii].dot((moment - mass * joint_pos[ii]).cross(gravity_));
  }

  // Each guide: GMR at its phase, cart step, likelihood of the hand.
  std::array<Eigen::Vector3d, kGuides> forces;
  std::array<double, kGuides> maha{}, log_det{};
  std::array<bool, kGuides> valid{};
  for (int n = 0; n < guides_; ++n) {
    const auto g = static_cast<std::size_t>(n);
    const Guide& gm = guide_[g];
    const double s = phase_[g];
    std::array<double, kGaussians> log_w, gamma, beta;
    double lw_max = -std::numeric_limits<double>::infinity();
    for (int e = 0; e < gm.count; ++e) {
      const auto ee = static_cast<std::size_t>(e);
      const Gaussian& c = gm.gaussians[ee];
      const double ds = s - c.mean_s;
      log_w[ee] = c.log_prior + c.log_norm_s - 0.5 * ds * ds * c.inv_var_s;
      gamma[ee] = -ds * c.inv_var_s;
      lw_max = std::max(lw_max, log_w[ee]);
    }
    double sum = 0;
    for (int e = 0; e < gm.count; ++e) {
      const auto ee = static_cast<std::size_t>(e);
      beta[ee] = std::exp(log_w[ee] - lw_max);
      sum += beta[ee];
    }
    double mean_gamma = 0;
    for (int e = 0; e < gm.count; ++e) {
      const auto ee = static_cast<std::size_t>(e);
      beta[ee] /= sum;
      mean_gamma += beta[ee] * gamma[ee];
    }
    Eigen::Vector3d mean = Eigen::Vector3d::Zero(), d_mean = Eigen::Vector3d::Zero();
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (int e = 0; e < gm.count; ++e) {
      const auto ee = static_cast<std::size_t>(e);
      const Gaussian& c = gm.gaussians[ee];
      const Eigen::Vector3d local = c.mean_x + c.slope * (s - c.mean_s);
      mean += beta[ee] * local;
      d_mean += beta[ee] * (gamma[ee] - mean_gamma) * local + beta[ee] * c.slope;
      cov += beta[ee] * beta[ee] * c.cond_cov;
    }
    cov += cov_floor_ * Eigen::Matrix3d::Identity();

    const Eigen::Vector3d pull = stiffness_ * (hand - mean) + damping_ * hand_vel;
    const double den = d_mean.dot(damping_ * d_mean) + lambda_;
    const double rate = std::clamp(d_mean.dot(pull) / den, -max_rate_, max_rate_);
    const double next = std::clamp(s + rate * dt_, 0.0, 1.0);
    const Eigen::Vector3d cart_vel = d_mean * ((next - s) / dt_);
    forces[g] = stiffness_ * (mean - hand) + damping_ * (cart_vel - hand_vel);
    phase_[g] = next;

    const Eigen::LLT<Eigen::Matrix3d> llt(cov);
    valid[g] = llt.info() == Eigen::Success;
    if (valid[g]) {
      const Eigen::Vector3d y = llt.matrixL().solve(hand - mean);
      maha[g] = y.squaredNorm();
      const Eigen::Matrix3d l = llt.matrixL();
      log_det[g] = 2 * (std::log(l(0, 0)) + std::log(l(1, 1)) + std::log(l(2, 2)));
    }
  }

  // Weights by mode, resultant force, envelope.
  std::array<double, kGuides> w{};
  if (mode_ != GuideMode::zero) {
    std::array<double, kGuides> log_g{};
    double g_max = -std::numeric_limits<double>::infinity();
    for (int n = 0; n < guides_; ++n) {
      const auto g = static_cast<std::size_t>(n);
      if (!valid[g]) continue;
      log_g[g] = -0.5 * (maha[g] + log_det[g]);
      g_max = std::max(g_max, log_g[g]);
    }
    double sum = 0;
    for (int n = 0; n < guides_; ++n) {
      const auto g = static_cast<std::size_t>(n);
      if (!valid[g]) continue;
      w[g] = std::exp(log_g[g] - g_max);
      sum += w[g];
    }
    for (int n = 0; n < guides_; ++n) {
      const auto g = static_cast<std::size_t>(n);
      if (!valid[g]) continue;
      w[g] /= sum;
      if (mode_ == GuideMode::soft) w[g] *= std::exp(-0.5 * maha[g]);
    }
  }
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  for (int n = 0; n < guides_; ++n) {
    const auto g = static_cast<std::size_t>(n);
    if (w[g] != 0) force += w[g] * forces[g];
  }
  const double norm = force.norm();
  if (norm > force_cap_) force *= force_cap_ / norm;
  const JointVector wanted = gravity_torque + jac.transpose() * force;
  JointVector torque = previous_torque_;
  for (int i = 0; i < dof_; ++i) torque(i) += std::clamp(wanted(i) - previous_torque_(i), -torque_step_, torque_step_);
  previous_torque_ = torque;
  out_.torque_nm = torque;
  out_.force_n = force;
  out_.phase = phase_;
  out_.weight = w;
  return out_;
}

}  // namespace pvg::bench
