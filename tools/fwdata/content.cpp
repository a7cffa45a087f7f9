#include "content.hpp"

#include <array>
#include <cmath>
#include <numbers>

#include "pvg/host/guide_set.hpp"

namespace pvg::fwdata {
namespace {

Engine::Chain float_chain(const host::UrdfChain& robot) { return convert_chain<float>(robot.chain); }

// A straight rail x(s) = start + s·direction·length as a 16-Gaussian GMM over (s, x):
// Gaussian e at s = e/15 with phase spread σ_S, slope a = direction·length and an
// isotropic conditional spread, i.e. Σ = [[σ², σ² aᵀ], [σ² a, c² I + σ² a aᵀ]].
host::Gmm4 rail_gmm(const Vec3<double>& start, const Vec3<double>& direction, const WorstCaseLayout& l) {
  const int count = config::kMaxGaussians;
  const Vec3<double> slope = direction.normalized() * l.rail_length_m;
  const double var_s = l.sigma_phase * l.sigma_phase;
  host::Gmm4 gmm;
  for (int e = 0; e < count; ++e) {
    const double s = count == 1 ? 0.5 : static_cast<double>(e) / (count - 1);
    host::Gaussian4 g;
    g.prior = 1.0 / count;
    g.mean << s, start + s * slope;
    g.covariance.setZero();
    g.covariance(0, 0) = var_s;
    g.covariance.block<3, 1>(1, 0) = var_s * slope;
    g.covariance.block<1, 3>(0, 1) = var_s * slope.transpose();
    g.covariance.block<3, 3>(1, 1) =
        l.spread_m * l.spread_m * Eigen::Matrix3d::Identity() + var_s * slope * slope.transpose();
    gmm.components.push_back(g);
  }
  return gmm;
}

}  // namespace

VecN<double, config::kMaxDof> worst_case_pose(const WorstCaseLayout& layout) {
  VecN<double, config::kMaxDof> q = VecN<double, config::kMaxDof>::Zero();
  for (int j = 0; j < config::kMaxDof && j < 7; ++j) q(j) = layout.joint_angles_rad[static_cast<std::size_t>(j)];
  return q;
}

Vec3<double> worst_case_hand_m(const host::UrdfChain& robot, const WorstCaseLayout& layout) {
  return forward_kinematics(robot.chain, worst_case_pose(layout)).tool_position;
}

std::string bundled_content(const host::UrdfChain& robot, const std::string& guides_path, Content& out) {
  host::GuideSet set;
  if (std::string e = host::read_guide_set(guides_path, set); !e.empty()) return e;
  out.name = "bundled";
  out.summary = "host/data: panda_like.urdf and two_guides.json (" + std::to_string(set.guides.size()) +
                " guides), default controller parameters";
  out.chain = float_chain(robot);
  out.params = Engine::Params{};
  out.guides.clear();
  for (const host::Guide& g : set.guides) {
    host::CoreGmr m;
    if (std::string e = host::precompute_gmr(g.gmm, m); !e.empty()) return guides_path + ": " + e;
    out.guides.push_back(convert_model<float>(m));
  }
  return {};
}

std::string worst_case_content(const host::UrdfChain& robot, const WorstCaseLayout& l, Content& out) {
  out.name = "worst_case";
  out.summary = "synthetic: " + std::to_string(config::kMaxGuides) + " straight rails × " +
                std::to_string(config::kMaxGaussians) + " Gaussians around the hand point, panda_like.urdf";
  out.chain = float_chain(robot);
  out.params = Engine::Params{};
  out.params.default_mode = GuideMode::soft;
  out.guides.clear();
  const double floor_m2 = static_cast<double>(out.params.cov_floor_m2);
  const Vec3<double> hand = worst_case_hand_m(robot, l);
  for (int n = 0; n < config::kMaxGuides; ++n) {
    // Rails in different directions, each passing the hand at its mid phase at a
    // distance chosen so that the hand's d² there is first + n·step.
    const double angle = 2 * std::numbers::pi * n / config::kMaxGuides;
    const Vec3<double> offset_dir = Vec3<double>(std::cos(angle), std::sin(angle), n % 2 == 0 ? 0.3 : -0.3).normalized();
    const Vec3<double> rail_dir = cross(offset_dir, Vec3<double>(Vec3<double>::UnitZ())).normalized();
    // Σ_vm where the carts sit does not depend on where the rail is: measure it on a
    // rail through the hand (the grid of Gaussians is symmetric about mid phase).
    host::CoreGmr probe;
    if (std::string e = host::precompute_gmr(rail_gmm(hand - 0.5 * l.rail_length_m * rail_dir, rail_dir, l), probe);
        !e.empty()) {
      return "worst-case guide " + std::to_string(n) + ": " + e;
    }
    const double var_m2 = evaluate_gmr(probe, 0.5 + l.phase_offset, floor_m2).cov(0, 0);
    const double d2 = l.first_mahalanobis_sq + l.mahalanobis_step * n;
    const Vec3<double> mid = hand + std::sqrt(d2 * var_m2) * offset_dir;
    host::CoreGmr m;
    if (std::string e = host::precompute_gmr(rail_gmm(mid - 0.5 * l.rail_length_m * rail_dir, rail_dir, l), m);
        !e.empty()) {
      return "worst-case guide " + std::to_string(n) + ": " + e;
    }
    out.guides.push_back(convert_model<float>(m));
  }
  return {};
}

}  // namespace pvg::fwdata
