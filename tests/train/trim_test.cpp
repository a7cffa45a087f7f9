// Trimming the rest at either end of a demonstration: exactly the still stretch goes,
// the motion stays, and on the bundled kind of recording the cut matches its pauses.
#include <gtest/gtest.h>

#include "pvg/host/train/cupboard_synth.hpp"
#include "pvg/host/train/trainer.hpp"
#include "pvg/host/train/trim.hpp"

namespace pvg::host::train {
namespace {

// `rest` samples at the origin (wobbling by `wobble_m`), a straight 0.3 m motion over
// `move` samples, `rest` samples still at its end; 100 Hz.
Demonstration rest_move_rest(std::size_t rest, std::size_t move, double wobble_m) {
  Demonstration d;
  d.name = "line";
  const Eigen::Vector3d end(0.3, 0, 0);
  std::size_t k = 0;
  const auto add = [&](const Eigen::Vector3d& p) {
    d.time_s.push_back(0.01 * static_cast<double>(k++));
    d.position_m.push_back(p);
  };
  for (std::size_t i = 0; i < rest; ++i) add(Eigen::Vector3d(0, (i % 2 ? 1 : -1) * wobble_m, 0));
  for (std::size_t i = 1; i <= move; ++i) add(end * static_cast<double>(i) / static_cast<double>(move));
  for (std::size_t i = 0; i < rest; ++i) add(end + Eigen::Vector3d(0, 0, (i % 2 ? 1 : -1) * wobble_m));
  return d;
}

TEST(StillTrim, CutsEachEndToTheLastSampleAtRest) {
  const Demonstration d = rest_move_rest(20, 30, 0.001);
  const StillTrim t = find_still_ends(d, 0.003);
  EXPECT_EQ(t.first, 19u);       // the last rest sample: the motion starts right after it
  EXPECT_EQ(t.last, 20u + 29u);  // the motion's last sample, where the end rest begins
  EXPECT_NEAR(t.trimmed_start_s, 0.19, 1e-12);
  EXPECT_NEAR(t.trimmed_end_s, 0.20, 1e-12);
  const Demonstration k = trimmed(d, t);
  ASSERT_EQ(k.time_s.size(), t.last - t.first + 1);
  EXPECT_EQ(k.position_m.front(), d.position_m[19]);
  EXPECT_EQ(k.position_m.back(), d.position_m[49]);
  EXPECT_EQ(k.name, d.name);
}

TEST(StillTrim, ARadiusOfZeroOrAHandThatNeverLeavesItKeepsEverything) {
  const Demonstration d = rest_move_rest(20, 30, 0.001);
  for (const double radius : {0.0, -1.0, 1.0}) {  // 1 m: the whole motion is "at rest"
    const StillTrim t = find_still_ends(d, radius);
    EXPECT_EQ(t.first, 0u) << radius;
    EXPECT_EQ(t.last, d.time_s.size() - 1) << radius;
  }
}

TEST(StillTrim, WobbleOverTheRadiusIsMotion) {
  const Demonstration d = rest_move_rest(20, 30, 0.004);
  const StillTrim t = find_still_ends(d, 0.003);
  EXPECT_EQ(t.first, 0u);
  EXPECT_EQ(t.last, d.time_s.size() - 1);
}

// The bundled recordings pause 0.1–0.4 s before and after moving (cupboard_synth.cpp),
// with tremor and sensor noise under the default radius: the cut is at least the pause,
// plus the first and last few millimetres of a motion that starts and ends slowly.
TEST(StillTrim, OnTheCupboardRecordingsTheCutIsThePause) {
  SynthOptions o;
  o.per_task = 6;
  o.seed = 3;
  const double radius = TrainOptions::kDefaultStillRadiusM;
  for (const Demonstration& d : synthesize_demos(o)) {
    const StillTrim t = find_still_ends(d, radius);
    EXPECT_GE(t.trimmed_start_s, 0.1) << d.name;
    EXPECT_LE(t.trimmed_start_s, 0.4 + 0.6) << d.name;
    EXPECT_GE(t.trimmed_end_s, 0.1) << d.name;
    EXPECT_LE(t.trimmed_end_s, 0.4 + 0.6) << d.name;
    // What is kept moves: one sample in from either end it is out of the rest's radius.
    EXPECT_GT((d.position_m[t.first + 1] - d.position_m.front()).norm(), radius) << d.name;
    EXPECT_GT((d.position_m[t.last - 1] - d.position_m.back()).norm(), radius) << d.name;
  }
}

}  // namespace
}  // namespace pvg::host::train
