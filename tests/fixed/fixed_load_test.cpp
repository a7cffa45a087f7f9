// Loading the canonical (double) model, parameters and chain into the fixed-point
// representation: every LoadError, and the engine's own checks of fixed inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <string>

#include "pvg/fixed/engine.hpp"
#include "pvg/fixed/load.hpp"
#include "bundled.hpp"
#include "random_guides.hpp"

namespace pvg {
namespace {

using fixed::LoadError;
using Model = fixed::GuideModel<config::kMaxGaussians>;

const host::UrdfChain& robot() { return test::bundled_robot(); }

host::CoreGmr valid_model() {
  const host::UrdfChain& r = robot();
  test::GuideFactory factory(r, 3);
  return factory.random_guide().model;
}

LoadError load(const host::CoreGmr& m, double floor = 2.5e-5) {
  Model out;
  return fixed::to_fixed_model(m, floor, out);
}

TEST(FixedLoad, AcceptsATrainedLikeModelAndKeepsItsValues) {
  const host::CoreGmr m = valid_model();
  Model out;
  ASSERT_EQ(fixed::to_fixed_model(m, 2.5e-5, out), LoadError::ok);
  EXPECT_EQ(out.count, m.count);
  const double unit = std::ldexp(1.0, out.cov_scale);
  for (int e = 0; e < m.count; ++e) {
    const auto& a = m.components[static_cast<std::size_t>(e)];
    const auto& b = out.components[static_cast<std::size_t>(e)];
    EXPECT_NEAR(b.mean_s.to_double(), a.mean_s, 1e-9);
    EXPECT_NEAR(std::ldexp(b.inv_var_mantissa.to_double(), b.inv_var_exponent), a.inv_var_s, 1e-9 * a.inv_var_s);
    EXPECT_NEAR(b.log_coef.to_double(), a.log_prior + a.log_norm_s, 1e-8);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(b.mean_x(i).to_double(), a.mean_x(i), 1e-8);
      EXPECT_NEAR(b.slope(i).to_double(), a.slope(i), 1e-8);
      for (int j = 0; j < 3; ++j) {
        const fixed::Unit cij = b.cond_cov[upper_index(std::min(i, j), std::max(i, j))];
        EXPECT_NEAR(cij.to_double() / (unit * unit), a.cond_cov(i, j), 1e-9 / (unit * unit));
      }
    }
  }
  // The largest covariance entry lands in [1/8, 1/2) of the guide unit.
  double largest = 0;
  for (int e = 0; e < out.count; ++e) {
    for (const fixed::Unit c : out.components[static_cast<std::size_t>(e)].cond_cov) largest = std::max(largest, std::abs(c.to_double()));
  }
  EXPECT_GE(largest, 0.125 - 1e-9);
  EXPECT_LT(largest, 0.5);
}

TEST(FixedLoad, RefusesModelsOutsideTheRepresentableRanges) {
  const host::CoreGmr good = valid_model();
  const auto with = [&](auto change) {
    host::CoreGmr m = good;
    change(m.components[0]);
    return load(m);
  };
  host::CoreGmr empty = good;
  empty.count = 0;
  EXPECT_EQ(load(empty), LoadError::empty_model);
  host::CoreGmr too_many = good;
  too_many.count = config::kMaxGaussians + 1;
  EXPECT_EQ(load(too_many), LoadError::too_many_gaussians);
  EXPECT_EQ(with([](auto& g) { g.mean_x(1) = std::numeric_limits<double>::quiet_NaN(); }), LoadError::non_finite);
  EXPECT_EQ(with([](auto& g) { g.mean_s = 1.7; }), LoadError::phase_mean_out_of_range);
  EXPECT_EQ(with([](auto& g) { g.mean_s = -0.6; }), LoadError::phase_mean_out_of_range);
  EXPECT_EQ(with([](auto& g) { g.inv_var_s = 20000; }), LoadError::phase_too_narrow);
  EXPECT_EQ(with([](auto& g) { g.inv_var_s = 1e-6; }), LoadError::phase_too_wide);
  EXPECT_EQ(with([](auto& g) { g.log_prior = -40; }), LoadError::log_weight_out_of_range);
  EXPECT_EQ(with([](auto& g) { g.mean_x(2) = 4.5; }), LoadError::position_out_of_range);
  EXPECT_EQ(with([](auto& g) { g.slope(0) = -17; }), LoadError::slope_out_of_range);
  EXPECT_EQ(with([](auto& g) { g.cond_cov(0, 0) = 0.6; }), LoadError::covariance_out_of_range);
  host::CoreGmr zero = good;
  for (int e = 0; e < zero.count; ++e) zero.components[static_cast<std::size_t>(e)].cond_cov.setZero();
  EXPECT_EQ(load(zero), LoadError::covariance_out_of_range);
  // A 10 cm guide with a 1 mm floor: 1e-2 / 1e-6 > 1024.
  host::CoreGmr wide = good;
  wide.components[0].cond_cov = Mat3<double>::Identity() * 1e-2;
  EXPECT_EQ(load(wide, 1e-6), LoadError::covariance_range_too_wide);
  EXPECT_EQ(load(wide, 2.5e-5), LoadError::ok);
}

TEST(FixedLoad, ConvertsParametersAndRefusesWhatQ13_18CannotHold) {
  ControllerParams<double> p;
  fixed::Params out;
  ASSERT_EQ(fixed::to_fixed_params(p, out), LoadError::ok);
  EXPECT_EQ(out.cov_floor_q60, fixed::floor_to_q60(2.5e-5));
  EXPECT_EQ(out.stiffness_n_per_m(0, 0), fixed::Scalar(400));
  EXPECT_EQ(out.tick_rate_hz, 1000u);
  p.stiffness_n_per_m = Mat3<double>::Identity() * 5000;  // the documented maximum fits
  EXPECT_EQ(fixed::to_fixed_params(p, out), LoadError::ok);
  p.stiffness_n_per_m = Mat3<double>::Identity() * 6000;
  EXPECT_EQ(fixed::to_fixed_params(p, out), LoadError::parameter_out_of_range);
  p = ControllerParams<double>{};
  p.cov_floor_m2 = 1e-7;  // valid for double (≥ 1e-8) but below the fixed engine's 1e-6
  EXPECT_EQ(fixed::to_fixed_params(p, out), LoadError::parameter_out_of_range);
}

TEST(FixedLoad, ConvertsTheChainAndRefusesOneBeyondRange) {
  const host::UrdfChain& r = robot();
  fixed::Chain<config::kMaxDof> out;
  ASSERT_EQ(fixed::to_fixed_chain(r.chain, out), LoadError::ok);
  EXPECT_EQ(out.dof, r.chain.dof);
  auto heavy = r.chain;
  heavy.joints[2].link_mass_kg = 2000;
  EXPECT_EQ(fixed::to_fixed_chain(heavy, out), LoadError::chain_out_of_range);
  auto moment = r.chain;
  moment.joints[1].link_mass_kg = 800;  // 800 kg at ~1 m: Σ m·reach·g beyond 4096 Nm
  EXPECT_EQ(fixed::to_fixed_chain(moment, out), LoadError::chain_out_of_range);
  auto lng = r.chain;
  lng.joints[3].origin_position.x() = 5;
  EXPECT_EQ(fixed::to_fixed_chain(lng, out), LoadError::chain_out_of_range);
  auto nan = r.chain;
  nan.joints[0].axis.y() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(fixed::to_fixed_chain(nan, out), LoadError::non_finite);
  auto none = r.chain;
  none.dof = 0;
  EXPECT_EQ(fixed::to_fixed_chain(none, out), LoadError::chain_out_of_range);
}

TEST(FixedLoad, EveryErrorHasItsOwnMessage) {
  std::set<std::string> seen;
  for (int v = 0; v <= static_cast<int>(LoadError::chain_out_of_range); ++v) {
    const std::string text = fixed::to_string(static_cast<LoadError>(v));
    EXPECT_NE(text, "unknown load error") << v;
    EXPECT_TRUE(seen.insert(text).second) << text;
  }
}

TEST(FixedEngineChecks, RefuseMalformedFixedInputs) {
  fixed::FixedGuideEngine<> engine;
  fixed::Params p;
  ASSERT_EQ(fixed::to_fixed_params(ControllerParams<double>{}, p), LoadError::ok);
  const host::UrdfChain& r = robot();
  fixed::Chain<config::kMaxDof> chain;
  ASSERT_EQ(fixed::to_fixed_chain(r.chain, chain), LoadError::ok);
  fixed::Params inconsistent = p;
  inconsistent.cov_floor_q60 = fixed::floor_to_q60(1e-4);  // differs from cov_floor_m2
  EXPECT_EQ(engine.configure(inconsistent, chain), Status::invalid_parameter);
  fixed::Params tiny = p;
  tiny.cov_floor_q60 = fixed::floor_to_q60(1e-7);
  tiny.cov_floor_m2 = fixed::Scalar::from_double(1e-7);
  EXPECT_EQ(engine.configure(tiny, chain), Status::invalid_parameter);
  ASSERT_EQ(engine.configure(p, chain), Status::ok);

  Model m;
  ASSERT_EQ(fixed::to_fixed_model(valid_model(), 2.5e-5, m), LoadError::ok);
  Model empty = m;
  empty.count = 0;
  EXPECT_EQ(engine.add_guide(empty), Status::empty_guide);
  Model scale = m;
  scale.cov_scale = 40;
  EXPECT_EQ(engine.add_guide(scale), Status::invalid_parameter);
  Model narrow = m;
  narrow.components[0].inv_var_exponent = 20;
  EXPECT_EQ(engine.add_guide(narrow), Status::invalid_parameter);
  EXPECT_EQ(engine.add_guide(m), Status::ok);
  EXPECT_EQ(engine.guide_count(), 1);
  EXPECT_EQ(engine.tick_period_s(), fixed::Scalar::from_raw(262));  // 2^18 / 1000 rounded
}

}  // namespace
}  // namespace pvg
