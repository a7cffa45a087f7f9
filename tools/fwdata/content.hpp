// The contents the firmware test images run: the bundled arm and guides, and a
// synthetic set that fills every limit (8 guides × 16 Gaussians × 7 joints), laid out
// so that a hand at one point drives the tick through its most expensive paths.
#pragma once

#include <string>

#include "pvg/host/urdf_chain.hpp"
#include "scenario.hpp"

namespace pvg::fwdata {

// The point the hand holds in the worst-case scenario [m], and how the synthetic
// guides sit around it.
struct WorstCaseLayout {
  Vec3<double> hand_m{0.45, 0.0, 0.40};
  double rail_length_m = 0.4;       // each guide is a straight rail this long
  double spread_m = 0.012;          // isotropic conditional spread of each Gaussian
  double sigma_phase = 0.04;        // σ_S of each Gaussian (spacing 1/15)
  double first_mahalanobis_sq = 180;  // d² of guide 0 at the hand; guide n: + 3n
  double mahalanobis_step = 3;
};

// Returns an empty string or what went wrong (file and field).
std::string bundled_content(const host::UrdfChain& robot, const std::string& guides_path, Content& out);
std::string worst_case_content(const host::UrdfChain& robot, const WorstCaseLayout& layout, Content& out);

}  // namespace pvg::fwdata
