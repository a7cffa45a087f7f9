// DriveBus on its own, against a scripted port: the start-up (NMT, boot-up, SDO set-up
// of every drive in parallel), the cycle (SYNC cadence, feedback assembly and its E2E
// counters, the deadline, overruns), drive states, heartbeats, EMCY and the commands.
#include <gtest/gtest.h>

#include "pvg/app/drive_bus.hpp"
#include "pvg/can/emcy.hpp"
#include "pvg/can/host_link.hpp"
#include "pvg/can/sync.hpp"
#include "drive_bus_rig.hpp"

namespace pvg::app {
namespace {

using test::kDrives;
using Rig = test::DriveBusRig;

using can::cia402::PowerState;
using Kind = DriveBus::Event::Kind;

TEST(DriveBus, ResetSendsNmtResetCommunicationAndWaitsForEveryBootUp) {
  Rig r;
  r.bus.reset(kDrives, can::BusProfile::fd, 1000, 800);
  ASSERT_EQ(r.can.sent.size(), 1u);
  can::NmtCommand cmd;
  can::NodeId node = 99;
  ASSERT_TRUE(can::decode_nmt(r.can.sent[0], cmd, node));
  EXPECT_EQ(cmd, can::NmtCommand::reset_communication);
  EXPECT_EQ(node, can::kAllNodes);
  EXPECT_EQ(r.bus.first_not_booted(), 0);
  const DriveBus::Event ev = r.frame(can::encode_heartbeat(2, can::NmtState::boot_up), 77);
  EXPECT_EQ(ev.kind, Kind::heartbeat);
  EXPECT_EQ(ev.drive, 1);
  EXPECT_EQ(ev.nmt, can::NmtState::boot_up);
  EXPECT_EQ(r.bus.drive(1).last_heartbeat_us, 77u);
  r.bus.mark_booted(1);
  EXPECT_EQ(r.bus.first_not_booted(), 0);
  r.bus.mark_booted(0);
  EXPECT_EQ(r.bus.first_not_booted(), 2);
  r.bus.mark_booted(2);
  EXPECT_EQ(r.bus.first_not_booted(), -1);
}

TEST(DriveBus, ConfiguresEveryDriveInParallelThenStartsTheNetwork) {
  Rig r;
  r.bus.reset(kDrives, can::BusProfile::fd, 1000, 800);
  r.can.sent.clear();
  for (int j = 0; j < kDrives; ++j) r.bus.start_setup(j, DriveSetupValues{}, 20'000);
  bool done = true;
  EXPECT_EQ(r.bus.poll_setup(0, done), -1);
  EXPECT_FALSE(done);
  ASSERT_EQ(r.can.sent.size(), 3u) << "one request per drive at once";
  for (int j = 0; j < kDrives; ++j) EXPECT_EQ(r.can.sent[static_cast<std::size_t>(j)].id, can::id::sdo_request(static_cast<can::NodeId>(j + 1)));
  r.answer_setup();
  for (int j = 0; j < kDrives; ++j) {
    EXPECT_EQ(r.bus.drive(j).setup.state(), SetupState::done);
    r.bus.set_command_limits(j, {321, 4});
    EXPECT_EQ(r.bus.drive(j).rated_mnm, 10'000u);
    EXPECT_EQ(r.bus.drive(j).limits.limit, 321);
  }
  r.bus.start_cyclic(5000);
  ASSERT_EQ(r.can.sent.size(), 1u);
  can::NmtCommand cmd;
  can::NodeId node = 99;
  ASSERT_TRUE(can::decode_nmt(r.can.sent[0], cmd, node));
  EXPECT_EQ(cmd, can::NmtCommand::start);
  EXPECT_TRUE(r.bus.cyclic_running());
  EXPECT_EQ(r.bus.drive(2).last_heartbeat_us, 5000u) << "heartbeats are timed from the start";
}

TEST(DriveBus, ASetupAbortNamesTheDriveAndIsCounted) {
  Rig r;
  r.bus.reset(kDrives, can::BusProfile::fd, 1000, 800);
  for (int j = 0; j < kDrives; ++j) r.bus.start_setup(j, DriveSetupValues{}, 20'000);
  bool done = false;
  (void)r.bus.poll_setup(0, done);
  r.frame(can::encode_sdo_abort(can::id::sdo_response(2), can::cia402::object::kDeviceType, can::sdo_abort::kNoObject));
  EXPECT_EQ(r.bus.poll_setup(0, done), 1);
  EXPECT_FALSE(done);
  EXPECT_EQ(r.counters[Counter::sdo_abort], 1u);
  EXPECT_EQ(r.bus.drive(1).setup.failure(), SetupFailure::abort);
  EXPECT_EQ(r.bus.drive(1).setup.abort_code(), can::sdo_abort::kNoObject);
  EXPECT_EQ(describe_failure(1, r.bus.drive(1).setup).view(),
            "app: drive 2 setup failed at object 0x1000:0: SDO abort 0x06020000 (object does not exist)");
}

TEST(DriveBus, AnUnansweredRequestIsRetriedOnceThenFails) {
  Rig r;
  r.bus.reset(1, can::BusProfile::fd, 1000, 800);
  r.bus.start_setup(0, DriveSetupValues{}, 20'000);
  r.can.sent.clear();
  bool done = false;
  EXPECT_EQ(r.bus.poll_setup(0, done), -1);
  EXPECT_EQ(r.bus.poll_setup(19'999, done), -1);
  EXPECT_EQ(r.can.sent.size(), 1u);
  EXPECT_EQ(r.bus.poll_setup(20'000, done), -1);  // the retry
  EXPECT_EQ(r.can.sent.size(), 2u);
  EXPECT_EQ(r.counters[Counter::sdo_timeout], 1u);
  EXPECT_EQ(r.bus.poll_setup(40'000, done), 0);
  EXPECT_EQ(r.counters[Counter::sdo_timeout], 2u);
  EXPECT_EQ(r.bus.drive(0).setup.failure(), SetupFailure::timeout);
}

TEST(DriveBus, SyncOpensACycleThatClosesWhenEveryDrivesFeedbackIsIn) {
  Rig r;
  r.start();
  EXPECT_FALSE(r.bus.close_cycle_if_due(0));
  r.bus.open_cycle_if_due(0);
  ASSERT_EQ(r.can.sent.size(), 1u);
  std::uint8_t counter = 0;
  ASSERT_TRUE(can::decode_sync(r.can.sent[0], counter));
  EXPECT_EQ(counter, 1);
  r.bus.open_cycle_if_due(999);
  EXPECT_EQ(r.can.sent.size(), 1u) << "one SYNC per period";
  r.feedback(0, 1, 0x0027, 1000, -5);
  r.feedback(1, 1, 0x0027, 2000, 0);
  EXPECT_FALSE(r.bus.close_cycle_if_due(100));
  r.feedback(2, 1, 0x0627, 3000, 7);
  EXPECT_TRUE(r.bus.close_cycle_if_due(120));
  EXPECT_EQ(r.record.index, 1u);
  EXPECT_EQ(r.record.sync_counter, 1);
  EXPECT_EQ(r.record.processed_us, 120u);
  EXPECT_TRUE(r.record.complete);
  EXPECT_EQ(r.record.missing_run, 0);
  EXPECT_EQ(r.bus.drive(2).feedback.position_counts, 3000);
  EXPECT_EQ(r.bus.drive(0).feedback.velocity_counts_per_s, -5);
  EXPECT_EQ(r.bus.drive(2).power, PowerState::operation_enabled);
  EXPECT_EQ(r.bus.first_not_enabled(), -1);
  EXPECT_EQ(r.bus.enabled_mask(), 0b111);
  EXPECT_FALSE(r.bus.close_cycle_if_due(130)) << "a cycle closes once";
  r.bus.open_cycle_if_due(1000);
  ASSERT_TRUE(can::decode_sync(r.can.sent.back(), counter));
  EXPECT_EQ(counter, 2);
}

TEST(DriveBus, TheDeadlineClosesAnIncompleteCycleAndTheRunOfThemIsCounted) {
  Rig r;
  r.start();
  for (int cycle = 1; cycle <= 3; ++cycle) {
    const hal::Micros t = static_cast<hal::Micros>(cycle - 1) * 1000;
    r.bus.open_cycle_if_due(t);
    r.feedback(0, static_cast<std::uint8_t>(cycle));
    r.feedback(1, static_cast<std::uint8_t>(cycle));
    EXPECT_FALSE(r.bus.close_cycle_if_due(t + 799));
    EXPECT_TRUE(r.bus.close_cycle_if_due(t + 800));
    EXPECT_FALSE(r.record.complete);
    EXPECT_EQ(r.record.missing_run, cycle);
  }
  EXPECT_EQ(r.counters[Counter::feedback_missing], 3u);
  r.bus.forget_missing_feedback();
  r.bus.open_cycle_if_due(3000);
  for (int j = 0; j < kDrives; ++j) r.feedback(j, 4);
  EXPECT_TRUE(r.bus.close_cycle_if_due(3100));
  EXPECT_EQ(r.record.missing_run, 0);
}

TEST(DriveBus, FeedbackOfTheWrongCycleOrCorruptIsCountedAndNotUsed) {
  Rig r;
  r.start();
  r.bus.open_cycle_if_due(0);  // cycle 1
  r.feedback(0, 1, 0x0027, 111);
  r.feedback(0, 1, 0x0027, 111);  // a repetition (CAN's double reception): same values
  EXPECT_EQ(r.counters[Counter::e2e_repeated], 1u);
  EXPECT_EQ(r.bus.drive(0).feedback.position_counts, 111);
  r.feedback(1, 7, 0x0027, 999);  // a counter of no open cycle
  EXPECT_EQ(r.counters[Counter::e2e_wrong_sequence], 1u);
  hal::CanFrame bad = can::encode_feedback(can::BusProfile::fd, 3, 1, {0x0027, 5, 5}).frames[0];
  bad.data[5] ^= 0x01u;
  r.frame(bad);
  EXPECT_EQ(r.counters[Counter::e2e_crc_error], 1u);
  hal::CanFrame short_frame = can::encode_feedback(can::BusProfile::fd, 3, 1, {0x0027, 5, 5}).frames[0];
  short_frame.length = 8;
  r.frame(short_frame);
  EXPECT_EQ(r.counters[Counter::wrong_format], 1u);
  EXPECT_TRUE(r.bus.close_cycle_if_due(800));
  EXPECT_FALSE(r.record.complete);
  r.feedback(2, 1, 0x0027, 5);  // after its cycle closed
  EXPECT_EQ(r.counters[Counter::feedback_late], 1u);
  r.bus.open_cycle_if_due(1000);  // cycle 2
  r.feedback(1, 2);
  r.feedback(1, 1);  // older than a frame of this cycle already in
  EXPECT_EQ(r.counters[Counter::e2e_wrong_sequence], 2u);
}

TEST(DriveBus, APollTooLateForSeveralSyncsCountsThemAndNeverBursts) {
  Rig r;
  r.start();
  r.bus.open_cycle_if_due(0);
  r.can.sent.clear();
  r.bus.open_cycle_if_due(3500);  // SYNCs of 1000 and 2000 skipped, the one of 3000 sent late
  EXPECT_EQ(r.counters[Counter::overrun], 2u);
  ASSERT_EQ(r.can.sent.size(), 1u);
  r.bus.open_cycle_if_due(3999);
  EXPECT_EQ(r.can.sent.size(), 1u) << "re-aligned: the next SYNC at 4000";
  r.bus.open_cycle_if_due(4000);
  EXPECT_EQ(r.can.sent.size(), 2u);
}

TEST(DriveBus, StatuswordsGiveTheDriveStatesAndAFaultIsCountedOnce) {
  Rig r;
  r.start();
  for (int cycle = 1; cycle <= 2; ++cycle) {
    r.bus.open_cycle_if_due(static_cast<hal::Micros>(cycle - 1) * 1000);
    r.feedback(0, static_cast<std::uint8_t>(cycle), can::cia402::statusword_bits(PowerState::fault));
    r.feedback(1, static_cast<std::uint8_t>(cycle), can::cia402::statusword_bits(PowerState::switched_on));
    r.feedback(2, static_cast<std::uint8_t>(cycle), 0x0027);
    EXPECT_TRUE(r.bus.close_cycle_if_due(static_cast<hal::Micros>(cycle - 1) * 1000 + 10));
  }
  EXPECT_EQ(r.bus.drive(0).power, PowerState::fault);
  EXPECT_EQ(r.bus.drive(1).power, PowerState::switched_on);
  EXPECT_EQ(r.counters[Counter::drive_fault], 1u);
  EXPECT_EQ(r.bus.first_not_enabled(), 0);
  EXPECT_EQ(r.bus.enabled_mask(), 0b100);
}

TEST(DriveBus, EmergenciesAndHeartbeatsAreEventsForTheirDrive) {
  Rig r;
  r.start();
  can::Emergency e;
  e.error_code = can::emcy_code::kOverCurrent;
  DriveBus::Event ev = r.frame(can::encode_emcy(3, e));
  EXPECT_EQ(ev.kind, Kind::emergency);
  EXPECT_EQ(ev.drive, 2);
  EXPECT_EQ(ev.emcy_code, can::emcy_code::kOverCurrent);
  EXPECT_EQ(r.counters[Counter::emergency], 1u);
  EXPECT_EQ(describe_emergency(ev).view(), "app: EMCY from drive 3: 0x2310");
  e.error_code = can::emcy_code::kNoError;  // error reset: noted, no event
  EXPECT_EQ(r.frame(can::encode_emcy(3, e)).kind, Kind::consumed);
  EXPECT_EQ(r.bus.drive(2).last_emcy, 0);
  EXPECT_EQ(r.counters[Counter::emergency], 1u);
  EXPECT_EQ(r.frame(can::encode_heartbeat(9, can::NmtState::operational)).kind, Kind::consumed);  // node 9 of 3
  EXPECT_EQ(r.counters[Counter::unknown_frame], 1u);
  EXPECT_EQ(r.frame(can::encode_sync(3)).kind, Kind::foreign_frame);  // only the app sends SYNC
  EXPECT_EQ(r.counters[Counter::foreign_frame], 1u);
}

// A second sender of a drive's feedback: two different copies for one cycle make the
// cycle incomplete (neither reaches the engine) and come back as an event; the same
// values twice are a repetition. Late, after the cycle closed, it is an event too.
TEST(DriveBus, TwoDifferentCopiesOfOneDrivesFeedbackAreADuplicateSender) {
  Rig r;
  r.start();
  r.bus.open_cycle_if_due(0);  // cycle 1
  for (int j = 0; j < kDrives; ++j) r.feedback(j, 1, 0x0027, 100 + j);
  const hal::CanFrame foreign = can::encode_feedback(can::BusProfile::fd, 2, 1, {0x0027, 5555, 0}).frames[0];
  const DriveBus::Event ev = r.frame(foreign);
  EXPECT_EQ(ev.kind, Kind::duplicate_feedback);
  EXPECT_EQ(ev.drive, 1);
  EXPECT_EQ(r.counters[Counter::duplicate_feedback], 1u);
  EXPECT_TRUE(r.bus.close_cycle_if_due(800));  // at the deadline, not before
  EXPECT_FALSE(r.record.complete);
  EXPECT_EQ(app::fault_of(ev, app::AppState::running, true), app::FaultCause::duplicate_feedback);
  // Next cycle: complete again; a contradicting copy after it closed is still caught.
  r.bus.open_cycle_if_due(1000);
  for (int j = 0; j < kDrives; ++j) r.feedback(j, 2, 0x0027, 200 + j);
  EXPECT_TRUE(r.bus.close_cycle_if_due(1100));
  EXPECT_TRUE(r.record.complete);
  EXPECT_EQ(r.frame(can::encode_feedback(can::BusProfile::fd, 3, 2, {0x0027, 1, 0}).frames[0]).kind,
            Kind::duplicate_feedback);
}

// Every identifier of the message table that only the app sends, and none of the drives'.
TEST(DriveBus, FramesOnTheAppsOwnIdentifiersAreForeign) {
  Rig r;
  r.start();
  const std::vector<hal::CanFrame> foreign = {
      can::encode_nmt(can::NmtCommand::start, 0), can::encode_sync(7),
      can::encode_sdo_upload(2, {0x1000, 0}), can::classic_frame(can::id::rpdo1(3), 6),
      can::encode_host_ack(can::BusProfile::fd, 1, {1, can::HostCommandKind::enable, 0}, can::HostResult::accepted),
      can::encode_host_status(can::BusProfile::fd, 1, {})};
  for (const hal::CanFrame& f : foreign) EXPECT_EQ(r.frame(f).kind, Kind::foreign_frame) << std::hex << f.id;
  EXPECT_EQ(r.counters[Counter::foreign_frame], foreign.size());
  EXPECT_NE(r.frame(can::encode_sdo_upload(kDrives + 1, {0x1000, 0})).kind, Kind::foreign_frame) << "no such drive";
  EXPECT_EQ(r.frame(can::encode_heartbeat(2, can::NmtState::operational)).kind, Kind::heartbeat);
  EXPECT_EQ(app::fault_of({Kind::foreign_frame}, app::AppState::resetting_nodes, false), app::FaultCause::foreign_sender);
}

TEST(DriveBus, ASilentDriveIsFoundAfterTheConsumerTime) {
  Rig r;
  r.start();  // heartbeats timed from t = 0
  r.frame(can::encode_heartbeat(1, can::NmtState::operational), 250'000);
  r.frame(can::encode_heartbeat(3, can::NmtState::operational), 250'000);
  EXPECT_EQ(r.bus.check_heartbeats(300'000, 300'000), -1);
  EXPECT_EQ(r.bus.check_heartbeats(300'001, 300'000), 1);
  EXPECT_EQ(r.counters[Counter::heartbeat_lost], 1u);
}

TEST(DriveBus, CommandsGoOutInOneFdFrameOrOneClassicFramePerDrive) {
  for (const can::BusProfile p : {can::BusProfile::fd, can::BusProfile::classic}) {
    Rig r;
    r.start(p);
    r.bus.open_cycle_if_due(0);
    r.can.sent.clear();
    r.bus.step_towards_enabled();  // from not ready: disable voltage (wait)
    r.record.torque_permille = {11, -22, 33};
    r.bus.command_operation_enabled();
    r.bus.send_commands();
    ASSERT_EQ(r.can.sent.size(), p == can::BusProfile::fd ? 1u : 3u);
    for (int j = 0; j < kDrives; ++j) {
      const hal::CanFrame& f = r.can.sent[p == can::BusProfile::fd ? 0 : static_cast<std::size_t>(j)];
      can::DriveCommand c;
      std::uint8_t counter = 0;
      ASSERT_EQ(can::decode_command(f, p, static_cast<can::NodeId>(j + 1), kDrives, c, counter), can::PdoDecode::ok);
      EXPECT_EQ(counter, 1);
      EXPECT_EQ(c.controlword, can::cia402::control::kEnableOperation);
      EXPECT_EQ(c.torque_permille, r.record.torque_permille[static_cast<std::size_t>(j)]);
      EXPECT_EQ(r.record.controlword[static_cast<std::size_t>(j)], can::cia402::control::kEnableOperation);
    }
    r.bus.command_quiet(true);
    EXPECT_EQ(r.record.torque_permille[1], 0);
    EXPECT_EQ(r.bus.drive(1).controlword, can::cia402::control::kQuickStop);
  }
}

TEST(DriveBus, NothingIsSentWhileBusOffAndARefusedFrameIsCounted) {
  Rig r;
  r.can.state = hal::ErrorState::bus_off;
  EXPECT_EQ(r.port.watch(), BusPort::Change::entered_bus_off);
  r.bus.reset(kDrives, can::BusProfile::fd, 1000, 800);
  EXPECT_TRUE(r.can.sent.empty());
  r.can.state = hal::ErrorState::error_passive;
  EXPECT_EQ(r.port.watch(), BusPort::Change::left_bus_off);
  EXPECT_TRUE(r.port.error_passive());
  r.can.refuse_sends = true;
  r.bus.reset(kDrives, can::BusProfile::fd, 1000, 800);
  EXPECT_EQ(r.counters[Counter::tx_failed], 1u);
  EXPECT_EQ(r.counters[Counter::bus_off], 1u);
  EXPECT_EQ(r.counters[Counter::error_passive], 1u);
}

TEST(DriveFaults, WhatADrivesFrameMeansInEachState) {
  DriveBus::Event boot{Kind::heartbeat, 0, can::NmtState::boot_up, 0};
  EXPECT_EQ(fault_of(boot, AppState::resetting_nodes, false), FaultCause::none);
  EXPECT_EQ(fault_of(boot, AppState::running, true), FaultCause::drive_fault) << "rebooted under the app";
  EXPECT_EQ(fault_of(boot, AppState::fault, true), FaultCause::none);
  DriveBus::Event stopped{Kind::heartbeat, 0, can::NmtState::pre_operational, 0};
  EXPECT_EQ(fault_of(stopped, AppState::running, true), FaultCause::drive_fault);
  EXPECT_EQ(fault_of(stopped, AppState::disabled, true), FaultCause::drive_fault);
  EXPECT_EQ(fault_of(stopped, AppState::enabling_drives, true), FaultCause::none) << "a heartbeat from before NMT start";
  DriveBus::Event emcy{Kind::emergency, 2, can::NmtState::operational, 0x2310};
  EXPECT_EQ(fault_of(emcy, AppState::running, true), FaultCause::emergency);
  EXPECT_EQ(fault_of(emcy, AppState::enabling_drives, true), FaultCause::emergency);
  EXPECT_EQ(fault_of(emcy, AppState::disabled, true), FaultCause::none);
}

}  // namespace
}  // namespace pvg::app
