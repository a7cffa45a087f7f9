// Random guide sets shaped like trained guides, and random arm states around them, for
// the fixed-point and float accuracy tests. A guide is a smooth path between two hand
// positions the arm reaches, covered by 2–16 Gaussians along the phase (σ_S about the
// spacing), each with a spatial covariance of σ between 2 mm and 10 cm, as EM would fit
// to demonstrations of that path; it goes through host::precompute_gmr like a real one.
#pragma once

#include <random>
#include <vector>

#include "pvg/host/gmm.hpp"
#include "pvg/host/urdf_chain.hpp"

namespace pvg::test {

using Joints = VecN<double, config::kMaxDof>;

struct RandomGuide {
  host::CoreGmr model;
  Joints start_q, end_q;  // the path runs (roughly) from FK(start_q) to FK(end_q)
};

class GuideFactory {
 public:
  GuideFactory(const host::UrdfChain& robot, std::uint64_t seed);

  // A random configuration within the joint limits, near the Panda's ready pose.
  Joints random_q();
  // gaussians = 0: a random count in 2..16.
  RandomGuide random_guide(int gaussians = 0);
  // q near the joint-space segment of `guide` at parameter u (the hand near its path).
  Joints q_near(const RandomGuide& guide, double u, double spread_rad);

  std::mt19937_64& rng() { return rng_; }
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  double normal(double sd) { return std::normal_distribution<double>(0.0, sd)(rng_); }
  int integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }

 private:
  Joints clamp_to_limits(Joints q) const;
  const host::UrdfChain& robot_;
  std::mt19937_64 rng_;
};

// v rounded to the grid of the fixed engine scalar, so every scalar gets the same input.
double on_fixed_grid(double v);

}  // namespace pvg::test
