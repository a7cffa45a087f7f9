// Hot swap (app/guide_swap.hpp), end to end: the board of update_test.cpp with
// AppConfig::hot_swap on. An upload whose image adds a guide to the running set is swapped
// in between two ticks while the hand is on a guide: the kept guides' carts keep their
// phase, the new guide's cart starts near the hand, the torque moves by at most the step
// limit per tick, nothing is missed or allocated, and the swapped-in image runs as the
// trial and is confirmed. A swap during a fault hold, or with other robot parameters, is
// refused and the running guides stay; one whose new guide no longer reads back from the
// slot fails, and its trial reverts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "allocation_counter.hpp"
#include "update_board.hpp"

namespace pvg::test {
namespace {

constexpr std::uint16_t kNewGuideId = 101;

// The bundled two guides, and a third: a copy of the first under a new id (so the hand that
// is on guide 1 is on it too, and its cart must start near guide 1's).
host::GuideSet three_guides() {
  host::GuideSet set = two_guides();
  host::Guide copy = set.guides.front();
  copy.id = kNewGuideId;
  copy.name = "lower shelf again";
  set.guides.push_back(copy);
  return set;
}

// A person's hand on the tool: a spring-damper towards a point that travels along guide 1
// (the bundled set's first) from its start to s = 0.9 in 4 s, its force capped at 40 N.
void hand_along_guide_1(host::AppRig<float>& rig) {
  auto& plant = rig.drives().plant();
  const double t0 = static_cast<double>(rig.now_ns()) * 1e-9;
  int substep = 0;
  rig.before_drives([&rig, &plant, t0, substep]() mutable {
    if (substep++ % 25 != 0) return;  // once per plant step (250 µs)
    const double t = static_cast<double>(rig.now_ns()) * 1e-9;
    const double s = 0.9 * std::clamp((t - t0) / 4.0, 0.0, 1.0);
    const Vec3<double> target = evaluate_gmr(test_inputs().guides[0], s, 0.0).mean;
    const auto pose = forward_kinematics(plant.chain(), plant.q());
    const Vec3<double> xd = geometric_jacobian(plant.chain(), pose).topRows<3>() * plant.qd();
    Vec3<double> f = 250.0 * (target - pose.tool_position) - 25.0 * xd;
    if (f.norm() > 40.0) f *= 40.0 / f.norm();
    plant.set_tool_force(f);
  });
}

// One processed cycle as the engine left it.
struct Tick {
  bool ticked = false;
  int guides = 0;
  std::array<float, 8> phase{};
  std::array<float, 8> weight{};
  std::array<float, 7> torque_nm{};
};

struct HotSwap : ::testing::Test {
  std::unique_ptr<target_host::SimulatedNorFlash> flash = std::make_unique<target_host::SimulatedNorFlash>(kGeometry);
  BoardOptions options;

  void SetUp() override {
    ASSERT_NO_FATAL_FAILURE(factory_install(*flash, packed(10, GuideMode::hard)));
    flash->set_timing(target_host::kMcuFlashTiming);
    options.hot_swap = true;
  }

  static void record(Board& b, std::vector<Tick>& ticks) {
    b.rig.on_cycle([&b, &ticks](const app::ControllerApp<float>::CycleReport& r) {
      Tick t;
      t.ticked = r.ticked;
      t.guides = b.app.engine().guide_count();
      const auto& out = b.app.engine().last_output();
      for (std::size_t n = 0; n < t.phase.size(); ++n) {
        t.phase[n] = out.phase[n];
        t.weight[n] = out.weight[n];
      }
      for (std::size_t j = 0; j < t.torque_nm.size(); ++j) t.torque_nm[j] = out.torque_nm(static_cast<int>(j));
      ticks.push_back(t);
    });
  }

  static bool upload(Board& b, const std::vector<std::uint8_t>& image) {
    host::ImageUploader up(b.uploader_port, {});
    up.start(image);
    const bool done = upload_until(b, up, [&] { return up.finished(); }, 5'000'000);
    EXPECT_TRUE(done && up.ok()) << up.error();
    return done && up.ok();
  }
};

TEST_F(HotSwap, WhileTheHandIsOnAGuideTheCartsKeepTheirPhaseAndTheTorqueStaysContinuous) {
  Board b(*flash, options);
  std::vector<Tick> ticks;
  record(b, ticks);
  ASSERT_TRUE(b.rig.run_to_running());
  hand_along_guide_1(b.rig);
  b.rig.run_cycles(1500);  // the hand on guide 1, its cart along
  const Tick before = ticks.back();
  std::printf("before the upload: phase %.4f %.4f, weight %.4f %.4f\n", double(before.phase[0]), double(before.phase[1]),
              double(before.weight[0]), double(before.weight[1]));
  ASSERT_GT(before.weight[0], 0.99f) << "the hand is on guide 1";
  ASSERT_GT(before.phase[0], 0.02f) << "guide 1's cart left the start of its rail";

  host::ImageUploader up(b.uploader_port, {});
  up.start(packed_set(three_guides(), 11, GuideMode::hard));
  while (!up.finished() && b.rig.now_us() < 10'000'000) {  // the hand goes on pushing meanwhile
    up.poll(b.rig.now_us());
    b.rig.step();
  }
  ASSERT_TRUE(up.ok()) << up.error();
  ASSERT_TRUE(b.rig.run_until([&] { return b.app.swaps() == 1; }, 100'000)) << app::to_string(b.app.last_swap());
  b.rig.run_cycles(50);
  EXPECT_EQ(b.app.last_swap(), app::SwapCheck::ok);
  EXPECT_EQ(b.app.engine().guide_count(), 3);
  EXPECT_TRUE(b.app.on_trial());
  EXPECT_EQ(b.sequence(), 11u);
  EXPECT_EQ(b.app.state(), app::AppState::running);
  EXPECT_EQ(b.app.counter(app::Counter::feedback_missing), 0u);
  EXPECT_EQ(b.app.counter(app::Counter::overrun), 0u);
  EXPECT_TRUE(b.rig.log().contains("app: hot swap: 3 guides (2 kept their phase)"));

  // The last tick on two guides and the first on three.
  const auto first = std::find_if(ticks.begin(), ticks.end(), [](const Tick& t) { return t.guides == 3; });
  ASSERT_NE(first, ticks.end());
  ASSERT_NE(first, ticks.begin());
  const Tick& last2 = *(first - 1);
  const Tick& first3 = *first;
  ASSERT_TRUE(last2.ticked && first3.ticked) << "a tick on each side of the swap";
  const float max_phase_step = b.app.engine().params().max_phase_rate_per_s * b.app.engine().tick_period_s();
  std::printf("swap: guide 1 phase %.5f -> %.5f, guide 2 %.5f -> %.5f, new guide %.5f (weight %.4f)\n",
              double(last2.phase[0]), double(first3.phase[0]), double(last2.phase[1]), double(first3.phase[1]),
              double(first3.phase[2]), double(first3.weight[2]));
  for (int n = 0; n < 2; ++n) {  // same ids, same order: one tick of cart motion, no reset
    EXPECT_LE(std::fabs(first3.phase[static_cast<std::size_t>(n)] - last2.phase[static_cast<std::size_t>(n)]),
              max_phase_step * 1.0001f)
        << "guide " << n;
  }
  // The copy of guide 1 starts at the sampled phase nearest the hand: within a sample step
  // (1/64) and one tick of guide 1's cart, which the hand drags along.
  EXPECT_NEAR(first3.phase[2], first3.phase[0], 1.0f / 64 + 2 * max_phase_step);

  // The torque never moves more than the step limit in one tick, across the swap too.
  const float cap = b.app.engine().params().torque_step_cap_nm;
  float worst = 0, at_swap = 0;
  for (std::size_t k = 1; k < ticks.size(); ++k) {
    if (!ticks[k].ticked || !ticks[k - 1].ticked) continue;
    for (std::size_t j = 0; j < 7; ++j) {
      const float step = std::fabs(ticks[k].torque_nm[j] - ticks[k - 1].torque_nm[j]);
      worst = std::max(worst, step);
      if (&ticks[k] == &first3) at_swap = std::max(at_swap, step);
    }
  }
  std::printf("largest torque step per tick: %.4f N m over %zu ticks, %.4f N m at the swap (cap %.4f)\n",
              double(worst), ticks.size(), double(at_swap), double(cap));
  EXPECT_LE(worst, cap * 1.0001f);

  // The swapped-in image is the trial: confirmed after its healthy cycles; a restart runs it.
  b.rig.run_cycles(kConfirmCycles + 5);
  EXPECT_FALSE(b.app.on_trial());
  EXPECT_TRUE(b.rig.log().contains("trial image confirmed"));
  b.rig.on_cycle({});
  b.rig.run_cycles(20);
  Board again(*flash, options);
  ASSERT_TRUE(again.rig.run_to_running()) << app::to_string(again.app.fault_cause());
  EXPECT_EQ(again.sequence(), 11u);
  EXPECT_FALSE(again.app.on_trial());
  EXPECT_EQ(again.app.engine().guide_count(), 3);
}

// Eight guides, six of them new (the two running ids kept, and copies of both under new
// ids): the new carts' phase searches (6 × 23 rail evaluations, ≈ 2.8 ms in one poll on
// the M4F before) are spread over idle polls, at most kSwapEvaluationsPerPoll each, and
// the set installs between two ticks: nothing missed, kept carts continuous, the torque
// within its step limit.
TEST_F(HotSwap, ASetOfManyNewGuidesIsSearchedOverIdlePollsAndInstalledBetweenTwoTicks) {
  Board b(*flash, options);
  std::vector<Tick> ticks;
  record(b, ticks);
  ASSERT_TRUE(b.rig.run_to_running());
  hand_along_guide_1(b.rig);
  b.rig.run_cycles(1500);
  ASSERT_GT(ticks.back().weight[0], 0.99f) << "the hand is on guide 1";

  host::ImageUploader up(b.uploader_port, {});
  up.start(packed(11, GuideMode::hard, 1000, 4));  // ids 1, 2, 11, 12, 21, 22, 31, 32
  std::uint64_t polls_searching = 0;  // app polls after which a search is under way
  std::size_t ticks_at_search_start = 0;
  while (b.app.swaps() == 0 && b.rig.now_us() < 10'000'000) {  // the hand goes on pushing meanwhile
    up.poll(b.rig.now_us());
    b.rig.step();
    if (b.app.swap_searching()) {
      if (polls_searching++ == 0) ticks_at_search_start = ticks.size();
    }
  }
  ASSERT_TRUE(up.ok()) << up.error();
  ASSERT_EQ(b.app.swaps(), 1u) << app::to_string(b.app.last_swap());
  b.rig.run_cycles(50);
  EXPECT_EQ(b.app.last_swap(), app::SwapCheck::ok);
  EXPECT_EQ(b.app.engine().guide_count(), 8);
  EXPECT_TRUE(b.rig.log().contains("app: hot swap: 8 guides (2 kept their phase)"));
  EXPECT_EQ(b.app.counter(app::Counter::feedback_missing), 0u);
  EXPECT_EQ(b.app.counter(app::Counter::feedback_late), 0u);
  EXPECT_EQ(b.app.counter(app::Counter::overrun), 0u);
  EXPECT_EQ(b.app.counter(app::Counter::hold_ticks), 0u);
  // 1 step for the hand, then per new guide 1 load and ⌈23 / 8⌉ = 3 search steps; one step
  // a poll at most (the last step's poll installs and ends the search).
  const std::uint32_t steps = b.app.swap_search_steps();
  const auto first = std::find_if(ticks.begin(), ticks.end(), [](const Tick& t) { return t.guides == 8; });
  ASSERT_NE(first, ticks.end());
  const std::size_t search_ticks = static_cast<std::size_t>(first - ticks.begin()) - ticks_at_search_start;
  std::printf("[swap, 6 new guides] %u search steps over %llu polls (10 us each), %zu ticks ran during the search\n",
              steps, static_cast<unsigned long long>(polls_searching + 1), search_ticks);
  EXPECT_EQ(steps, 1u + 6u * (1u + 3u));
  EXPECT_GE(polls_searching + 1, steps) << "at most one search step a poll";

  const Tick& last2 = *(first - 1);
  const Tick& first8 = *first;
  ASSERT_TRUE(last2.ticked && first8.ticked) << "a tick on each side of the install";
  const float max_phase_step = b.app.engine().params().max_phase_rate_per_s * b.app.engine().tick_period_s();
  for (int n = 0; n < 2; ++n) {  // kept carts: one tick of cart motion across the install
    EXPECT_LE(std::fabs(first8.phase[static_cast<std::size_t>(n)] - last2.phase[static_cast<std::size_t>(n)]),
              max_phase_step * 1.0001f)
        << "guide " << n;
  }
  // Guide 1's copies (ids 11, 21, 31) start at the phase nearest the hand where it was when
  // the search began: within the search's 1/64 and the ticks guide 1's cart moved since.
  for (const std::size_t n : {2U, 4U, 6U}) {
    EXPECT_NEAR(first8.phase[n], first8.phase[0], 1.0f / 64 + static_cast<float>(search_ticks + 2) * max_phase_step)
        << "guide " << n;
  }
  const float cap = b.app.engine().params().torque_step_cap_nm;
  float worst = 0;
  for (std::size_t k = 1; k < ticks.size(); ++k) {
    if (!ticks[k].ticked || !ticks[k - 1].ticked) continue;
    for (std::size_t j = 0; j < 7; ++j) worst = std::max(worst, std::fabs(ticks[k].torque_nm[j] - ticks[k - 1].torque_nm[j]));
  }
  EXPECT_LE(worst, cap * 1.0001f);
}

// A new upload that begins during the phase search cancels the swap; the running set stays.
TEST_F(HotSwap, AnUploadBeginningDuringThePhaseSearchCancelsTheSwap) {
  Board b(*flash, options);
  ASSERT_TRUE(b.rig.run_to_running());
  host::ImageUploader up(b.uploader_port, {});
  up.start(packed(11, GuideMode::hard, 1000, 4));
  host::ImageUploader again(b.rig.bus().attach("second uploader"), {});
  bool began = false;  // the second upload's begin is sent as the search starts
  while (b.rig.now_us() < 10'000'000 && b.app.swaps() == 0 && !(began && !b.app.swap_searching())) {
    up.poll(b.rig.now_us());
    if (began) again.poll(b.rig.now_us());
    b.rig.step();
    if (!began && b.app.swap_searching()) {
      again.start(packed(12, GuideMode::hard));
      began = true;
    }
  }
  ASSERT_TRUE(began);
  EXPECT_EQ(b.app.swaps(), 0u);
  EXPECT_EQ(b.app.engine().guide_count(), 2);
  EXPECT_EQ(b.app.last_swap(), app::SwapCheck::superseded) << app::to_string(b.app.last_swap());
  EXPECT_TRUE(b.rig.log().contains("app: hot swap cancelled: a new upload began during the phase search"));
  EXPECT_EQ(b.app.counter(app::Counter::overrun), 0u);
}

// The guide under the hand is replaced by one 10 cm away (a new id: a new cart near the
// hand): the wanted force jumps, and the torque goes there at the step limit, no faster.
TEST_F(HotSwap, ReplacingTheGuideUnderTheHandMovesTheTorqueAtTheStepLimit) {
  Board b(*flash, options);
  std::vector<Tick> ticks;
  record(b, ticks);
  ASSERT_TRUE(b.rig.run_to_running());
  hand_along_guide_1(b.rig);
  b.rig.run_cycles(1500);
  host::GuideSet set = two_guides();
  set.guides[0].id = 102;
  for (host::Gaussian4& g : set.guides[0].gmm.components) g.mean(1) += 0.10;  // x [m]
  const std::uint32_t limited0 = b.app.counter(app::Counter::torque_rate_limited);
  host::ImageUploader up(b.uploader_port, {});
  up.start(packed_set(set, 11, GuideMode::hard));
  while (!up.finished() && b.rig.now_us() < 10'000'000) {
    up.poll(b.rig.now_us());
    b.rig.step();
  }
  ASSERT_TRUE(up.ok()) << up.error();
  ASSERT_TRUE(b.rig.run_until([&] { return b.app.swaps() == 1; }, 100'000)) << app::to_string(b.app.last_swap());
  const std::size_t swapped_at = ticks.size();
  b.rig.run_cycles(300);
  EXPECT_TRUE(b.rig.log().contains("app: hot swap: 2 guides (1 kept their phase)"));
  const float cap = b.app.engine().params().torque_step_cap_nm;
  float worst = 0;
  for (std::size_t k = 1; k < ticks.size(); ++k) {
    if (!ticks[k].ticked || !ticks[k - 1].ticked) continue;
    for (std::size_t j = 0; j < 7; ++j) worst = std::max(worst, std::fabs(ticks[k].torque_nm[j] - ticks[k - 1].torque_nm[j]));
  }
  float moved = 0;  // how far the torque went after the swap
  for (std::size_t j = 0; j < 7; ++j) moved = std::max(moved, std::fabs(ticks.back().torque_nm[j] - ticks[swapped_at - 1].torque_nm[j]));
  const std::uint32_t limited = b.app.counter(app::Counter::torque_rate_limited) - limited0;
  std::printf("replaced guide: torque moved %.3f N m after the swap, largest step %.4f N m (cap %.4f), %u ticks "
              "rate-limited\n",
              double(moved), double(worst), double(cap), limited);
  EXPECT_GT(limited, 0u) << "the step limit was needed";
  EXPECT_GT(moved, 2 * cap);
  EXPECT_LE(worst, cap * 1.0001f);
  EXPECT_EQ(b.app.state(), app::AppState::running);
}

// A fault before the confirm reverts the swapped-in trial as a booted one: the previous
// image comes back, and the slot of the swapped-in one never boots again.
TEST_F(HotSwap, AFaultBeforeTheConfirmRevertsToThePreviousImage) {
  Board b(*flash, options);
  ASSERT_TRUE(b.rig.run_to_running());
  b.rig.run_cycles(200);
  ASSERT_TRUE(upload(b, packed_set(three_guides(), 11, GuideMode::hard)));
  ASSERT_TRUE(b.rig.run_until([&] { return b.app.swaps() == 1; }, 100'000)) << app::to_string(b.app.last_swap());
  ASSERT_TRUE(b.app.on_trial());
  b.rig.drives().drive(3).set_mute(true);  // a dead drive: feedback lost, latched
  ASSERT_TRUE(b.rig.run_until([&] { return b.app.trial_reverts() == 1; }, 200'000));
  b.rig.drives().drive(3).set_mute(false);
  ASSERT_TRUE(b.rig.run_until([&] { return b.app.state() == app::AppState::disabled; }, 2'000'000))
      << app::to_string(b.app.state());
  EXPECT_EQ(b.app.reverted_fault(), app::FaultCause::feedback_lost);
  EXPECT_EQ(b.sequence(), 10u);
  EXPECT_EQ(b.app.engine().guide_count(), 2);
  EXPECT_FALSE(b.app.on_trial());
  EXPECT_EQ(b.inactive().state, image::SlotState::trial_failed);
}

// The swap reads the new guides back from the committed slot (ModelSource::load_guide):
// bit rot in the new guide's head after the commit is found there, the engine takes no
// guide it could not read, the swap fails (guide_refused, torque off) and the trial
// reverts to the running image, as a refused trial does.
TEST_F(HotSwap, AGuideThatNoLongerReadsBackFromTheSlotIsRefusedAndTheTrialReverts) {
  Board b(*flash, options);
  ASSERT_TRUE(b.rig.run_to_running());
  host::ImageUploader up(b.uploader_port, {});
  up.start(packed_set(three_guides(), 11, GuideMode::hard));
  ASSERT_TRUE(upload_until(b, up, [&] { return b.session.commits() == 1; }, 5'000'000)) << up.error();
  // The swap took the commit in the same poll (its first step is the hand's kinematics); the
  // index stays in the boot's storage, and no guide has been read back yet.
  ASSERT_TRUE(b.app.swap_searching());
  const image::ImageIndex<>* committed = b.boot.model_storage();
  ASSERT_EQ(committed->header.sequence, 11u);
  ASSERT_EQ(committed->guide_count, 3);
  ASSERT_EQ(committed->guides[2].id, kNewGuideId);
  const int slot = b.session.target_slot();
  const std::uint32_t base = image::split_in_halves(kGeometry).first_sector[static_cast<std::size_t>(slot)] *
                             kGeometry.sector_size_bytes;
  flash->flip_bits(base + committed->guides[2].record_offset, 0x01);  // guide 101's id, low byte

  ASSERT_TRUE(b.rig.run_until([&] { return b.app.last_swap() != app::SwapCheck::ok; }, 1'000'000));
  EXPECT_EQ(b.app.last_swap(), app::SwapCheck::guide_refused) << app::to_string(b.app.last_swap());
  EXPECT_EQ(b.app.swaps(), 0u);
  EXPECT_TRUE(b.rig.log().contains("app: hot swap: guide refused: the model's bytes did not read back from their source"));
  ASSERT_TRUE(b.rig.run_until([&] { return b.app.trial_reverts() == 1; }, 200'000));
  EXPECT_EQ(b.app.reverted_fault(), app::FaultCause::boot_failed);
  // Not an arm fault: the previous image boots and runs again without the host's enable.
  ASSERT_TRUE(b.rig.run_until([&] { return b.app.state() == app::AppState::running; }, 2'000'000))
      << app::to_string(b.app.state());
  EXPECT_EQ(b.sequence(), 10u);
  EXPECT_EQ(b.app.engine().guide_count(), 2);
  EXPECT_FALSE(b.app.on_trial());
  EXPECT_NE(b.inactive().state, image::SlotState::valid);  // the changed image no longer validates
}

TEST_F(HotSwap, ASwapDuringAFaultHoldIsRefusedAndTheImageWaitsForTheNextBoot) {
  Board b(*flash, options);
  ASSERT_TRUE(b.rig.run_to_running());
  b.rig.run_cycles(200);
  host::ImageUploader up(b.uploader_port, {});
  up.start(packed_set(three_guides(), 11, GuideMode::hard));
  // Once the last byte is programmed, before the uploader asks for the commit, feedback
  // stops: the app is holding (missing feedback, torque held) when the commit arrives.
  const std::uint32_t size = static_cast<std::uint32_t>(packed_set(three_guides(), 11, GuideMode::hard).size());
  ASSERT_TRUE(upload_until(b, up, [&] { return b.session.received() == size; }, 5'000'000));
  b.rig.drives().drive(0).set_mute(true);
  b.rig.run_cycles(1);
  ASSERT_GT(b.app.last_cycle().missing_run, 0u);
  ASSERT_EQ(b.app.state(), app::AppState::running);
  ASSERT_TRUE(upload_until(b, up, [&] { return up.finished(); }, 5'000'000));
  ASSERT_TRUE(up.ok()) << up.error();
  std::printf("at the refusal: %u hold ticks, %u ramp ticks, state %s\n", b.app.counter(app::Counter::hold_ticks),
              b.app.counter(app::Counter::ramp_ticks), app::to_string(b.app.state()));
  EXPECT_EQ(b.app.last_swap(), app::SwapCheck::fault_hold) << app::to_string(b.app.last_swap());
  EXPECT_TRUE(b.rig.log().contains("app: hot swap refused: fault or feedback hold"));
  EXPECT_EQ(b.app.swaps(), 0u);
  EXPECT_EQ(b.app.engine().guide_count(), 2);
  EXPECT_FALSE(b.app.on_trial());
  EXPECT_EQ(b.sequence(), 10u);
  const image::SlotReport r = b.inactive();
  EXPECT_EQ(r.state, image::SlotState::valid);
  EXPECT_EQ(r.trial, image::TrialState::pending);  // the next boot trial-boots it
  b.rig.drives().drive(0).set_mute(false);
  b.rig.run_cycles(20);
  Board again(*flash, options);
  ASSERT_TRUE(again.rig.run_to_running()) << app::to_string(again.app.fault_cause());
  EXPECT_EQ(again.sequence(), 11u);
  EXPECT_TRUE(again.app.on_trial());
  EXPECT_EQ(again.app.engine().guide_count(), 3);
}

TEST_F(HotSwap, OtherControllerParametersAreRefusedAndRunFromTheNextBoot) {
  Board b(*flash, options);
  ASSERT_TRUE(b.rig.run_to_running());
  ASSERT_TRUE(upload(b, packed_set(three_guides(), 11, GuideMode::soft)));  // default mode: params differ
  ASSERT_TRUE(b.rig.run_until([&] { return b.app.last_swap() != app::SwapCheck::ok; }, 100'000));
  EXPECT_EQ(b.app.last_swap(), app::SwapCheck::robot_differs);
  EXPECT_EQ(b.app.engine().guide_count(), 2);
  EXPECT_EQ(b.app.mode(), GuideMode::hard);
  EXPECT_EQ(b.inactive().trial, image::TrialState::pending);
}

// The board's services without heap, for counting the app's allocations alone (the
// simulated bus and the memory log allocate): the app's frames in fixed rings, bridged to a
// port of the simulated bus outside the counted poll; a log keeping its last line.
class RingPort final : public hal::Can {
 public:
  struct Ring {
    std::array<hal::CanFrame, 256> frames{};
    std::size_t head = 0, count = 0;
    bool push(const hal::CanFrame& f) {
      if (count == frames.size()) return false;
      frames[(head + count++) % frames.size()] = f;
      return true;
    }
    bool pop(hal::CanFrame& f) {
      if (count == 0) return false;
      f = frames[head];
      head = (head + 1) % frames.size();
      --count;
      return true;
    }
  };
  explicit RingPort(target_host::SimCanPort& bus) : bus_(&bus) {}
  hal::SendResult send(const hal::CanFrame& f) noexcept override {
    return out_.push(f) ? hal::SendResult::ok : hal::SendResult::queue_full;
  }
  bool receive(hal::CanFrame& f) noexcept override { return in_.pop(f); }
  hal::ErrorState error_state() noexcept override { return hal::ErrorState::error_active; }
  void bridge_in() {
    hal::CanFrame f;
    while (bus_->receive(f)) EXPECT_TRUE(in_.push(f));
  }
  void bridge_out() {
    hal::CanFrame f;
    while (out_.pop(f)) (void)bus_->send(f);
  }

 private:
  target_host::SimCanPort* bus_;
  Ring out_, in_;
};

class LastLineLog final : public hal::Log {
 public:
  void write(hal::LogLevel, std::string_view m) noexcept override {
    const std::size_t n = std::min(m.size(), last_.size() - 1);
    std::copy_n(m.begin(), n, last_.begin());
    last_[n] = '\0';
    ++lines_;
  }
  const char* last() const { return last_.data(); }
  int lines() const { return lines_; }

 private:
  std::array<char, 200> last_{};
  int lines_ = 0;
};

struct RigClock final : hal::Clock {
  host::AppRig<float>* rig;
  explicit RigClock(host::AppRig<float>& r) : rig(&r) {}
  hal::Micros now_us() noexcept override { return rig->now_us(); }
};
struct NoWatchdog final : hal::Watchdog {
  void start(std::uint32_t) noexcept override {}
  void kick() noexcept override {}
};

// 10⁴ ticks before the upload and 10⁴ after the swap (and every poll of the upload and the
// swap between): the app's poll allocates nothing.
TEST_F(HotSwap, TenThousandTicksBeforeAndAfterTheSwapAllocateNothing) {
  app::ImageBoot<float> boot(*flash, image::split_in_halves(kGeometry));
  host::AppRig<float> rig(test_inputs().robot, ready_pose(), boot, Board::config(options), Board::options(options));
  rig.pause_app(true);  // the rig's own app stays silent: the bus and drives are the counted app's
  RingPort port(rig.bus().attach("counted app"));
  LastLineLog log;
  RigClock clock(rig);
  NoWatchdog watchdog;
  app::ControllerApp<float> app({port, clock, watchdog, log}, Board::config(options), boot);
  app::UpdateSession session(*flash, boot, Board::update_config(options));
  app.attach_update(session);
  target_host::SimCanPort& uploader_port = rig.bus().attach("uploader");

  bool counting = false;  // from the first of the 10⁴ ticks
  const auto step = [&] {
    rig.step();
    port.bridge_in();
    count_allocations(counting);
    app.poll();
    count_allocations(false);
    port.bridge_out();
  };
  for (hal::Micros end = rig.now_us() + 500'000; rig.now_us() < end && app.state() != app::AppState::running;) step();
  ASSERT_EQ(app.state(), app::AppState::running) << app::to_string(app.fault_cause()) << ": " << log.last();
  const auto run_ticks = [&](std::uint32_t n) {
    const std::uint32_t end = app.last_cycle().index + n;
    while (app.last_cycle().index < end) step();
  };
  flash->reserve_log(100'000);  // the simulated flash logs every operation (a test aid that allocates)
  reset_allocations();
  counting = true;
  run_ticks(10'000);
  const long before = allocations();
  host::ImageUploader up(uploader_port, {});
  up.start(packed_set(three_guides(), 11, GuideMode::hard));
  for (hal::Micros end = rig.now_us() + 5'000'000; rig.now_us() < end && app.swaps() == 0;) {
    up.poll(rig.now_us());
    step();
  }
  ASSERT_EQ(app.swaps(), 1u) << app::to_string(app.last_swap()) << " " << up.error() << " " << log.last();
  const long during = allocations() - before;
  run_ticks(10'000);
  std::printf("allocations in the app's poll: %ld in 10^4 ticks before, %ld during the upload and swap, %ld in 10^4 "
              "ticks after\n",
              before, during, allocations() - before - during);
  EXPECT_EQ(allocations(), 0);
  EXPECT_EQ(app.state(), app::AppState::running);
  EXPECT_EQ(app.counter(app::Counter::feedback_missing), 0u);
  EXPECT_EQ(app.counter(app::Counter::overrun), 0u);
  EXPECT_FALSE(app.on_trial());  // confirmed on the way
}

}  // namespace
}  // namespace pvg::test
