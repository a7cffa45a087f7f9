#include "random_guides.hpp"

#include "pvg/fixed/formats.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <Eigen/Geometry>

namespace pvg::test {

GuideFactory::GuideFactory(const host::UrdfChain& robot, std::uint64_t seed) : robot_(robot), rng_(seed) {}

Joints GuideFactory::clamp_to_limits(Joints q) const {
  for (int i = 0; i < robot_.chain.dof; ++i) {
    const auto& lim = robot_.joints[static_cast<std::size_t>(i)];
    q(i) = std::clamp(q(i), lim.lower_rad + 0.01, lim.upper_rad - 0.01);
  }
  return q;
}

Joints GuideFactory::random_q() {
  constexpr double pi = std::numbers::pi;
  const double ready[7] = {0, -pi / 4, 0, -3 * pi / 4, 0, pi / 2, pi / 4};
  Joints q = Joints::Zero();
  for (int i = 0; i < robot_.chain.dof; ++i) q(i) = ready[i] + uniform(-0.7, 0.7);
  return clamp_to_limits(q);
}

Joints GuideFactory::q_near(const RandomGuide& guide, double u, double spread_rad) {
  Joints q = guide.start_q + u * (guide.end_q - guide.start_q);
  for (int i = 0; i < robot_.chain.dof; ++i) q(i) += normal(spread_rad);
  return clamp_to_limits(q);
}

RandomGuide GuideFactory::random_guide(int gaussian_count) {
  RandomGuide out;
  out.start_q = random_q();
  out.end_q = clamp_to_limits(out.start_q + (random_q() - out.start_q) * uniform(0.3, 1.0));
  const int samples = 64;
  // The hand's path in the workspace when the joints move linearly: a curved path.
  std::vector<Vec3<double>> path;
  for (int k = 0; k <= samples; ++k) {
    const double u = static_cast<double>(k) / samples;
    path.push_back(forward_kinematics(robot_.chain, Joints(out.start_q + u * (out.end_q - out.start_q))).tool_position);
  }
  const auto at = [&](double s) {
    const double x = std::clamp(s, 0.0, 1.0) * samples;
    const int k = std::min(static_cast<int>(x), samples - 1);
    const double f = x - k;
    return Vec3<double>((1 - f) * path[static_cast<std::size_t>(k)] + f * path[static_cast<std::size_t>(k + 1)]);
  };

  const int gaussians = gaussian_count > 0 ? gaussian_count : integer(2, 16);
  const double sigma_guide = std::exp(uniform(std::log(0.002), std::log(0.1)));  // [m]
  host::Gmm4 gmm;
  double prior_sum = 0;
  for (int e = 0; e < gaussians; ++e) {
    host::Gaussian4 g;
    const double spacing = 1.0 / gaussians;
    const double mean_s = (e + 0.5 + uniform(-0.2, 0.2)) * spacing;
    const double sigma_s = spacing * uniform(0.35, 0.7);
    const Vec3<double> velocity = (at(mean_s + 0.01) - at(mean_s - 0.01)) / 0.02;  // dx/ds [m/phase]
    // C_e = R diag(σ²) Rᵀ, σ per axis around the guide's scale, within [2 mm, 10 cm].
    Vec3<double> sigma;
    for (int a = 0; a < 3; ++a) sigma(a) = std::clamp(sigma_guide * std::exp(uniform(-0.7, 0.7)), 0.002, 0.1);
    Eigen::Quaterniond rot(normal(1), normal(1), normal(1), normal(1));
    rot.normalize();
    const Eigen::Matrix3d r = rot.toRotationMatrix();
    const Eigen::Matrix3d cond = r * sigma.array().square().matrix().asDiagonal() * r.transpose();
    const double var_s = sigma_s * sigma_s;
    g.prior = uniform(0.5, 1.5);
    prior_sum += g.prior;
    g.mean << mean_s, at(mean_s);
    g.covariance(0, 0) = var_s;
    g.covariance.block<3, 1>(1, 0) = var_s * velocity;
    g.covariance.block<1, 3>(0, 1) = var_s * velocity.transpose();
    g.covariance.block<3, 3>(1, 1) = var_s * velocity * velocity.transpose() + cond;
    gmm.components.push_back(g);
  }
  for (auto& g : gmm.components) g.prior /= prior_sum;
  if (const std::string e = host::precompute_gmr(gmm, out.model); !e.empty()) {
    throw std::runtime_error("random guide rejected by precompute_gmr: " + e);
  }
  return out;
}

double on_fixed_grid(double v) {
  return std::ldexp(std::round(std::ldexp(v, fixed::kScalarFracBits)), -fixed::kScalarFracBits);
}

}  // namespace pvg::test
