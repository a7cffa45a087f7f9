#include "naive_controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pvg::bench {
namespace {

Eigen::VectorXd dyn(const Vec3<double>& v) { return Eigen::VectorXd(v); }
Eigen::MatrixXd dyn(const Mat3<double>& m) { return Eigen::MatrixXd(m); }

Eigen::VectorXd cross3(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  Eigen::VectorXd c(3);
  c << a(1) * b(2) - a(2) * b(1), a(2) * b(0) - a(0) * b(2), a(0) * b(1) - a(1) * b(0);
  return c;
}

}  // namespace

NaiveController::NaiveController(const ChainModel<double, config::kMaxDof>& chain,
                                 const std::vector<GmrModel<double, config::kMaxGaussians>>& guides,
                                 const ControllerParams<double>& p) {
  for (int i = 0; i < chain.dof; ++i) {
    const auto& j = chain.joints[static_cast<std::size_t>(i)];
    joints_.push_back({dyn(j.origin_rotation), dyn(j.origin_position), dyn(j.axis), dyn(j.link_com_m), j.link_mass_kg});
  }
  tool_point_ = dyn(chain.tool_point_m);
  gravity_ = dyn(chain.gravity_mps2);
  for (const auto& m : guides) {
    std::vector<Gaussian> g;
    for (int e = 0; e < m.count; ++e) {
      const auto& c = m.components[static_cast<std::size_t>(e)];
      g.push_back({c.log_prior, c.mean_s, c.inv_var_s, c.log_norm_s, dyn(c.mean_x), dyn(c.slope), dyn(c.cond_cov)});
    }
    guides_.push_back(std::move(g));
  }
  stiffness_ = dyn(p.stiffness_n_per_m);
  damping_ = dyn(p.damping_ns_per_m);
  cov_floor_ = p.cov_floor_m2;
  force_cap_ = p.force_cap_n;
  torque_step_ = p.torque_step_cap_nm;
  lambda_ = p.phase_regularisation_ns;
  max_rate_ = p.max_phase_rate_per_s;
  dt_ = 1.0 / p.tick_rate_hz;
  mode_ = p.default_mode;
  reset();
}

void NaiveController::reset() {
  phase_.assign(guides_.size(), 0.0);
  previous_torque_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(joints_.size()));
}

const NaiveController::Output& NaiveController::tick(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  const auto n = static_cast<Eigen::Index>(joints_.size());
  // Robot chain.
  Eigen::MatrixXd r = Eigen::MatrixXd::Identity(3, 3);
  Eigen::VectorXd p = Eigen::VectorXd::Zero(3);
  std::vector<Eigen::VectorXd> joint_pos, joint_axis, link_com;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Joint& j = joints_[static_cast<std::size_t>(i)];
    p = p + r * j.origin_position;
    r = r * j.origin_rotation;
    joint_pos.push_back(p);
    joint_axis.push_back(r * j.axis);
    const Eigen::Vector3d k = j.axis;
    r = r * Eigen::MatrixXd(Eigen::AngleAxisd(q(i), k).toRotationMatrix());
    link_com.push_back(p + r * j.com);
  }
  const Eigen::VectorXd hand = p + r * tool_point_;
  Eigen::MatrixXd jac(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    jac.col(i) = cross3(joint_axis[static_cast<std::size_t>(i)], hand - joint_pos[static_cast<std::size_t>(i)]);
  }
  const Eigen::VectorXd hand_vel = jac * qd;
  Eigen::VectorXd gravity_torque = Eigen::VectorXd::Zero(n);
  double mass = 0;
  Eigen::VectorXd moment = Eigen::VectorXd::Zero(3);
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    const auto ii = static_cast<std::size_t>(i);
    mass += joints_[ii].mass;
    moment = moment + joints_[ii].mass * link_com[ii];
    gravity_torque(i) = -joint_axis[ii].dot(cross3(moment - mass * joint_pos[ii], gravity_));
  }

  // Each guide: GMR at its phase, cart step, likelihood of the hand.
  const std::size_t guides = guides_.size();
  std::vector<Eigen::VectorXd> forces;
  std::vector<double> maha(guides), log_det(guides);
  std::vector<bool> valid(guides);
  for (std::size_t g = 0; g < guides; ++g) {
    const std::vector<Gaussian>& gm = guides_[g];
    const double s = phase_[g];
    std::vector<double> log_w, gamma, beta;
    double lw_max = -std::numeric_limits<double>::infinity();
    for (const Gaussian& e : gm) {
      const double ds = s - e.mean_s;
      log_w.push_back(e.log_prior + e.log_norm_s - 0.5 * ds * ds * e.inv_var_s);
      gamma.push_back(-ds * e.inv_var_s);
      lw_max = std::max(lw_max, log_w.back());
    }
    double sum = 0;
    for (double lw : log_w) {
      beta.push_back(std::exp(lw - lw_max));
      sum += beta.back();
    }
    double mean_gamma = 0;
    for (std::size_t e = 0; e < gm.size(); ++e) {
      beta[e] /= sum;
      mean_gamma += beta[e] * gamma[e];
    }
    Eigen::VectorXd mean = Eigen::VectorXd::Zero(3), d_mean = Eigen::VectorXd::Zero(3);
    Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(3, 3);
    for (std::size_t e = 0; e < gm.size(); ++e) {
      const Eigen::VectorXd local = gm[e].mean_x + gm[e].slope * (s - gm[e].mean_s);
      mean = mean + beta[e] * local;
      d_mean = d_mean + beta[e] * (gamma[e] - mean_gamma) * local + beta[e] * gm[e].slope;
      cov = cov + beta[e] * beta[e] * gm[e].cond_cov;
    }
    cov = cov + cov_floor_ * Eigen::MatrixXd::Identity(3, 3);

    const Eigen::VectorXd pull = stiffness_ * (hand - mean) + damping_ * hand_vel;
    const double den = d_mean.dot(damping_ * d_mean) + lambda_;
    const double rate = std::clamp(d_mean.dot(pull) / den, -max_rate_, max_rate_);
    const double next = std::clamp(s + rate * dt_, 0.0, 1.0);
    const Eigen::VectorXd cart_vel = d_mean * ((next - s) / dt_);
    forces.push_back(stiffness_ * (mean - hand) + damping_ * (cart_vel - hand_vel));
    phase_[g] = next;

    const Eigen::LLT<Eigen::MatrixXd> llt(cov);
    valid[g] = llt.info() == Eigen::Success;
    if (valid[g]) {
      const Eigen::VectorXd y = llt.matrixL().solve(hand - mean);
      maha[g] = y.squaredNorm();
      log_det[g] = 2 * llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
    }
  }

  // Weights by mode, resultant force, envelope.
  std::vector<double> w(guides, 0.0);
  if (mode_ != GuideMode::zero) {
    std::vector<double> log_g(guides);
    double g_max = -std::numeric_limits<double>::infinity();
    for (std::size_t g = 0; g < guides; ++g) {
      if (!valid[g]) continue;
      log_g[g] = -0.5 * (maha[g] + log_det[g]);
      g_max = std::max(g_max, log_g[g]);
    }
    double sum = 0;
    for (std::size_t g = 0; g < guides; ++g) {
      if (!valid[g]) continue;
      w[g] = std::exp(log_g[g] - g_max);
      sum += w[g];
    }
    for (std::size_t g = 0; g < guides; ++g) {
      if (!valid[g]) continue;
      w[g] /= sum;
      if (mode_ == GuideMode::soft) w[g] *= std::exp(-0.5 * maha[g]);
    }
  }
  Eigen::VectorXd force = Eigen::VectorXd::Zero(3);
  for (std::size_t g = 0; g < guides; ++g) {
    if (w[g] != 0) force = force + w[g] * forces[g];
  }
  if (force.norm() > force_cap_) force = force * (force_cap_ / force.norm());
  const Eigen::VectorXd wanted = gravity_torque + jac.transpose() * force;
  Eigen::VectorXd torque = previous_torque_;
  for (Eigen::Index i = 0; i < n; ++i) {
    torque(i) += std::clamp(wanted(i) - previous_torque_(i), -torque_step_, torque_step_);
  }
  previous_torque_ = torque;
  out_.torque_nm = torque;
  out_.force_n = force;
  out_.phase = phase_;
  out_.weight = w;
  return out_;
}

}  // namespace pvg::bench
