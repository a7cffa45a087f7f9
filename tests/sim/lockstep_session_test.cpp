// One running app across episodes (host::LockstepSession), as `pvg experiment paper`'s VI-C
// runs it: the arm reset between episodes, the mode per episode, and a new guide set
// uploaded over the host link and hot swapped in while the app runs.
#include <gtest/gtest.h>

#include <vector>

#include "pvg/host/lockstep_session.hpp"
#include "pvg/host/train/demo_recorder.hpp"
#include "pvg/host/train/record_feed.hpp"
#include "sim_support.hpp"

namespace pvg::test {
namespace {

host::EpisodeSpec task(int t, std::uint64_t seed) {
  host::EpisodeSpec e;
  e.task = t;
  e.seed = seed;
  e.timeout_s = 6.0;
  return e;
}

TEST(LockstepSession, FirstEpisodeIsTheFreshSessionsEpisodeByteForByte) {
  const host::SimConfig c = sim_config(GuideMode::hard);
  host::EpisodeSpec e = task(1, 3);
  e.timeout_s = 1.0;
  std::string fresh, session_csv;
  host::EpisodeLogs logs;
  logs.csv = &fresh;
  (void)host::run_episode(c, e, logs);
  host::LockstepSession s(c);
  logs.csv = &session_csv;
  (void)s.run_episode(e, logs);
  ASSERT_GT(fresh.size(), 1000u);
  EXPECT_TRUE(fresh == session_csv);
}

TEST(LockstepSession, EpisodesFollowOneAnotherOnOneAppAndANewSetSwapsIn) {
  host::SimConfig c = sim_config(GuideMode::soft, 0);  // guide 1 alone
  c.tool_telemetry_hz = 100;
  c.escape_hold_ms = 300;
  host::LockstepOptions o;
  o.update = true;
  o.trial_confirm_cycles = 200;
  host::LockstepSession s(c, o);
  host::train::RecorderOptions ro;
  ro.start = host::train::RecorderOptions::Start::motion;
  ro.rest_s = 0.2;
  ro.count = 0;
  host::train::DemoRecorder recorder(ro);
  host::train::RecordFeed feed;
  s.on_frame([&](const hal::CanFrame& f, std::uint64_t end_ns) { feed.feed(recorder, f, static_cast<double>(end_ns) * 1e-9); });

  const host::EpisodeResult first = s.run_episode(task(0, 5));
  EXPECT_TRUE(first.completed);
  EXPECT_STREQ(first.app_state.c_str(), "running");
  // The second starts from the ready pose again, on the same app, in the mode it asks for.
  const host::EpisodeResult second = s.run_episode(task(0, 6), {}, GuideMode::hard);
  EXPECT_TRUE(second.completed);
  EXPECT_STREQ(second.app_state.c_str(), "running");
  EXPECT_LT(second.max_error_m, 0.05);
  EXPECT_GT(feed.tool_frames, 500u);  // the tool telemetry, decoded from the bus
  recorder.finish();
  EXPECT_GE(recorder.demonstrations().size(), 1u) << "each episode is a motion between two rests";
  EXPECT_EQ(s.counter(app::Counter::overrun), 0u);

  // Both guides, packed with the running image's parameters (sim_support's) as sequence 2: swapped in,
  // with no cycle missed, and the next episode on guide 2 is recognised.
  host::GuideSet both = trained_guides();
  host::PackOptions p;
  p.sequence = 2;
  p.created_unix_s = 1'700'000'000;
  std::vector<std::uint8_t> img;
  ASSERT_EQ(host::build_image(both, host::RobotSource{bundled_urdf()}, p, img), "");
  const host::SwapReport r = s.upload_and_swap(img);
  EXPECT_EQ(r.guides, 2);
  EXPECT_EQ(r.overruns, 0u);
  EXPECT_EQ(r.feedback_missing, 0u);
  EXPECT_GT(r.cycles, 0u);
  EXPECT_LE(r.upload_s, r.to_swap_s);
  const host::EpisodeResult third = s.run_episode(task(1, 7), {}, GuideMode::hard);
  EXPECT_TRUE(third.completed);
  ASSERT_EQ(third.final_weight.size(), 2u);
  EXPECT_GT(third.final_weight[1], 0.9) << "guide 2 holds the hand at the end of task 2";

  // A set packed with other parameters is not swapped in (it needs a boot): the app says why.
  host::PackOptions other = p;
  other.sequence = 3;
  other.params.default_mode = p.params.default_mode == GuideMode::hard ? GuideMode::soft : GuideMode::hard;
  ASSERT_EQ(host::build_image(both, host::RobotSource{bundled_urdf()}, other, img), "");
  try {
    (void)s.upload_and_swap(img);
    ADD_FAILURE() << "a set with other parameters was swapped in";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("parameters differ"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pvg::test
