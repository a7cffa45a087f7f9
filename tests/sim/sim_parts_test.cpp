// The pieces of the simulation on their own: the MuJoCo arm as the drives' plant, the
// simulated person, the path distance the monitor measures with, and the candump and
// CSV writers the simulation logs with.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "pvg/canlog/parse.hpp"
#include "pvg/canlog/write.hpp"
#include "pvg/host/csv_number.hpp"
#include "pvg/host/mujoco_plant.hpp"
#include "pvg/host/person.hpp"
#include "pvg/host/polyline_distance.hpp"
#include "pvg/host/scripted_hand.hpp"
#include "pvg/host/sim_world.hpp"
#include "sim_arm.hpp"

namespace pvg::host {
namespace {

using test::make_arm_at_ready_pose;

TEST(MujocoPlant, BrakesHoldTheArmAndReleasedJointsMoveUnderTorque) {
  auto arm = make_arm_at_ready_pose();
  MujocoPlant plant(*arm);
  ASSERT_EQ(plant.dof(), 7);
  const double q3 = plant.position_rad(3);
  for (int j = 0; j < 7; ++j) EXPECT_TRUE(plant.brake(j));
  for (int k = 0; k < 300; ++k) plant.step(arm->timestep_s());  // no torque, all braked: gravity cannot move it
  EXPECT_DOUBLE_EQ(plant.position_rad(3), q3);
  EXPECT_EQ(plant.velocity_radps(3), 0.0);
  plant.set_brake(3, false);  // joint 3 alone released, no torque: it falls
  for (int k = 0; k < 300; ++k) plant.step(arm->timestep_s());
  EXPECT_GT(std::fabs(plant.position_rad(3) - q3), 0.01);
  EXPECT_DOUBLE_EQ(plant.position_rad(1), panda_ready_pose()(1));  // the others still held
  // A torque on joint 0 alone turns it that way.
  plant.set_brake(0, false);
  plant.set_torque(0, 5.0);
  const double q0 = plant.position_rad(0);
  for (int k = 0; k < 100; ++k) plant.step(arm->timestep_s());
  EXPECT_GT(plant.position_rad(0) - q0, 0.005);
  EXPECT_GT(plant.velocity_radps(0), 0.0);
}

TEST(MujocoPlant, AStepThatIsNoWholeNumberOfModelStepsIsRefused) {
  auto arm = make_arm_at_ready_pose();
  MujocoPlant plant(*arm);
  EXPECT_THROW(plant.step(arm->timestep_s() * 0.5), std::invalid_argument);
  EXPECT_NO_THROW(plant.step(arm->timestep_s() * 2));
  EXPECT_EQ(plant.steps(), 2u);
}

PersonTask far_task() { return {"far", {0.9, 0.4, 0.1}, 0.5}; }

TEST(SimulatedPerson, ForceAndMomentStayBoundedHoweverFarTheToolIs) {
  PersonParams p;
  EpisodeSpec e;
  e.task = 0;
  SimulatedPerson person(p, {far_task()}, e, {0.3, 0, 0.5}, Mat3<double>::Identity(), 0.0);
  double worst_f = 0, worst_m = 0;
  for (double t = 0; t < 5; t += 0.01) {
    const auto w = person.wrench(t, {-1.0, -1.0, 2.0}, {3.0, 0, 0}, Mat3<double>(-Mat3<double>::Identity().eval()), {5, 5, 5});
    worst_f = std::max(worst_f, w.force_n.norm());
    worst_m = std::max(worst_m, w.moment_nm.norm());
  }
  EXPECT_LE(worst_f, p.max_force_n + 1e-9);
  EXPECT_GT(worst_f, 0.9 * p.max_force_n);  // it did push as hard as it may
  EXPECT_LE(worst_m, p.max_moment_nm + 1e-9);
}

// The experiments' users: four, each its own; a user's way of doing the task comes from
// its own seed (another seed, another path); its speed answers how well the tool follows.
TEST(SimulatedPerson, FourUsersWithTheirOwnPathsAndASpeedThatAnswersTheGuidance) {
  const std::vector<SimUser> users = paper_users();
  ASSERT_EQ(users.size(), 4u);
  for (std::size_t i = 0; i < users.size(); ++i) {
    EXPECT_GT(users[i].params.path_spread_m, 0);
    EXPECT_GT(users[i].params.speed_gain, 0);
    for (std::size_t j = 0; j < i; ++j) {
      EXPECT_NE(users[i].seed, users[j].seed);
      EXPECT_NE(users[i].params.stiffness_n_per_m, users[j].params.stiffness_n_per_m);
      EXPECT_NE(users[i].params.duration_s, users[j].params.duration_s);
    }
  }
  const std::vector<PersonTask> tasks = cupboard_person_tasks();
  const Vec3<double> start(0.307, 0, 0.487);
  EpisodeSpec e;
  e.seed = 5;
  const PersonParams& p = users[0].params;
  SimulatedPerson a(p, tasks, e, start, Mat3<double>::Identity(), 0.0);
  e.seed = 6;
  SimulatedPerson b(p, tasks, e, start, Mat3<double>::Identity(), 0.0);
  PersonParams plain = p;
  plain.path_spread_m = 0;
  SimulatedPerson nominal(plain, tasks, e, start, Mat3<double>::Identity(), 0.0);
  const double t_mid = a.motion_start_s() + 0.5 * a.motion_duration_s();
  const Vec3<double> mid = nominal.nominal_path().at(0.5);
  EXPECT_GT(a.nominal_path().distance(mid), 1e-3);  // its own way, not the task's nominal one
  EXPECT_GT((a.nominal_path().at(1.0) - b.nominal_path().at(1.0)).norm(), 1e-3);  // another seed, another goal spot
  EXPECT_LT((a.nominal_path().at(1.0) - tasks[0].goal_m).norm(), 0.03);            // still on the shelf's goal area
  // Tool on the aim: ahead of the plan; tool held 5 cm off it: behind.
  SimulatedPerson on(p, tasks, e, start, Mat3<double>::Identity(), 0.0), off(p, tasks, e, start, Mat3<double>::Identity(), 0.0);
  for (double t = 0; t < t_mid; t += 1e-3) {
    on.wrench(t, on.intended(t), Vec3<double>::Zero(), Mat3<double>::Identity(), Vec3<double>::Zero());
    off.wrench(t, off.intended(t) + Vec3<double>(0, 0, 0.05), Vec3<double>::Zero(), Mat3<double>::Identity(), Vec3<double>::Zero());
  }
  const auto progress_along = [&](const SimulatedPerson& s) {
    // How far along its own path the aim is: the nearest of 400 samples.
    double best = 1e9, at = 0;
    for (int i = 0; i <= 400; ++i) {
      const double d = (s.nominal_path().at(i / 400.0) - s.intended(t_mid)).norm();
      if (d < best) {
        best = d;
        at = i / 400.0;
      }
    }
    return at;
  };
  EXPECT_GT(progress_along(on), progress_along(off) + 0.05);
}

TEST(SimulatedPerson, TheIntendedPathStartsAtTheHandEndsAtTheGoalWithAMinimumJerkProfile) {
  PersonParams p;
  EpisodeSpec e;
  const Vec3<double> start(0.3, 0, 0.5);
  SimulatedPerson person(p, {far_task()}, e, start, Mat3<double>::Identity(), 10.0);
  const double t0 = person.motion_start_s(), dur = person.motion_duration_s();
  EXPECT_GT(t0, 10.0);
  EXPECT_LT((person.intended(10.0) - start).norm(), 1e-12);
  EXPECT_LT((person.intended(t0 + dur + 1) - far_task().goal_m).norm(), 1e-12);
  // Minimum jerk: at rest at both ends, fastest in the middle.
  const auto speed = [&](double t) { return (person.intended(t + 1e-3) - person.intended(t - 1e-3)).norm() / 2e-3; };
  EXPECT_LT(speed(t0 + 0.01 * dur), 0.05 * speed(t0 + 0.5 * dur));
  EXPECT_LT(speed(t0 + 0.99 * dur), 0.05 * speed(t0 + 0.5 * dur));
  // Imperfect: the hand's path is not the nominal one in the middle.
  EXPECT_GT(person.nominal_path().distance(person.intended(t0 + 0.5 * dur)), 1e-4);
}

// The plan's speed through a way point: Catmull–Rom's steps where segments of unequal
// length meet (the cupboard's 5 cm level run after a longer approach); the smooth plan's
// does not. Checked on the path itself, d|p|/du either side of each inner way point.
TEST(WayPath, PerLengthTangentsKeepTheSpeedContinuousThroughAWayPoint) {
  const std::vector<Vec3<double>> points{{0.30, 0, 0.48}, {0.36, 0.06, 0.40}, {0.41, 0.12, 0.31}, {0.46, 0.12, 0.30},
                                         {0.62, 0.12, 0.30}};
  std::vector<double> knots{0};
  for (std::size_t i = 1; i < points.size(); ++i) knots.push_back(knots.back() + (points[i] - points[i - 1]).norm());
  for (double& k : knots) k /= knots.back();
  const auto step_at = [&](const WayPath& path, double u) {  // ratio of the speeds just after and just before u
    constexpr double h = 1e-6;
    const double before = (path.at(u - h) - path.at(u - 2 * h)).norm(), after = (path.at(u + 2 * h) - path.at(u + h)).norm();
    return after / before;
  };
  const WayPath uniform(points), smooth(points, WayPath::Tangents::per_length);
  double worst_uniform = 1, worst_smooth = 1;
  for (std::size_t i = 1; i + 1 < points.size(); ++i) {
    worst_uniform = std::max({worst_uniform, step_at(uniform, knots[i]), 1 / step_at(uniform, knots[i])});
    worst_smooth = std::max({worst_smooth, step_at(smooth, knots[i]), 1 / step_at(smooth, knots[i])});
    EXPECT_LT((smooth.at(knots[i]) - points[i]).norm(), 1e-12);  // still through every way point
  }
  EXPECT_GT(worst_uniform, 1.5);   // the step the smooth plan removes
  EXPECT_LT(worst_smooth, 1.001);
  EXPECT_TRUE(paper_users()[0].params.smooth_plan);  // the experiments' users plan smoothly
}

// A following hand (EpisodeSpec::follows_guide) moves its aim towards a steady pull of the
// guide across its path, about F/k in follow_time_s, and never along the path; a hand that
// does not follow keeps its aim.
TEST(SimulatedPerson, AFollowingHandGivesWayAcrossItsPathToTheGuideItFeels) {
  PersonParams p;
  p.tremor_n = 0;
  p.drift_m = 0;
  const Vec3<double> start(0.3, 0, 0.5);
  EpisodeSpec e;
  e.follows_guide = true;
  SimulatedPerson follower(p, {far_task()}, e, start, Mat3<double>::Identity(), 0.0);
  e.follows_guide = false;
  SimulatedPerson holder(p, {far_task()}, e, start, Mat3<double>::Identity(), 0.0);
  const double t0 = follower.motion_start_s();
  const Vec3<double> pull(0, 0, -10.0);  // [N], steady
  double t = 0;
  for (; t < t0 + p.follow_time_s; t += 1e-3) {
    const Vec3<double> x = follower.intended(t);
    follower.wrench(t, x, Vec3<double>::Zero(), Mat3<double>::Identity(), Vec3<double>::Zero(), pull);
    holder.wrench(t, holder.intended(t), Vec3<double>::Zero(), Mat3<double>::Identity(), Vec3<double>::Zero(), pull);
  }
  const Vec3<double> gave = follower.follow_offset();
  const Vec3<double> tangent = follower.nominal_path().nearest(follower.intended(t)).tangent;
  const double across_pull = (pull - tangent * tangent.dot(pull)).norm() / p.stiffness_n_per_m;  // [m], F/k across
  EXPECT_LT(gave.z(), 0);                                  // towards the pull
  EXPECT_GT(gave.norm(), 0.3 * across_pull);                // a good part of F/k in follow_time_s
  EXPECT_LT(gave.norm(), 1.5 * across_pull);
  EXPECT_LT(std::fabs(gave.dot(tangent)), 1e-3 * gave.norm() + 1e-9);  // not along the path
  EXPECT_EQ(holder.follow_offset().norm(), 0.0);
}

TEST(SimulatedPerson, TheSameSeedGivesTheSamePersonAndAnotherSeedAnother) {
  PersonParams p;
  EpisodeSpec e;
  e.seed = 7;
  SimulatedPerson a(p, {far_task()}, e, {0.3, 0, 0.5}, Mat3<double>::Identity(), 0.0);
  SimulatedPerson b(p, {far_task()}, e, {0.3, 0, 0.5}, Mat3<double>::Identity(), 0.0);
  e.seed = 8;
  SimulatedPerson c(p, {far_task()}, e, {0.3, 0, 0.5}, Mat3<double>::Identity(), 0.0);
  double same = 0, other = 0;
  for (double t = 0; t < 4; t += 0.05) {
    const Vec3<double> x(0.4, 0.1, 0.4);
    same = std::max(same, (a.wrench(t, x, Vec3<double>::Zero(), Mat3<double>::Identity(), Vec3<double>::Zero()).force_n -
                           b.wrench(t, x, Vec3<double>::Zero(), Mat3<double>::Identity(), Vec3<double>::Zero()).force_n).norm());
    other = std::max(other, (a.intended(t) - c.intended(t)).norm());
  }
  EXPECT_EQ(same, 0.0);
  EXPECT_GT(other, 1e-3);
}

TEST(SimulatedPerson, ChangingIntentionEndsAtTheOtherGoalAndPushingAwayEndsOffThePath) {
  PersonParams p;
  const std::vector<PersonTask> tasks = cupboard_person_tasks();
  EpisodeSpec e;
  e.behaviour = Behaviour::change_intention;
  e.task = 1;
  e.other_task = 0;
  const Vec3<double> start(0.307, 0, 0.487);
  SimulatedPerson change(p, tasks, e, start, Mat3<double>::Identity(), 0.0);
  EXPECT_EQ(change.goal_task().name, "lower_shelf");
  const double end = change.motion_start_s() + 3 * change.motion_duration_s();
  EXPECT_LT((change.intended(end) - tasks[0].goal_m).norm(), 1e-9);
  // Before the switch it heads up, towards the upper shelf.
  EXPECT_GT(change.intended(change.motion_start_s() + 0.45 * change.motion_duration_s()).z(), start.z());
  e.behaviour = Behaviour::push_away;
  e.push_offset_m = {0, -0.15, 0};
  SimulatedPerson push(p, tasks, e, start, Mat3<double>::Identity(), 0.0);
  EXPECT_NEAR((push.intended(end) - tasks[1].goal_m).y(), -0.15, 1e-9);
}

// The pruned search must give the brute-force minimum bit for bit (the episode metrics
// are printed from it): on a guide-like curve, for points near it, far from it, on its
// vertices and across it, visited in a moving order as the tool would and at random.
TEST(PolylineDistance, GivesExactlyTheBruteForceMinimum) {
  std::vector<Vec3<double>> pts;
  for (int i = 0; i <= 200; ++i) {
    const double u = i / 200.0;
    pts.emplace_back(0.3 + 0.4 * u, 0.2 * std::sin(6 * u), 0.3 + 0.3 * u * u);
  }
  const PolylineDistance path(pts);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> near(-0.05, 0.05), far(-2.0, 2.0);
  int checked = 0;
  for (int k = 0; k < 20000; ++k) {
    Vec3<double> p;
    if (k % 4 == 0) p = pts[static_cast<std::size_t>(k / 4 % 201)];  // on a vertex: distance 0
    else if (k % 4 == 1) p = Vec3<double>(far(rng), far(rng), far(rng));
    else p = pts[static_cast<std::size_t>(k % 201)] + Vec3<double>(near(rng), near(rng), near(rng));
    ASSERT_EQ(path.distance(p), path.distance_brute_force(p)) << "at " << p.transpose();
    ++checked;
  }
  EXPECT_EQ(checked, 20000);
  EXPECT_EQ(path.distance(pts[17]), 0.0);
  // Fewer than two points: the brute-force search's start value, as before.
  EXPECT_EQ(PolylineDistance({Vec3<double>::Zero()}).distance(Vec3<double>::Ones()), std::sqrt(1e300));
}

TEST(CsvNumber, IsPrintfsSixDigitG) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> mantissa(-10.0, 10.0);
  std::uniform_int_distribution<int> exponent(-12, 12);
  std::vector<double> values = {0.0, -0.0, 1.0, -1.0, 1e-5, 1e-4, 123456.0, 1234567.0, 999999.5, 0.1, 2.5e-320,
                                std::nan(""), INFINITY, -INFINITY};
  for (int k = 0; k < 50000; ++k) values.push_back(mantissa(rng) * std::pow(10.0, exponent(rng)));
  for (double v : values) {
    std::string ours;
    append_csv_number(ours, v);
    char theirs[40];
    std::snprintf(theirs, sizeof theirs, ",%.6g", v);
    ASSERT_EQ(ours, theirs) << "for " << v;
  }
}

TEST(CandumpWriter, WritesLinesTheParserReadsBackUnchanged) {
  canlog::Frame classic;
  classic.id = 0x181;
  classic.length = 3;
  classic.data[0] = 0xDE;
  classic.data[1] = 0xAD;
  classic.data[2] = 0x01;
  canlog::Frame fd;
  fd.id = 0x210;
  fd.fd = true;
  fd.bit_rate_switch = true;
  fd.length = 12;
  for (int i = 0; i < 12; ++i) fd.data[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(i * 17);
  const std::string a = canlog::format_line(1'234'567, "simcan0", classic);
  EXPECT_EQ(a, "(1.234567) simcan0 181#DEAD01");
  // Six decimals, zero-padded, as candump -L prints them; append_line adds the same text.
  EXPECT_EQ(canlog::format_line(5, "simcan0", fd), "(0.000005) simcan0 210##100112233445566778899AABB");
  EXPECT_EQ(canlog::format_line(1'700'000'000'000'020ull, "can1", classic), "(1700000000.000020) can1 181#DEAD01");
  std::string appended = "x";
  canlog::append_line(appended, 1'234'567, "simcan0", classic);
  EXPECT_EQ(appended, "x" + a);
  for (const auto& [t, f] : {std::pair{std::uint64_t{1'234'567}, classic}, std::pair{std::uint64_t{5}, fd}}) {
    canlog::Record r;
    const auto err = canlog::parse_line(canlog::format_line(t, "simcan0", f), 1, r);
    ASSERT_FALSE(err) << err->message;
    EXPECT_EQ(r.time_us, static_cast<std::int64_t>(t));
    EXPECT_EQ(r.iface, "simcan0");
    EXPECT_TRUE(r.frame == f);
  }
}

}  // namespace
}  // namespace pvg::host
