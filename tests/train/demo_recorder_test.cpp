// DemoRecorder (host/train/demo_recorder.hpp): the motions between rests of a 100 Hz tool
// stream, the ones with an escape kept, each with its rests for training to trim.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "pvg/host/train/demo_recorder.hpp"
#include "pvg/host/train/trim.hpp"

namespace pvg::host::train {
namespace {

const Eigen::Vector3d kA(0.30, 0.00, 0.49), kB(0.62, 0.12, 0.61);

// A stream at 100 Hz with a millimetre of tremor: pieces of rest and minimum-jerk motion.
struct Stream {
  DemoRecorder* recorder;
  double t = 0;
  Eigen::Vector3d at = kA;
  std::mt19937 rng{7};
  std::uniform_real_distribution<double> tremor{-0.001, 0.001};

  void sample(const Eigen::Vector3d& p) {
    recorder->add_sample(t, p + Eigen::Vector3d(tremor(rng), tremor(rng), tremor(rng)));
    t += 0.01;
  }
  void rest(double s) {
    for (double u = 0; u < s; u += 0.01) sample(at);
  }
  // To `to` in `s` seconds; an escape at `escape_at` of the way (< 0: none).
  void move(const Eigen::Vector3d& to, double s, double escape_at = -1) {
    const Eigen::Vector3d from = at;
    bool escaped = false;
    for (double u = 0; u < s; u += 0.01) {
      const double x = u / s, m = x * x * x * (10 - 15 * x + 6 * x * x);
      if (!escaped && escape_at >= 0 && x >= escape_at) {
        recorder->add_escape(t);
        escaped = true;
      }
      sample(from + m * (to - from));
    }
    at = to;
  }
};

RecorderOptions options(RecorderOptions::Start start, int count) {
  RecorderOptions o;
  o.start = start;
  o.count = count;
  o.name = "upper";
  return o;
}

void expect_whole_motion(const Demonstration& d, const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  EXPECT_LT((d.position_m.front() - from).norm(), 0.005) << d.name << " starts at rest at the start";
  EXPECT_LT((d.position_m.back() - to).norm(), 0.005) << d.name << " ends at rest at the goal";
  EXPECT_GE(d.time_s.back() - d.time_s.front(), 2.0) << d.name << ": the whole 2 s motion and some rest";
  // Training's trim leaves the motion less its slow first and last 5 mm (1.55 s of the
  // 2 s minimum-jerk profile over 37 cm), and no rest.
  const StillTrim cut = find_still_ends(d, 0.005);
  EXPECT_GT(d.time_s[cut.last] - d.time_s[cut.first], 1.45) << d.name;
  EXPECT_LT(d.time_s[cut.last] - d.time_s[cut.first], 2.0) << d.name;
}

TEST(DemoRecorder, KeepsTheMotionsWithAnEscapeNotTheWayBack) {
  DemoRecorder r(options(RecorderOptions::Start::escape, 0));
  Stream s{&r};
  s.rest(1.0);
  s.move(kB, 2.0, 0.5);  // demonstration 1
  s.rest(1.0);
  s.move(kA, 2.0);       // back to the start along the old guide: no escape
  s.rest(1.0);
  s.move(kB, 2.0, 0.4);  // demonstration 2
  s.rest(1.0);
  r.finish();
  ASSERT_EQ(r.demonstrations().size(), 2u);
  EXPECT_EQ(r.demonstrations()[0].name, "upper_1");
  EXPECT_EQ(r.demonstrations()[1].name, "upper_2");
  for (const Demonstration& d : r.demonstrations()) expect_whole_motion(d, kA, kB);
  EXPECT_LT(r.demonstrations()[0].time_s.back(), r.demonstrations()[1].time_s.front());
  ASSERT_EQ(r.notes().size(), 1u);
  EXPECT_NE(r.notes()[0].find("without an escape"), std::string::npos) << r.notes()[0];
  EXPECT_EQ(r.escapes(), 2);
}

TEST(DemoRecorder, MotionStartRecordsEveryMotion) {
  DemoRecorder r(options(RecorderOptions::Start::motion, 0));
  Stream s{&r};
  s.rest(1.0);
  s.move(kB, 2.0);
  s.rest(1.0);
  s.move(kA, 2.0);
  s.rest(1.0);
  r.finish();
  ASSERT_EQ(r.demonstrations().size(), 2u);
  expect_whole_motion(r.demonstrations()[0], kA, kB);
  expect_whole_motion(r.demonstrations()[1], kB, kA);
}

TEST(DemoRecorder, StopsAtTheCount) {
  DemoRecorder r(options(RecorderOptions::Start::motion, 1));
  Stream s{&r};
  s.rest(1.0);
  s.move(kB, 2.0);
  s.rest(1.0);
  EXPECT_TRUE(r.done());
  const std::size_t taken = r.samples();
  s.move(kA, 2.0);
  EXPECT_EQ(r.samples(), taken) << "nothing taken after the count";
  EXPECT_EQ(r.demonstrations().size(), 1u);
}

TEST(DemoRecorder, DropsABumpAMotionStillGoingAndAStartMidMotion) {
  DemoRecorder r(options(RecorderOptions::Start::motion, 0));
  Stream s{&r};
  s.move(kB, 1.0);  // the stream starts mid motion: no rest before it, not a demonstration
  s.rest(1.0);
  s.move(kB + Eigen::Vector3d(0, 0, 0.02), 0.2);  // a 2 cm bump in 0.2 s
  s.rest(1.0);
  s.move(kA, 2.0);  // the stream ends before the hand comes to rest
  r.finish();
  EXPECT_TRUE(r.demonstrations().empty());
  ASSERT_EQ(r.notes().size(), 2u);
  EXPECT_NE(r.notes()[0].find("shorter than"), std::string::npos) << r.notes()[0];
  EXPECT_NE(r.notes()[1].find("still moving"), std::string::npos) << r.notes()[1];
}

// A simulated episode ends at the goal and the next starts at the start pose, one sample
// later: the jump ends the first demonstration at the goal, and the next begins at rest.
TEST(DemoRecorder, AJumpEndsTheCandidate) {
  DemoRecorder r(options(RecorderOptions::Start::escape, 0));
  Stream s{&r};
  s.rest(1.0);
  s.move(kB, 2.0, 0.5);
  s.rest(0.1);  // shorter than a rest
  s.at = kA;    // the restart
  s.rest(1.0);
  s.move(kB, 2.0, 0.5);
  s.rest(1.0);
  ASSERT_EQ(r.demonstrations().size(), 2u);
  for (const Demonstration& d : r.demonstrations()) expect_whole_motion(d, kA, kB);
  ASSERT_FALSE(r.notes().empty());
  EXPECT_NE(r.notes()[0].find("jumped"), std::string::npos) << r.notes()[0];
}

TEST(DemoRecorder, ALongPauseIsNotKeptWhole) {
  DemoRecorder r(options(RecorderOptions::Start::motion, 0));
  Stream s{&r};
  s.rest(60.0);
  s.move(kB, 2.0);
  s.rest(1.0);
  ASSERT_EQ(r.demonstrations().size(), 1u);
  const Demonstration& d = r.demonstrations()[0];
  EXPECT_LT(d.time_s.front(), 60.0);
  EXPECT_GT(d.time_s.front(), 58.0) << "only the end of the first rest";
}

}  // namespace
}  // namespace pvg::host::train
