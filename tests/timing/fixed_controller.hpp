// The tick's equations as a competent engineer would write them without the core's
// design, for the latency comparison only: double, fixed-size Eigen (Vector3d,
// Matrix3d, a 3×7 Jacobian), std::array, no heap, the model's constants used as stored
// (prior, phase normaliser, inverse phase variance per Gaussian). What it does
// differently from the core (pvg/guide/engine.hpp, numerics.hpp):
//   - the chain's rotations from Eigen's AngleAxis::toRotationMatrix (the core: its own
//     Rodrigues form, robot/chain.hpp's axis_rotation);
//   - each guide's GMR in four loops with std::array scratch and std::exp (the core's
//     evaluate_gmr: math::exp, the 15 sums accumulated in locals, gmr/evaluate.hpp);
//   - Eigen's LLT of each 3×3 covariance and a log of its diagonal (the core: a
//     closed-form Cholesky3 and its log-determinant);
//   - every temporary a fixed-size Eigen object; the non-finite input paths left out.
// Same equations in the same order as the core (eq. 6, 7, 13–20, the force cap and the
// torque-step limit).
#pragma once

#include <Eigen/Dense>
#include <array>

#include "pvg/guide/engine.hpp"

namespace pvg::bench {

class FixedController {
 public:
  static constexpr int kDof = config::kMaxDof;
  static constexpr int kGuides = config::kMaxGuides;
  static constexpr int kGaussians = config::kMaxGaussians;
  using JointVector = Eigen::Matrix<double, kDof, 1>;

  struct Output {
    JointVector torque_nm = JointVector::Zero();
    Eigen::Vector3d force_n = Eigen::Vector3d::Zero();
    std::array<double, kGuides> phase{}, weight{};
  };

  FixedController(const ChainModel<double, kDof>& chain, const std::vector<GmrModel<double, kGaussians>>& guides,
                  const ControllerParams<double>& params);

  void reset();
  void set_mode(GuideMode mode) { mode_ = mode; }
  void set_phase(int guide, double s) { phase_[static_cast<std::size_t>(guide)] = s; }
  const Output& tick(const JointVector& q_rad, const JointVector& qd_radps);
  const Output& last_output() const { return out_; }

 private:
  struct Joint {
    Eigen::Matrix3d origin_rotation;
    Eigen::Vector3d origin_position, axis, com;
    double mass = 0;
  };
  struct Gaussian {
    double log_prior, mean_s, inv_var_s, log_norm_s;
    Eigen::Vector3d mean_x, slope;
    Eigen::Matrix3d cond_cov;
  };
  struct Guide {
    int count = 0;
    std::array<Gaussian, kGaussians> gaussians;
  };
  int dof_ = 0, guides_ = 0;
  std::array<Joint, kDof> joints_;
  Eigen::Vector3d tool_point_, gravity_;
  std::array<Guide, kGuides> guide_;
  Eigen::Matrix3d stiffness_, damping_;
  double cov_floor_, force_cap_, torque_step_, lambda_, max_rate_, dt_;
  GuideMode mode_ = GuideMode::hard;
  std::array<double, kGuides> phase_{};
  JointVector previous_torque_ = JointVector::Zero();
  Output out_;
};

}  // namespace pvg::bench
