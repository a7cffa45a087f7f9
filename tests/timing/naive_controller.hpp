// A deliberately straightforward implementation of the tick's equations, for the
// latency comparison only: double, dynamic-size Eigen (MatrixXd/VectorXd), std::vector,
// Eigen's AngleAxis and LLT — every temporary on the heap, no precomputation beyond
// what the model already stores. Same equations and the same order as the core (eq. 6,
// 7, 13–20, the force cap and torque-step limit); the non-finite input paths are left out.
// What it does differently from the core (pvg/guide/engine.hpp, numerics.hpp), beyond
// what fixed_controller.hpp lists (AngleAxis, LLT, std::exp, the GMR's separate loops):
//   - every vector and matrix dynamic-size, so each expression allocates and sizes are
//     checked at run time; the chain's per-joint results in std::vectors of them;
//   - Eigen's general (BLAS-like) kernels for 3×3 and 3×7 products where the core's
//     fixed sizes unroll;
//   - the log-determinant from a dense copy of the Cholesky factor.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "pvg/guide/engine.hpp"

namespace pvg::bench {

class NaiveController {
 public:
  struct Output {
    Eigen::VectorXd torque_nm;
    Eigen::VectorXd force_n;
    std::vector<double> phase, weight;
  };

  NaiveController(const ChainModel<double, config::kMaxDof>& chain,
                  const std::vector<GmrModel<double, config::kMaxGaussians>>& guides,
                  const ControllerParams<double>& params);

  void reset();
  void set_mode(GuideMode mode) { mode_ = mode; }
  void set_phase(int guide, double s) { phase_[static_cast<std::size_t>(guide)] = s; }
  const Output& tick(const Eigen::VectorXd& q_rad, const Eigen::VectorXd& qd_radps);
  const Output& last_output() const { return out_; }

 private:
  struct Joint {
    Eigen::MatrixXd origin_rotation;
    Eigen::VectorXd origin_position, axis, com;
    double mass = 0;
  };
  struct Gaussian {
    double log_prior, mean_s, inv_var_s, log_norm_s;
    Eigen::VectorXd mean_x, slope;
    Eigen::MatrixXd cond_cov;
  };
  std::vector<Joint> joints_;
  Eigen::VectorXd tool_point_, gravity_;
  std::vector<std::vector<Gaussian>> guides_;
  Eigen::MatrixXd stiffness_, damping_;
  double cov_floor_, force_cap_, torque_step_, lambda_, max_rate_, dt_;
  GuideMode mode_ = GuideMode::hard;
  std::vector<double> phase_;
  Eigen::VectorXd previous_torque_;
  Output out_;
};

}  // namespace pvg::bench
