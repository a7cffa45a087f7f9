// Faults against the running app: each IEC 61784-3 error class injected on the bus
// (detected, counted, the bad frame never used), the missing-feedback reaction timings
// in simulated time, bus-off, drive faults, non-finite values, overruns.
#include <gtest/gtest.h>

#include <cmath>

#include "app_rig.hpp"
#include "pvg/can/emcy.hpp"

namespace pvg::test {
namespace {

using app::AppState;
using app::Counter;
using app::FaultCause;
using can::cia402::PowerState;
using target_host::FaultClass;
using target_host::FaultRule;

// Every cycle the engine ran on must have used exactly what each drive measured for
// that cycle: a bad frame that slipped through would show up as a difference.
class RunningApp : public ::testing::Test {
 protected:
  AppRig<float> rig;
  int cycles_checked = 0;
  int mismatches = 0;

  void SetUp() override {
    ASSERT_TRUE(rig.run_to_running());
    rig.on_cycle([this](const auto& r) { check_used_feedback(r); });
    rig.run_cycles(20);
  }
  void check_used_feedback(const AppRig<float>::App::CycleReport& r) {
    if (!r.ticked) return;
    ++cycles_checked;
    for (int j = 0; j < 7; ++j) {
      const host::SimDrive& d = rig.drives().drive(j);
      const float rad_per_count = 6.283185307179586f / static_cast<float>(d.config().counts_per_rev);
      const float q = static_cast<float>(d.sent_feedback().position_counts) * rad_per_count;
      if (d.sent_feedback_counter() != r.sync_counter || r.q_rad(j) != q) ++mismatches;
    }
  }
  FaultRule rule(FaultClass kind, std::uint32_t id) {
    FaultRule r;
    r.kind = kind;
    r.match_id = id;
    r.not_before_ns = rig.now_ns();
    return r;
  }
  std::uint32_t c(Counter k) { return rig.app().counter(k); }
  void expect_still_running_and_clean() {
    EXPECT_EQ(rig.app().state(), AppState::running) << app::to_string(rig.app().fault_cause());
    EXPECT_EQ(mismatches, 0);
    EXPECT_GT(cycles_checked, 40);
    EXPECT_EQ(rig.bus().fault_events().size(), 1u);
  }
};

TEST_F(RunningApp, CorruptionIsCaughtByTheCrcAndTheCommandHeld) {
  FaultRule r = rule(FaultClass::corruption, can::id::tpdo1(3));
  r.byte = 6;  // position, bits 16..23
  r.xor_mask = 0x80;
  rig.bus().add_fault(r);
  rig.run_cycles(30);
  EXPECT_EQ(c(Counter::e2e_crc_error), 1u);
  EXPECT_EQ(c(Counter::feedback_missing), 1u);
  EXPECT_EQ(c(Counter::hold_ticks), 1u);
  expect_still_running_and_clean();
}

TEST_F(RunningApp, RepetitionIsRecognisedByTheCounter) {
  rig.bus().add_fault(rule(FaultClass::repetition, can::id::tpdo1(3)));
  rig.run_cycles(30);
  EXPECT_EQ(c(Counter::e2e_repeated), 1u);
  EXPECT_EQ(c(Counter::feedback_missing), 0u);
  expect_still_running_and_clean();
}

TEST_F(RunningApp, WrongSequenceIsRecognisedByTheCounter) {
  rig.bus().add_fault(rule(FaultClass::wrong_sequence, can::id::tpdo1(3)));
  rig.run_cycles(30);
  EXPECT_EQ(c(Counter::e2e_wrong_sequence), 1u);
  EXPECT_EQ(c(Counter::feedback_missing), 1u);  // the held-back frame's own cycle
  expect_still_running_and_clean();
}

TEST_F(RunningApp, LossIsMissingFeedback) {
  rig.bus().add_fault(rule(FaultClass::loss, can::id::tpdo1(5)));
  rig.run_cycles(30);
  EXPECT_EQ(c(Counter::feedback_missing), 1u);
  EXPECT_EQ(c(Counter::hold_ticks), 1u);
  expect_still_running_and_clean();
}

TEST_F(RunningApp, UnacceptableDelayIsLateAndNotUsed) {
  FaultRule r = rule(FaultClass::delay, can::id::tpdo1(5));
  r.delay_ns = 600'000;  // lands after the 800 µs deadline, before the next SYNC
  rig.bus().add_fault(r);
  rig.run_cycles(30);
  EXPECT_EQ(c(Counter::feedback_late), 1u);
  EXPECT_EQ(c(Counter::feedback_missing), 1u);
  expect_still_running_and_clean();
}

TEST_F(RunningApp, InsertionWithAValidCrcButAnotherCycleIsRejected) {
  // A well-formed, correctly protected feedback frame for drive 3 from nobody: its
  // counter belongs to no open cycle.
  can::DriveFeedback bogus{0x0627, 12'345'678, 0};
  const std::uint8_t counter = static_cast<std::uint8_t>((rig.app().last_cycle().sync_counter + 100) % 240 + 1);
  FaultRule r = rule(FaultClass::insertion, can::id::tpdo1(3));
  r.frame = can::encode_feedback(can::BusProfile::fd, 3, counter, bogus).frames[0];
  rig.bus().add_fault(r);
  rig.run_cycles(30);
  EXPECT_EQ(c(Counter::e2e_wrong_sequence), 1u);
  EXPECT_EQ(c(Counter::feedback_missing), 0u);
  expect_still_running_and_clean();
}

TEST_F(RunningApp, InsertionOfAnUndefinedIdentifierIsCounted) {
  FaultRule r = rule(FaultClass::insertion, can::id::tpdo1(3));
  r.frame = can::classic_frame(0x1F0, 8);
  rig.bus().add_fault(r);
  rig.run_cycles(30);
  EXPECT_EQ(c(Counter::unknown_frame), 1u);
  expect_still_running_and_clean();
}

TEST_F(RunningApp, MasqueradeOfANonSafetyPayloadFailsTheCrc) {
  // Another device's 12-byte payload sent under drive 3's feedback identifier.
  hal::CanFrame f = can::pvg_frame(can::BusProfile::fd, can::id::tpdo1(3), 12);
  for (std::size_t i = 0; i < 12; ++i) f.data[i] = static_cast<std::uint8_t>(0xA5 ^ (i * 29));
  ASSERT_FALSE(can::e2e_crc_ok(f));
  FaultRule r = rule(FaultClass::masquerade, can::id::tpdo1(2));
  r.frame = f;
  rig.bus().add_fault(r);
  rig.run_cycles(30);
  EXPECT_EQ(c(Counter::e2e_crc_error), 1u);
  expect_still_running_and_clean();
}

TEST_F(RunningApp, AddressingToTheWrongNodeFailsTheCrc) {
  FaultRule r = rule(FaultClass::addressing, can::id::tpdo1(2));
  r.new_id = can::id::tpdo1(3);
  rig.bus().add_fault(r);
  rig.run_cycles(30);
  EXPECT_EQ(c(Counter::e2e_crc_error), 1u);      // drive 2's frame arriving as drive 3's
  EXPECT_EQ(c(Counter::feedback_missing), 1u);   // so drive 2 is missing that cycle
  expect_still_running_and_clean();
}

TEST_F(RunningApp, LostSyncCostsOneHeldCycle) {
  rig.bus().add_fault(rule(FaultClass::loss, can::id::kSync));
  rig.run_cycles(30);
  EXPECT_EQ(c(Counter::feedback_missing), 1u);
  EXPECT_EQ(c(Counter::hold_ticks), 1u);
  expect_still_running_and_clean();
}

TEST_F(RunningApp, CorruptedCommandIsRefusedByEveryDrive) {
  FaultRule r = rule(FaultClass::corruption, can::id::kCommandFd);
  r.byte = 5;
  rig.bus().add_fault(r);
  rig.run_cycles(30);
  for (int j = 0; j < 7; ++j) EXPECT_EQ(rig.drives().drive(j).counters().bad_crc, 1u) << j;
  EXPECT_EQ(rig.app().state(), AppState::running);
}

// ---- missing feedback: hold 3 cycles, guide force zero by 10 ms, latch by 20 ms ----

struct Timeline {
  std::vector<AppRig<float>::App::CycleReport> cycles;
  std::vector<AppState> states;
};

TEST_F(RunningApp, MissingFeedbackHoldsThenRampsThenLatchesOnTime) {
  rig.run_cycles(200);  // let gravity compensation settle after start
  Timeline tl;
  rig.on_cycle([&](const auto& r) {
    check_used_feedback(r);
    tl.cycles.push_back(r);
    tl.states.push_back(rig.app().state());
  });
  const auto before = rig.app().last_cycle();
  rig.drives().drive(3).set_mute(true);
  rig.run_cycles(30);

  std::size_t first = 0;
  while (first < tl.cycles.size() && tl.cycles[first].missing_run != 1) ++first;
  ASSERT_LT(first, tl.cycles.size());
  const hal::Micros t_miss = tl.cycles[first].processed_us;  // the first missed deadline
  EXPECT_EQ(t_miss - tl.cycles[first].sync_us, 800u);
  const auto& last_good = first > 0 ? tl.cycles[first - 1] : before;
  // Hold: exactly the last command, three cycles.
  for (std::size_t k = first; k < first + 3; ++k) {
    EXPECT_EQ(tl.cycles[k].torque_permille, last_good.torque_permille) << "cycle " << k - first;
    EXPECT_FALSE(tl.cycles[k].ticked);
  }
  // Ramp: the guide share falls strictly to zero; zero no later than 10 ms after the miss.
  float prev_scale = 1.0f;
  std::size_t zero_at = 0;
  for (std::size_t k = first + 3; k < tl.cycles.size() && tl.states[k] == AppState::running; ++k) {
    EXPECT_LT(tl.cycles[k].guide_scale, prev_scale);
    prev_scale = tl.cycles[k].guide_scale;
    if (prev_scale == 0.0f) {
      zero_at = k;
      break;
    }
  }
  ASSERT_NE(zero_at, 0u);
  EXPECT_LE(tl.cycles[zero_at].processed_us - t_miss, 10'000u);
  EXPECT_EQ(tl.cycles[zero_at].processed_us - t_miss, 10'000u);  // and not earlier than it must
  // With the guide share gone the command is gravity compensation at the last known pose.
  const auto g = rig.app().engine().last_output().gravity_nm;
  for (int j = 0; j < 7; ++j) {
    const float nm = rig.app().permille_to_nm(j, tl.cycles[zero_at].torque_permille[static_cast<std::size_t>(j)]);
    EXPECT_NEAR(nm, g(j), 0.5f * rig.app().permille_to_nm(j, 1) + 1e-4f) << j;
  }
  // Latch: no later than 20 ms after the miss.
  std::size_t latched = first;
  while (latched < tl.cycles.size() && tl.states[latched] != AppState::fault) ++latched;
  ASSERT_LT(latched, tl.cycles.size());
  EXPECT_LE(tl.cycles[latched].processed_us - t_miss, 20'000u);
  EXPECT_EQ(rig.app().fault_cause(), FaultCause::feedback_lost);
  EXPECT_EQ(c(Counter::hold_ticks), 3u);
  EXPECT_EQ(c(Counter::ramp_ticks), 17u);  // 7 ramping, 10 at zero until the latch
  EXPECT_EQ(c(Counter::fault_latched), 1u);
  // Latched: quick stop, no torque; the other drives stop and brake.
  for (int j = 0; j < 7; ++j) {
    EXPECT_EQ(tl.cycles[latched].torque_permille[static_cast<std::size_t>(j)], 0);
    EXPECT_EQ(tl.cycles[latched].controlword[static_cast<std::size_t>(j)], can::cia402::control::kQuickStop);
  }
  rig.run_cycles(5);
  for (int j = 0; j < 7; ++j) {
    EXPECT_EQ(rig.drives().drive(j).torque_nm(), 0.0) << j;
    EXPECT_TRUE(rig.drives().plant().brake(j)) << j;
  }
  EXPECT_EQ(mismatches, 0);
}

TEST_F(RunningApp, FeedbackBackDuringTheRampResumesWithoutATorqueStep) {
  rig.run_cycles(200);
  std::vector<AppRig<float>::App::CycleReport> cycles;
  rig.on_cycle([&](const auto& r) {
    check_used_feedback(r);
    cycles.push_back(r);
  });
  rig.drives().drive(3).set_mute(true);
  rig.run_cycles(6);  // 3 held, then ramping
  rig.drives().drive(3).set_mute(false);
  rig.run_cycles(60);
  EXPECT_EQ(rig.app().state(), AppState::running);
  EXPECT_EQ(c(Counter::hold_ticks), 3u);
  EXPECT_GE(c(Counter::ramp_ticks), 2u);
  EXPECT_EQ(c(Counter::fault_latched), 0u);
  // After the ramp the guide share comes back no faster than the rate limit allows.
  const float cap = rig.app().engine().params().torque_step_cap_nm;
  bool resumed = false;
  for (std::size_t k = 1; k < cycles.size(); ++k) {
    if (!cycles[k].ticked) continue;
    resumed = resumed || cycles[k - 1].missing_run > 0;
    if (!resumed) continue;
    for (int j = 0; j < 7; ++j) {
      const auto jj = static_cast<std::size_t>(j);
      const float step = rig.app().permille_to_nm(j, cycles[k].torque_permille[jj] - cycles[k - 1].torque_permille[jj]);
      EXPECT_LE(std::abs(step), cap + 1e-4f) << "cycle " << k << " joint " << j;
    }
  }
  EXPECT_TRUE(resumed);
  EXPECT_EQ(mismatches, 0);
}

TEST_F(RunningApp, BusOffTurnsTorqueOffAtOnce) {
  std::vector<target_host::BusTraceEntry> trace;
  rig.bus().set_monitor([&](const target_host::BusTraceEntry& e) { trace.push_back(e); });
  const std::uint64_t t_off = rig.now_ns();
  rig.app_port().force_bus_off();
  rig.step();
  EXPECT_EQ(rig.app().state(), AppState::fault);
  EXPECT_EQ(rig.app().fault_cause(), FaultCause::bus_off);
  EXPECT_EQ(c(Counter::bus_off), 1u);
  for (auto p : rig.app().last_cycle().torque_permille) EXPECT_EQ(p, 0);
  // Nothing from the app while bus-off; after recovery, first command: quick stop, zero torque.
  rig.run_us(12'000);
  const hal::CanFrame* first_cmd = nullptr;
  for (const auto& e : trace) {
    if (e.sender != "app" || e.start_ns <= t_off) continue;
    EXPECT_GE(e.start_ns, t_off + 1'408'000u);  // 128 × 11 bit times at 1 Mbit/s
    if (e.frame.id == can::id::kCommandFd && first_cmd == nullptr) first_cmd = &e.frame;
  }
  ASSERT_NE(first_cmd, nullptr);
  for (can::NodeId n = 1; n <= 7; ++n) {
    can::DriveCommand cmd;
    std::uint8_t ctr;
    ASSERT_EQ(can::decode_command(*first_cmd, can::BusProfile::fd, n, 7, cmd, ctr), can::PdoDecode::ok);
    EXPECT_EQ(cmd.torque_permille, 0);
    EXPECT_EQ(cmd.controlword, can::cia402::control::kQuickStop);
  }
  for (int j = 0; j < 7; ++j) {
    EXPECT_EQ(rig.drives().drive(j).torque_nm(), 0.0);
    EXPECT_TRUE(rig.drives().plant().brake(j));
  }
  EXPECT_EQ(mismatches, 0);
}

// The controller's error counters reach the app's counters: each failed transmission (an
// error frame, TEC += 8, ISO 11898-1) shows in tec_peak; below error-passive the app runs on.
TEST_F(RunningApp, TransmitErrorsRaiseTheTecPeakWhileTheAppRunsOn) {
  EXPECT_EQ(c(Counter::tec_peak), 0u);
  EXPECT_TRUE(rig.app().can_errors().known);
  rig.app_port().fail_next_transmissions(5);
  rig.run_cycles(3);
  EXPECT_EQ(c(Counter::tec_peak), 40u);                   // 5 × 8, the peak
  EXPECT_LT(rig.app().can_errors().transmit_errors, 40);  // each success since took 1 off
  EXPECT_EQ(rig.app().state(), AppState::running);
  EXPECT_EQ(c(Counter::error_passive), 0u);
  EXPECT_EQ(c(Counter::rx_lost), 0u);
  EXPECT_EQ(c(Counter::rec_peak), 0u);
}

TEST_F(RunningApp, DriveFaultLatchesAndTheHostCanRecover) {
  rig.drives().drive(2).inject_fault(can::emcy_code::kOverCurrent);
  rig.run_cycles(5);
  EXPECT_EQ(rig.app().state(), AppState::fault);
  EXPECT_EQ(rig.app().fault_cause(), FaultCause::emergency);
  EXPECT_EQ(c(Counter::emergency), 1u);
  EXPECT_EQ(rig.app().drive(2).last_emcy, can::emcy_code::kOverCurrent);
  rig.run_cycles(5);
  rig.send_host(can::HostCommandKind::enable, 0);
  ASSERT_TRUE(rig.run_to_running(100'000));
  EXPECT_EQ(rig.drives().drive(2).state(), PowerState::operation_enabled);
  EXPECT_EQ(rig.app().fault_cause(), FaultCause::none);
}

TEST_F(RunningApp, HeartbeatLossLatches) {
  rig.drives().drive(5).stop_heartbeat();  // drive 6 goes on with everything else
  ASSERT_TRUE(rig.run_until([&] { return rig.app().state() == AppState::fault; }, 500'000));
  EXPECT_EQ(rig.app().fault_cause(), FaultCause::heartbeat_lost);
  EXPECT_EQ(c(Counter::heartbeat_lost), 1u);
}

TEST_F(RunningApp, StarvedAppCountsOverrunsAndTheWatchdogNotices) {
  EXPECT_EQ(rig.watchdog().expiries(), 0u);
  rig.pause_app(true);
  rig.run_us(25'000);  // longer than the 20 ms watchdog timeout
  rig.pause_app(false);
  rig.run_cycles(3);
  EXPECT_EQ(rig.watchdog().expiries(), 1u);
  EXPECT_GE(c(Counter::overrun), 20u);
  // The drives saw no commands for 25 ms: their own 10 ms deadline stopped them, and
  // the app latched as soon as it saw them leave Operation Enabled.
  EXPECT_EQ(rig.app().state(), AppState::fault);
}

// ---- non-finite: a model whose rail overflows float ----

class OverflowingModel final : public app::ModelSource<GuideEngine<float>> {
 public:
  app::BootResult load(GuideEngine<float>& engine) noexcept override {
    ControllerParams<float> p;
    if (engine.configure(p, convert_chain<float>(test_inputs().robot.chain)) != Status::ok) return {false, 1, "configure"};
    engine.clear_guides();
    GmrModel<float, config::kMaxGaussians> m = convert_model<float>(test_inputs().guides[0]);
    for (int e = 0; e < m.count; ++e) m.components[static_cast<std::size_t>(e)].mean_x = Vec3<float>(3e38f, 3e38f, 3e38f);
    if (engine.add_guide(m) != Status::ok) return {false, 2, "add_guide"};
    return {true, 0, ""};
  }
};

TEST(AppNonFinite, GuideForceIsZeroedAndOnlyFiniteTorquesAreSent) {
  OverflowingModel model;
  host::AppRig<float>::Options o;
  o.drives.plant_step_s = 1e-4;
  o.drives.rated_torque_mnm = host::rated_torques_mnm(test_inputs().robot);
  host::AppRig<float> rig(test_inputs().robot, ready_pose(), model,
                          host::app_config<float>(test_inputs().robot, can::BusProfile::fd, o.rates), o);
  auto& app = rig.app();
  auto& drives = rig.drives();
  std::uint32_t ticked = 0;
  rig.on_cycle([&](const host::AppRig<float>::App::CycleReport& r) {
    if (r.ticked && r.index > ticked) {
      ticked = r.index;
      EXPECT_EQ(app.engine().last_output().force_n.norm(), 0.0f);
    }
  });
  rig.run_us(600'000);
  ASSERT_EQ(app.state(), app::AppState::running) << app::to_string(app.fault_cause());
  EXPECT_GT(app.counter(Counter::non_finite), 100u);
  // Gravity compensation still held the arm.
  EXPECT_LT((drives.plant().q() - ready_pose()).cwiseAbs().maxCoeff(), 0.02);
}

}  // namespace
}  // namespace pvg::test
