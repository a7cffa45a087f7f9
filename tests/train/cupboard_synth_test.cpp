// Synthetic cupboard demonstrations: seeded, shaped like the task, reachable by the arm,
// and the committed set is exactly what the generator makes.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "pvg/host/scripted_hand.hpp"
#include "pvg/host/sim_world.hpp"
#include "pvg/host/train/csv_reader.hpp"
#include "pvg/host/train/cupboard_synth.hpp"
#include "pvg/host/train/error.hpp"
#include "pvg/host/urdf_chain.hpp"
#include "temp_dir.hpp"
#include "data_dir.hpp"

namespace pvg::host::train {
namespace {

TEST(CupboardSynth, SameSeedSameDemonstrationsOtherSeedOthers) {
  SynthOptions o;
  o.per_task = 3;
  o.seed = 5;
  const auto a = synthesize_demos(o), b = synthesize_demos(o);
  o.seed = 6;
  const auto c = synthesize_demos(o);
  ASSERT_EQ(a.size(), 6u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].time_s, b[i].time_s);
    EXPECT_EQ(a[i].position_m, b[i].position_m);
    EXPECT_NE(a[i].position_m.back(), c[i].position_m.back());
  }
  EXPECT_EQ(a[0].name, "lower_shelf_01");
  EXPECT_EQ(a[5].name, "upper_shelf_03");
}

TEST(CupboardSynth, StartAtTheReadyPoseAndEndOnTheirShelf) {
  SynthOptions o;
  o.per_task = 10;
  o.outliers = 2;
  const CupboardGeometry g;
  const CupboardSpec cupboard;  // the simulated cupboard
  const HeldObjectSpec object;
  EXPECT_EQ(g.front_x_m, cupboard.front_x_m);
  const auto demos = synthesize_demos(o);
  ASSERT_EQ(demos.size(), 22u);
  for (std::size_t i = 0; i < demos.size(); ++i) {
    const Demonstration& d = demos[i];
    SCOPED_TRACE(d.name);
    EXPECT_LT((d.position_m.front() - g.ready_tool_m).norm(), 0.04);
    for (std::size_t k = 1; k < d.time_s.size(); ++k) {
      const double dt = d.time_s[k] - d.time_s[k - 1];
      ASSERT_GT(dt, 0.5 / o.rate_hz);
      ASSERT_LT(dt, 1.5 / o.rate_hz);
    }
    const double duration = d.time_s.back() - d.time_s.front();
    EXPECT_GT(duration, 2.5);
    EXPECT_LT(duration, 4.9);
    const Eigen::Vector3d end = d.position_m.back();
    if (i >= 20) {
      EXPECT_LT(end.y(), -0.25);  // outliers end on the table to the right
      continue;
    }
    const double goal_z = i < 10 ? g.lower_goal_z_m : g.upper_goal_z_m;
    const double board_top = cupboard.board_top_z_m[i < 10 ? 0 : 1];
    EXPECT_NEAR(end.z(), goal_z, 0.004);
    EXPECT_GT(end.x(), g.goal_x_min_m - 0.004);
    EXPECT_LT(end.x(), g.goal_x_max_m + 0.004);
    EXPECT_GT(end.y(), g.goal_y_min_m - 0.004);
    EXPECT_LT(end.y(), g.goal_y_max_m + 0.004);
    // Inside the simulated cupboard the held object clears the board it is put on, and
    // the hand is no more than 3 cm above the goal height.
    for (std::size_t k = 0; k < d.position_m.size(); ++k) {
      if (d.position_m[k].x() > cupboard.front_x_m) {
        ASSERT_GT(d.position_m[k].z() - object.half_size_m[2], board_top) << k;
        ASSERT_LT(d.position_m[k].z(), goal_z + 0.03) << k;
        ASSERT_LT(std::fabs(d.position_m[k].y() - cupboard.centre_y_m), cupboard.half_width_m - object.half_size_m[1]);
      }
    }
  }
}

TEST(CupboardSynth, EveryPathIsReachableByTheArm) {
  UrdfChain robot;
  UrdfError err;
  ASSERT_TRUE(load_urdf_chain(pvg::test::data_path("robots/panda_like.urdf"), "panda_link0", "panda_tcp", robot, err))
      << err.message;
  const CupboardGeometry g;
  const auto ready = forward_kinematics(robot.chain, panda_ready_pose()).tool_position;
  EXPECT_LT((ready - g.ready_tool_m).norm(), 0.002) << "ready tool point " << ready.transpose();

  SynthOptions o;
  o.per_task = 3;
  o.outliers = 1;
  for (const Demonstration& d : synthesize_demos(o)) {
    ScriptedHand hand(robot.chain, panda_ready_pose());
    for (std::size_t k = 0; k < d.position_m.size(); k += 10) hand.move_to(d.position_m[k]);
    for (int settle = 0; settle < 10; ++settle) hand.move_to(d.position_m.back());
    EXPECT_LT((hand.tool_position() - d.position_m.back()).norm(), 0.001) << d.name;
    for (std::size_t j = 0; j < robot.joints.size(); ++j) {
      const double q = hand.q()(static_cast<int>(j));
      EXPECT_GE(q, robot.joints[j].lower_rad) << d.name << " " << robot.joints[j].name;
      EXPECT_LE(q, robot.joints[j].upper_rad) << d.name << " " << robot.joints[j].name;
    }
  }
}

TEST(CupboardSynth, BundledSetIsTheGeneratorsOutput) {
  // host/data/demos was made by `pvg demos synth -o host/data/demos --per-task 8 --seed 1`.
  SynthOptions o;
  o.per_task = 8;
  o.seed = 1;
  const auto demos = synthesize_demos(o);
  const std::filesystem::path dir = std::filesystem::path(pvg::test::data_dir()) / "demos";
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.path().extension() == ".csv";
  EXPECT_EQ(files, demos.size());
  for (const Demonstration& d : demos) {
    EXPECT_EQ(test::read_text((dir / (d.name + ".csv")).string()), demo_to_csv(d)) << d.name;
  }
}

TEST(CupboardSynth, RejectsOutOfRangeOptions) {
  SynthOptions o;
  o.per_task = 0;
  EXPECT_THROW(synthesize_demos(o), TrainError);
  o.per_task = 2;
  o.rate_hz = 1;
  EXPECT_THROW(synthesize_demos(o), TrainError);
}

}  // namespace
}  // namespace pvg::host::train
