// Whole episodes on the host target: the app booted from a packed image, the bus, the
// drives, the MuJoCo arm and the simulated person, in lockstep.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "pvg/canlog/parse.hpp"
#include "sim_support.hpp"

namespace pvg::test {
namespace {

using host::Behaviour;
using host::EpisodeSpec;

TEST(SimEpisode, TwoRunsWithTheSameSeedWriteTheSameBytes) {
  const host::SimConfig c = sim_config(GuideMode::hard);
  EpisodeSpec e;
  e.task = 1;
  e.seed = 3;
  e.timeout_s = 1.0;  // a part of the motion is enough
  std::string csv[2], can[2];
  for (int k = 0; k < 2; ++k) {
    host::EpisodeLogs logs;
    logs.csv = &csv[k];
    logs.candump = &can[k];
    (void)host::run_episode(c, e, logs);
  }
  ASSERT_GT(csv[0].size(), 1000u);
  ASSERT_GT(can[0].size(), 1000u);
  EXPECT_TRUE(csv[0] == csv[1]);
  EXPECT_TRUE(can[0] == can[1]);
  // The CAN log is a valid candump log, SYNC included.
  std::vector<canlog::Record> records;
  const auto err = canlog::parse_log(can[0], records);
  ASSERT_FALSE(err) << err->message;
  int syncs = 0;
  for (const auto& r : records) syncs += r.frame.id == 0x080 ? 1 : 0;
  EXPECT_GT(syncs, 1000);  // 1 kHz for more than a second
  // Another seed, another person: different bytes.
  e.seed = 4;
  std::string other;
  host::EpisodeLogs logs;
  logs.csv = &other;
  (void)host::run_episode(c, e, logs);
  EXPECT_FALSE(other == csv[0]);
}

EpisodeSpec push_off(int task) {
  EpisodeSpec e;
  e.behaviour = Behaviour::push_away;
  e.task = task;
  e.seed = 11;
  e.switch_fraction = 0.35;
  e.push_offset_m = {0.0, -0.20, 0.0};
  e.timeout_s = 4.0;
  return e;
}

TEST(SimEpisode, HardGuideHoldsAPersonWhoPushesAwayOnTheGuide) {
  const auto r = host::run_episode(sim_config(GuideMode::hard), push_off(0));
  EXPECT_EQ(r.app_state, "running");
  std::printf("hard push-away: max distance from a guide %.1f mm, max |F| %.1f N\n", 1e3 * r.max_guide_distance_m,
              r.max_guide_force_n);
  EXPECT_LT(r.max_guide_distance_m, 0.10);  // the person meant 0.20 m off it
  EXPECT_GT(r.max_guide_force_n, 25.0);
  EXPECT_GT(r.final_weight[0] + r.final_weight[1], 0.99);  // hard: the weights always sum to 1
}

TEST(SimEpisode, SoftGuideLetsThePersonEscapeAndItsForceFades) {
  const auto r = host::run_episode(sim_config(GuideMode::soft), push_off(0));
  EXPECT_EQ(r.app_state, "running");
  std::printf("soft push-away: final distance from a guide %.1f mm, final weights %.3f %.3f\n",
              1e3 * r.final_guide_distance_m, r.final_weight[0], r.final_weight[1]);
  EXPECT_GT(r.final_guide_distance_m, 0.12);
  EXPECT_LT(r.final_weight[0] + r.final_weight[1], 0.05);
}

TEST(SimEpisode, ZeroModeIsGravityCompensationWithNoGuideForce) {
  EpisodeSpec e;
  e.task = 0;
  e.seed = 5;
  const auto r = host::run_episode(sim_config(GuideMode::zero), e);
  EXPECT_EQ(r.app_state, "running");
  EXPECT_EQ(r.max_guide_force_n, 0.0);
  for (double w : r.max_weight) EXPECT_EQ(w, 0.0);
  EXPECT_LT(r.final_goal_distance_m, 0.10);  // the person alone got most of the 0.4 m there
  EXPECT_GT(r.max_hand_force_n, 1.0);
}

// Fig. 10, reduced: per task a few seeded episodes (the same people) in each assistance
// mode. The paper's conclusions: guides cut the position error markedly and do not add
// collisions; multiple guides are not significantly worse than one (Welch's t < 2.5).
double welch_t(const std::vector<double>& a, const std::vector<double>& b) {
  const auto mean_var = [](const std::vector<double>& v, double& m, double& var) {
    m = 0;
    for (double x : v) m += x / static_cast<double>(v.size());
    var = 0;
    for (double x : v) var += (x - m) * (x - m) / static_cast<double>(v.size() - 1);
  };
  double ma, va, mb, vb;
  mean_var(a, ma, va);
  mean_var(b, mb, vb);
  const double se = std::sqrt(va / static_cast<double>(a.size()) + vb / static_cast<double>(b.size()));
  return se > 0 ? (mb - ma) / se : 0.0;
}

TEST(SimEpisode, GuidesCutThePositionErrorAndMultipleGuidesAreNotSignificantlyWorseThanOne) {
  constexpr int kEpisodes = 3;
  for (int task = 0; task < 2; ++task) {
    struct Mode {
      const char* name;
      host::SimConfig config;
      std::vector<double> errors;
      double error = 0;
      int collisions = 0;
    } modes[] = {{"gravity compensation", sim_config(GuideMode::zero), {}},
                 {"one guide", sim_config(GuideMode::hard, task), {}},
                 {"multiple guides", sim_config(GuideMode::hard), {}}};
    // A coarser lockstep keeps this affordable under ASan: every frame still arrives
    // within its cycle (the SYNC period is a multiple of it); frames are only seen up
    // to 50 µs later, which moves single episodes a little, not the ordering.
    for (auto& m : modes) m.config.step_ns = 50'000;
    for (auto& m : modes) {
      for (int k = 0; k < kEpisodes; ++k) {
        EpisodeSpec e;
        e.task = task;
        e.seed = 100 + static_cast<std::uint64_t>(k);
        e.timeout_s = 6.0;  // a person stuck on a board stops trying
        const auto r = host::run_episode(m.config, e);
        m.errors.push_back(r.mean_error_m);
        m.error += r.mean_error_m / kEpisodes;
        m.collisions += r.collided ? 1 : 0;
      }
      std::printf("task %d %-22s mean error %.2f cm, collisions %d/%d\n", task, m.name, 100 * m.error, m.collisions, kEpisodes);
    }
    EXPECT_LT(modes[1].error, 0.8 * modes[0].error) << "task " << task;
    EXPECT_LT(modes[2].error, 0.8 * modes[0].error) << "task " << task;
    EXPECT_LT(welch_t(modes[1].errors, modes[2].errors), 2.5) << "task " << task;
    EXPECT_LE(modes[1].collisions, modes[0].collisions) << "task " << task;
    EXPECT_LE(modes[2].collisions, modes[0].collisions) << "task " << task;
  }
}

}  // namespace
}  // namespace pvg::test
