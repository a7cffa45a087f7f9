// The guide engine's behaviour in each mode, on the bundled arm, for float and double.
#include <gtest/gtest.h>

#include <cmath>

#include "bundled.hpp"
#include "pvg/host/scripted_hand.hpp"
#include "pvg/guide/engine.hpp"

namespace pvg {
namespace {

template <typename S>
class EngineTest : public ::testing::Test {
 protected:
  using Engine = GuideEngine<S>;
  using Joints = typename Engine::JointVector;

  static ControllerParams<S> params(GuideMode mode) {
    ControllerParams<S> p;
    p.default_mode = mode;
    return p;
  }
  void SetUp() override { ASSERT_EQ(engine.configure(params(GuideMode::hard), chain()), Status::ok); }
  static typename Engine::Chain chain() { return convert_chain<S>(test::bundled_robot().chain); }
  void add(const host::CoreGmr& m) { ASSERT_EQ(engine.add_guide(convert_model<S>(m)), Status::ok); }

  static Joints joints(const VecN<double, config::kMaxDof>& q) {
    Joints out;
    for (int i = 0; i < config::kMaxDof; ++i) out(i) = math::cst<S>(q(i));
    return out;
  }
  // Ticks with the hand held still at q.
  const typename Engine::Output& hold(const VecN<double, config::kMaxDof>& q, int ticks) {
    for (int k = 0; k < ticks - 1; ++k) engine.tick(joints(q), Joints::Zero());
    return engine.tick(joints(q), Joints::Zero());
  }
  // A joint configuration that puts the tool at `target`.
  static VecN<double, config::kMaxDof> reach(const Vec3<double>& target) {
    host::ScriptedHand hand(test::bundled_robot().chain, host::panda_ready_pose());
    for (int i = 0; i < 200; ++i) hand.move_to(target);
    EXPECT_LT((hand.tool_position() - target).norm(), 1e-6);
    return hand.q();
  }
  static double d(S v) { return math::to_double(v); }

  Engine engine;
};

using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(EngineTest, Scalars);

// A copy of a model moved by `offset` metres.
host::CoreGmr shifted(host::CoreGmr m, const Vec3<double>& offset) {
  for (int e = 0; e < m.count; ++e) m.components[static_cast<std::size_t>(e)].mean_x += offset;
  return m;
}

TYPED_TEST(EngineTest, FarFromEveryGuideHardPicksTheNearestAndSoftGivesExactlyZero) {
  const auto guides = test::bundled_guides();
  // Σ_vm ≥ floor (5 mm)²; 5 km and 6 km away is about 10⁶ σ.
  this->add(shifted(guides[0], {5000.0, 0, 0}));
  this->add(shifted(guides[1], {-6000.0, 0, 0}));
  const auto q = host::panda_ready_pose();

  const auto& hard = this->hold(q, 5);
  for (int n = 0; n < 2; ++n) EXPECT_TRUE(std::isfinite(this->d(hard.weight[static_cast<std::size_t>(n)])));
  EXPECT_NEAR(this->d(hard.weight[0]) + this->d(hard.weight[1]), 1.0, 1e-6);
  EXPECT_EQ(this->d(hard.weight[0]), 1.0);  // the nearer guide takes all
  EXPECT_TRUE(all_finite(hard.force_n));
  EXPECT_NEAR(this->d(hard.force_n.norm()), 50.0, 1e-3);  // pulled at the cap
  EXPECT_GT(this->d(hard.force_n.x()), 0.0);              // towards +x, the nearer guide

  this->engine.set_mode(GuideMode::soft);
  const auto& soft = this->hold(q, 60);
  EXPECT_EQ(this->d(soft.weight[0]), 0.0);
  EXPECT_EQ(this->d(soft.weight[1]), 0.0);
  EXPECT_EQ(soft.force_n, Vec3<TypeParam>::Zero());
  for (int i = 0; i < 7; ++i) EXPECT_EQ(soft.torque_nm(i), soft.gravity_nm(i)) << "joint " << i;
}

TYPED_TEST(EngineTest, ZeroModeIsGravityCompensation) {
  for (const auto& g : test::bundled_guides()) this->add(g);
  this->engine.set_mode(GuideMode::zero);
  const auto q = this->reach({0.45, 0.05, 0.40});  // between the guides, off both
  const auto& out = this->hold(q, 60);
  EXPECT_EQ(out.force_n, Vec3<TypeParam>::Zero());
  const auto pose = forward_kinematics(this->engine.chain(), this->joints(q));
  const auto g = gravity_torques(this->engine.chain(), pose);
  for (int i = 0; i < 7; ++i) EXPECT_EQ(out.torque_nm(i), g(i)) << "joint " << i;
}

TYPED_TEST(EngineTest, CartFollowsAHandMovingAlongItsRailAndStaysOnIt) {
  const auto guides = test::bundled_guides();
  this->add(guides[0]);
  host::ScriptedHand hand(test::bundled_robot().chain, host::panda_ready_pose());
  const auto rail = [&](double s) { return evaluate_gmr(guides[0], s, 0.0).mean; };
  for (int i = 0; i < 100; ++i) hand.move_to(rail(0.0));
  auto q_prev = hand.q();
  constexpr int kTicks = 3000;  // 3 s out along the rail, then 1 s past its end
  double max_gap = 0, last_phase = 0;
  for (int k = 0; k <= kTicks + 1000; ++k) {
    const double u = std::min(1.0, static_cast<double>(k) / kTicks);
    const double s_hand = u * u * u * (10 - 15 * u + 6 * u * u);
    Vec3<double> target = rail(s_hand);
    if (k > kTicks) target += Vec3<double>(0.1 * (k - kTicks) / 1000.0, 0, 0);  // push past the end
    hand.move_to(target);
    const auto qd = ((hand.q() - q_prev) * 1000.0).eval();
    q_prev = hand.q();
    const auto& out = this->engine.tick(this->joints(hand.q()), this->joints(qd));
    const double s = this->d(out.phase[0]);
    ASSERT_GE(s, 0.0);
    ASSERT_LE(s, 1.0);
    if (k <= kTicks) max_gap = std::max(max_gap, (rail(s) - hand.tool_position()).norm());
    last_phase = s;
  }
  EXPECT_LT(max_gap, 0.005) << "the cart lags the hand";
  EXPECT_EQ(last_phase, 1.0);
}

TYPED_TEST(EngineTest, PullingAwayFromTheRailGivesARestoringSpringForce) {
  const auto guides = test::bundled_guides();
  this->add(guides[0]);
  const auto on = evaluate_gmr(guides[0], 0.5, 0.0);
  // 3 cm off the rail, perpendicular to it.
  const Vec3<double> normal = cross(on.d_mean_ds, Vec3<double>(Vec3<double>::UnitY())).normalized();
  ASSERT_EQ(this->engine.set_phase(0, math::cst<TypeParam>(0.5)), Status::ok);
  const auto q = this->reach(on.mean + 0.03 * normal);
  const auto& out = this->engine.tick(this->joints(q), TestFixture::Joints::Zero());
  const Vec3<double> f(this->d(out.force_n.x()), this->d(out.force_n.y()), this->d(out.force_n.z()));
  EXPECT_NEAR(f.norm(), 400.0 * 0.03, 0.5);  // K = 400 N/m
  EXPECT_GT(f.normalized().dot(-normal), 0.99);  // back towards the rail
  EXPECT_NEAR(this->d(out.phase[0]), 0.5, 1e-3);  // and the cart does not run off
}

TYPED_TEST(EngineTest, TwoGuidesThatMeetAtTheStartShareTheWeight) {
  const auto guides = test::bundled_guides();
  this->add(guides[0]);
  this->add(guides[1]);
  // Midway between the two carts at s = 0 (they are a few mm apart there).
  const Vec3<double> start = 0.5 * (evaluate_gmr(guides[0], 0.0, 0.0).mean + evaluate_gmr(guides[1], 0.0, 0.0).mean);
  const auto& out = this->engine.tick(this->joints(this->reach(start)), TestFixture::Joints::Zero());
  EXPECT_NEAR(this->d(out.weight[0]), 0.5, 0.02);
  EXPECT_NEAR(this->d(out.weight[1]), 0.5, 0.02);
}

TYPED_TEST(EngineTest, HardModeWeightsGoToTheGuideTheHandIsOn) {
  const auto guides = test::bundled_guides();
  this->add(guides[0]);
  this->add(guides[1]);
  ASSERT_EQ(this->engine.set_phase(0, math::cst<TypeParam>(0.75)), Status::ok);
  ASSERT_EQ(this->engine.set_phase(1, math::cst<TypeParam>(0.75)), Status::ok);
  const auto& out = this->engine.tick(this->joints(this->reach(evaluate_gmr(guides[1], 0.75, 0.0).mean)),
                                      TestFixture::Joints::Zero());
  EXPECT_GT(this->d(out.weight[1]), 0.999);
  EXPECT_NEAR(this->d(out.weight[0]) + this->d(out.weight[1]), 1.0, 1e-6);
}

TYPED_TEST(EngineTest, NonFiniteJointInputGivesNoGuideForceAndHoldsTheTorque) {
  for (const auto& g : test::bundled_guides()) this->add(g);
  const auto q = host::panda_ready_pose();
  const auto before = this->hold(q, 30).torque_nm;
  auto bad = this->joints(q);
  bad(3) = std::numeric_limits<TypeParam>::quiet_NaN();
  const auto& out = this->engine.tick(bad, TestFixture::Joints::Zero());
  EXPECT_TRUE(out.faults.has(TickFault::non_finite_input));
  EXPECT_EQ(out.force_n, Vec3<TypeParam>::Zero());
  EXPECT_EQ(out.torque_nm, before);
  auto bad_vel = TestFixture::Joints::Zero().eval();
  bad_vel(0) = std::numeric_limits<TypeParam>::infinity();
  EXPECT_TRUE(this->engine.tick(this->joints(q), bad_vel).faults.has(TickFault::non_finite_input));
}

TYPED_TEST(EngineTest, ForceIsCappedAndTorqueStepsAreRateLimited) {
  this->add(test::bundled_guides()[0]);
  // Start 25 cm off the guide: K·d = 100 N wanted, 50 N allowed.
  const auto q = this->reach({0.307, -0.25, 0.487});
  auto prev = TestFixture::Joints::Zero().eval();
  bool capped = false, limited = false;
  for (int k = 0; k < 200; ++k) {
    const auto& out = this->engine.tick(this->joints(q), TestFixture::Joints::Zero());
    ASSERT_LE(this->d(out.force_n.norm()), 50.0 + 1e-4);
    for (int i = 0; i < 7; ++i) ASSERT_LE(std::fabs(this->d(out.torque_nm(i) - prev(i))), 1.0 + 1e-5);
    capped |= out.faults.has(TickFault::force_capped);
    limited |= out.faults.has(TickFault::torque_rate_limited);
    prev = out.torque_nm;
  }
  EXPECT_TRUE(capped);
  EXPECT_TRUE(limited);  // the command starts from zero, as the drives expect
}

TYPED_TEST(EngineTest, SetUpErrorsAreReported) {
  typename TestFixture::Engine e;
  auto p = TestFixture::params(GuideMode::hard);
  p.force_cap_n = math::cst<TypeParam>(-1.0);
  EXPECT_EQ(e.configure(p, TestFixture::chain()), Status::invalid_parameter);
  p = TestFixture::params(GuideMode::hard);
  p.stiffness_n_per_m(0, 1) = math::cst<TypeParam>(5.0);  // not symmetric
  EXPECT_EQ(e.configure(p, TestFixture::chain()), Status::invalid_parameter);
  auto c = TestFixture::chain();
  c.dof = 0;
  EXPECT_EQ(e.configure(TestFixture::params(GuideMode::hard), c), Status::no_joints);

  const auto m = convert_model<TypeParam>(test::bundled_guides()[0]);
  for (int n = 0; n < TestFixture::Engine::kMaxGuides; ++n) ASSERT_EQ(this->engine.add_guide(m), Status::ok);
  EXPECT_EQ(this->engine.add_guide(m), Status::too_many_guides);
  this->engine.clear_guides();
  auto empty = m;
  empty.count = 0;
  EXPECT_EQ(this->engine.add_guide(empty), Status::empty_guide);
  auto nan = m;
  nan.components[1].slope.y() = std::numeric_limits<TypeParam>::quiet_NaN();
  EXPECT_EQ(this->engine.add_guide(nan), Status::non_finite_value);
  auto lower_nan = m;  // the table keeps C's upper triangle: a NaN below it must still be refused
  lower_nan.components[0].cond_cov(2, 0) = std::numeric_limits<TypeParam>::quiet_NaN();
  EXPECT_EQ(this->engine.add_guide(lower_nan), Status::non_finite_value);
  EXPECT_EQ(this->engine.set_phase(0, math::cst<TypeParam>(0.5)), Status::bad_guide_index);
}

// A hot swap (swap_guides): the kept carts carry on exactly as without the swap, whatever
// their new index; a new guide's cart starts at the sampled phase nearest the hand; the
// torque command carries on. A refused guide leaves the engine without guides.
TYPED_TEST(EngineTest, ASwapKeepsTheKeptCartsExactlyAndStartsANewOneNearTheHand) {
  using S = TypeParam;
  using Model = typename TestFixture::Engine::Model;
  const auto guides = test::bundled_guides();
  this->add(guides[0]);
  this->add(guides[1]);
  const auto q = TestFixture::reach(evaluate_gmr(guides[0], 0.4, 0.0).mean);
  this->hold(q, 400);  // guide 0's cart settles at the hand
  auto twin = this->engine;  // the same engine, not swapped
  const std::array<Model, 3> next = {compile_gmr(convert_model<S>(guides[1])), compile_gmr(convert_model<S>(guides[0])),
                                     compile_gmr(convert_model<S>(guides[0]))};
  std::array<int, config::kMaxGuides> from{};
  from.fill(-1);
  from[0] = 1;  // guide 1 moves to index 0, guide 0 to 1; index 2 is new
  from[1] = 0;
  const auto load = [&](int n, Model& out) noexcept {
    out = next[static_cast<std::size_t>(n)];
    return Status::ok;
  };
  ASSERT_EQ(this->engine.swap_guides(3, load, from, TestFixture::joints(q)), Status::ok);
  ASSERT_EQ(this->engine.guide_count(), 3);
  const auto& got = this->engine.tick(TestFixture::joints(q), TestFixture::Joints::Zero());
  const auto& want = twin.tick(TestFixture::joints(q), TestFixture::Joints::Zero());
  EXPECT_EQ(got.phase[0], want.phase[1]);
  EXPECT_EQ(got.phase[1], want.phase[0]);
  EXPECT_EQ(got.guide_force_n[0], want.guide_force_n[1]);
  EXPECT_EQ(got.guide_force_n[1], want.guide_force_n[0]);
  const double step = TestFixture::d(this->engine.params().max_phase_rate_per_s * this->engine.tick_period_s());
  EXPECT_NEAR(TestFixture::d(got.phase[2]), 0.4, 0.5 / 64 + step) << "the sample nearest the hand";
  for (int j = 0; j < this->engine.chain().dof; ++j) {
    EXPECT_LE(std::abs(TestFixture::d(got.torque_nm(j) - want.torque_nm(j))), 2 * TestFixture::d(this->engine.params().torque_step_cap_nm));
  }
  const auto refuse = [](int n, Model&) noexcept { return n == 1 ? Status::invalid_parameter : Status::ok; };
  std::array<int, config::kMaxGuides> none{};
  none.fill(-1);
  EXPECT_EQ(this->engine.swap_guides(2, refuse, none, TestFixture::joints(q)), Status::invalid_parameter);
  EXPECT_EQ(this->engine.guide_count(), 0);
}

}  // namespace
}  // namespace pvg
