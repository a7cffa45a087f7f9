// Foreign senders on the bus (issue 19, item 5), on the simulated bus with the app and its
// drives running: a second sender of a drive's feedback, a second SYNC producer or NMT
// master, another node configuring a drive, and feedback that comes and goes. Each
// latches its documented fault (or, configured so, is only counted), and the engine
// never runs on a value no drive measured.
#include <gtest/gtest.h>

#include <functional>
#include <optional>

#include "app_rig.hpp"
#include "pvg/can/sync.hpp"

namespace pvg::test {
namespace {

using App = app::ControllerApp<float>;
using app::AppState;
using app::Counter;
using app::FaultCause;
using target_host::FaultClass;
using target_host::FaultRule;

class ForeignSenders : public ::testing::Test {
 protected:
  std::optional<AppRig<float>> rig;
  int cycles_checked = 0, mismatches = 0;

  void start(const std::function<void(App::Config&)>& tweak = {}) {
    rig.emplace(RigOptions{}, tweak);
    ASSERT_TRUE(rig->run_to_running());
    // Every tick ran on what the drives measured for that cycle.
    rig->on_cycle([this](const App::CycleReport& r) {
      if (!r.ticked) return;
      ++cycles_checked;
      for (int j = 0; j < 7; ++j) {
        const host::SimDrive& d = rig->drives().drive(j);
        const float q = static_cast<float>(d.sent_feedback().position_counts) * 6.283185307179586f /
                        static_cast<float>(d.config().counts_per_rev);
        if (d.sent_feedback_counter() != r.sync_counter || r.q_rad(j) != q) ++mismatches;
      }
    });
    rig->run_cycles(20);
  }
  std::uint32_t c(Counter k) { return rig->app().counter(k); }
  // The next `frames` feedback frames of drive 5 are lost on the bus.
  void lose_feedback_of_drive_5(int frames) {
    FaultRule r;
    r.kind = FaultClass::loss;
    r.match_id = can::id::tpdo1(5);
    r.not_before_ns = rig->now_ns();
    r.count = frames;
    rig->bus().add_fault(r);
  }

  // After every SYNC, another node sends drive 3's feedback for that cycle, with the right
  // counter and a valid CRC but a position no drive measured, for `cycles` cycles.
  void run_with_second_feedback_sender(std::uint32_t cycles) {
    std::optional<std::uint8_t> due;
    rig->bus().set_monitor([&](const target_host::BusTraceEntry& e) {
      std::uint8_t counter = 0;
      if (!e.error && can::decode_sync(e.frame, counter)) due = counter;
    });
    const std::uint32_t end = rig->app().last_cycle().index + cycles;
    while (rig->app().last_cycle().index < end && rig->now_us() < 1'000'000) {
      rig->step();
      if (due) {
        const can::DriveFeedback bogus{0x0627, 12'345'678, 0};
        ASSERT_EQ(rig->host_port().send(can::encode_feedback(can::BusProfile::fd, 3, *due, bogus).frames[0]),
                  hal::SendResult::ok);
        due.reset();
      }
    }
    rig->bus().set_monitor({});
  }
};

TEST_F(ForeignSenders, ASecondSenderOfADrivesFeedbackLatchesAndIsNeverUsed) {
  start();
  run_with_second_feedback_sender(50);
  EXPECT_EQ(rig->app().state(), AppState::fault);
  EXPECT_EQ(rig->app().fault_cause(), FaultCause::duplicate_feedback);
  EXPECT_GE(c(Counter::duplicate_feedback), 1u);
  EXPECT_TRUE(rig->log().contains("fault latched: two senders of one drive's feedback (drive 3)"));
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(cycles_checked, 15);
}

// Configured to count only: no latch, but a contested cycle is never ticked, so a sender
// that keeps at it ends in the ordinary feedback-loss reaction.
TEST_F(ForeignSenders, CountOnlyStillNeverUsesAContestedCycle) {
  start([](App::Config& c) { c.foreign_frames = App::Config::ForeignFrames::count; });
  run_with_second_feedback_sender(60);
  EXPECT_GE(c(Counter::duplicate_feedback), 20u);
  EXPECT_EQ(rig->app().fault_cause(), FaultCause::feedback_lost);
  EXPECT_EQ(mismatches, 0);
}

TEST_F(ForeignSenders, ASecondSyncProducerLatches) {
  start();
  ASSERT_EQ(rig->host_port().send(can::encode_sync(1)), hal::SendResult::ok);
  rig->run_cycles(2);
  EXPECT_EQ(rig->app().fault_cause(), FaultCause::foreign_sender);
  EXPECT_EQ(c(Counter::foreign_frame), 1u);
}

TEST_F(ForeignSenders, NmtFromAnotherMasterLatches) {
  start();
  ASSERT_EQ(rig->host_port().send(can::encode_nmt(can::NmtCommand::enter_pre_operational, 4)), hal::SendResult::ok);
  rig->run_cycles(2);
  EXPECT_EQ(rig->app().fault_cause(), FaultCause::foreign_sender);
}

// Another node writes a drive's object while the app runs (here: drive 6's heartbeat off).
TEST_F(ForeignSenders, AnotherNodeConfiguringADriveLatches) {
  start();
  ASSERT_EQ(rig->host_port().send(can::encode_sdo_download(6, can::cia402::object::kProducerHeartbeat, 0, 2)),
            hal::SendResult::ok);
  rig->run_cycles(2);
  EXPECT_EQ(rig->app().fault_cause(), FaultCause::foreign_sender);
}

// A node that answers the host as the app would (a reply or telemetry identifier).
TEST_F(ForeignSenders, AnotherNodeSpeakingAsTheHostLinkLatches) {
  start();
  ASSERT_EQ(rig->host_port().send(can::encode_host_status(can::BusProfile::fd, 9, {})), hal::SendResult::ok);
  rig->run_cycles(2);
  EXPECT_EQ(rig->app().fault_cause(), FaultCause::foreign_sender);
}

// Drive 5 loses 20 of every 21 feedback frames: the consecutive-loss reaction resets at
// each good cycle and never latches; the window (default at 1 kHz: more than 20 missing
// in 210 cycles) does.
TEST_F(ForeignSenders, IntermittentFeedbackLossLatches) {
  start();
  for (int burst = 0; burst < 4 && rig->app().state() == AppState::running; ++burst) {
    lose_feedback_of_drive_5(20);
    for (int k = 0; k < 21 && rig->app().state() == AppState::running; ++k) rig->run_cycles(1);
  }
  EXPECT_EQ(rig->app().fault_cause(), FaultCause::feedback_intermittent);
  EXPECT_EQ(c(Counter::feedback_missing), 21u) << "latched at the 21st missing cycle of the window";
  EXPECT_EQ(mismatches, 0);
}

// An outage a little shorter than the consecutive-loss latch is held and recovered from,
// and does not count as intermittent.
TEST_F(ForeignSenders, OneShortOutageIsNotIntermittent) {
  start();
  lose_feedback_of_drive_5(20);
  rig->run_cycles(300);
  EXPECT_EQ(rig->app().state(), AppState::running) << app::to_string(rig->app().fault_cause());
  EXPECT_EQ(c(Counter::feedback_missing), 20u);
}

}  // namespace
}  // namespace pvg::test
