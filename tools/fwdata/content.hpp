// The contents the firmware test images run: the bundled arm and guides, and a
// synthetic set that fills every limit (8 guides × 16 Gaussians × 7 joints), laid out
// so that a hand at one point drives the tick through its most expensive paths.
#pragma once

#include <string>

#include "pvg/host/urdf_chain.hpp"
#include "scenario.hpp"

namespace pvg::fwdata {

// The arm's pose in the worst-case scenario, and how the synthetic guides sit around
// the hand point it gives.
struct WorstCaseLayout {
  // Inside the URDF's limits, with |q| ≥ 3π/4 wherever the range allows (all but joint
  // 2): sinf/cosf then take their longest in-range path (Cody–Waite reduction).
  std::array<double, 7> joint_angles_rad{2.6, 1.5, -2.6, -2.6, 2.6, 2.6, 2.6};
  double rail_length_m = 0.4;       // each guide is a straight rail this long
  double spread_m = 0.012;          // isotropic conditional spread of each Gaussian
  double sigma_phase = 0.04;        // σ_S of each Gaussian (spacing 1/15)
  // d² of guide n at the hand: first + n·step, all inside [174.7, 207.9], where the soft
  // factor exp(−½d²) is subnormal (expf's slowest path), and 4 apart, so that the blend's
  // runner-up trails the maximum by more than ln2/2 (expf reduces its argument).
  double first_mahalanobis_sq = 178;
  double mahalanobis_step = 4;
  double phase_offset = 0.018;      // the carts sit this far either side of mid phase
};

VecN<double, config::kMaxDof> worst_case_pose(const WorstCaseLayout& layout);
Vec3<double> worst_case_hand_m(const host::UrdfChain& robot, const WorstCaseLayout& layout);

// Returns an empty string or what went wrong (file and field).
std::string bundled_content(const host::UrdfChain& robot, const std::string& guides_path, Content& out);
std::string worst_case_content(const host::UrdfChain& robot, const WorstCaseLayout& layout, Content& out);

}  // namespace pvg::fwdata
