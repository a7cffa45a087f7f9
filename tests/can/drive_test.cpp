// The simulated CiA 402 drive, driven frame by frame by a test master on the bus:
// boot-up and heartbeat, SDO objects and aborts, the power state machine through the
// controlword, E2E checks on commands, lost-communication reactions, bus-off.
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "pvg/can/emcy.hpp"
#include "pvg/can/sync.hpp"
#include "pvg/host/drive_rig.hpp"

namespace pvg::host {
namespace {

using can::cia402::PowerState;
namespace obj = can::cia402::object;

JointPlant::Chain one_joint_chain() {
  JointPlant::Chain c;
  c.dof = 1;
  c.joints[0].axis = Vec3<double>::UnitZ();  // vertical axis: no gravity torque
  c.joints[0].link_mass_kg = 1.0;
  c.joints[0].link_com_m = Vec3<double>(0.2, 0, 0);
  c.tool_point_m = Vec3<double>(0.4, 0, 0);
  return c;
}

class DriveTest : public ::testing::Test {
 protected:
  target_host::SimBus bus{target_host::SimBusConfig{{1'000'000, 5'000'000}}};
  target_host::SimCanPort& master = bus.attach("master");
  DriveRig rig{bus, one_joint_chain(), JointPlant::Joints::Zero(), config()};
  std::uint64_t now_ns = 0;
  std::vector<hal::CanFrame> seen;
  std::uint8_t sync_counter = 0;

  static DriveRigConfig config() {
    DriveRigConfig c;
    c.rated_torque_mnm = {10'000};
    c.boot_delay_us = 1'000;
    return c;
  }
  SimDrive& drive() { return rig.drive(0); }

  void run_for_us(std::uint64_t us) {
    const std::uint64_t end = now_ns + us * 1000;
    while (now_ns < end) {
      now_ns += 10'000;
      bus.advance_to(now_ns);
      rig.advance_to(now_ns);
      hal::CanFrame f;
      while (master.receive(f)) seen.push_back(f);
    }
  }
  void send(const hal::CanFrame& f) { ASSERT_EQ(master.send(f), hal::SendResult::ok); }

  can::SdoMessage sdo(const hal::CanFrame& request) {
    seen.clear();
    send(request);
    run_for_us(1'000);
    for (const auto& f : seen) {
      can::SdoMessage m;
      if (f.id == can::id::sdo_response(1) && can::decode_sdo(f, true, m)) return m;
    }
    ADD_FAILURE() << "no SDO response";
    return {};
  }
  void boot_and_start() {
    run_for_us(2'000);
    ASSERT_EQ(sdo(can::encode_sdo_download(1, obj::kModesOfOperation, 10, 1)).kind, can::SdoKind::download_response);
    send(can::encode_nmt(can::NmtCommand::start, can::kAllNodes));
    run_for_us(500);
    ASSERT_EQ(drive().nmt_state(), can::NmtState::operational);
  }
  // One cycle: command for the current counter, then the next SYNC; returns the feedback.
  can::DriveFeedback cycle(std::uint16_t cw, std::int16_t torque_permille) {
    if (sync_counter != 0) {
      const can::DriveCommand cmd{cw, torque_permille};
      send(can::encode_fd_command(sync_counter, &cmd, 1));
      run_for_us(200);
    }
    sync_counter = can::next_sync_counter(sync_counter);
    seen.clear();
    send(can::encode_sync(sync_counter));
    run_for_us(800);
    for (const auto& f : seen) {
      can::FeedbackPiece p;
      if (can::decode_feedback(f, can::BusProfile::fd, 1, p) == can::PdoDecode::ok) {
        EXPECT_EQ(p.counter, sync_counter);
        return p.values;
      }
    }
    ADD_FAILURE() << "no feedback for SYNC " << int(sync_counter);
    return {};
  }
  PowerState state_of(const can::DriveFeedback& fb) {
    PowerState s = PowerState::not_ready_to_switch_on;
    EXPECT_TRUE(can::cia402::decode_state(fb.statusword, s));
    return s;
  }
  std::vector<std::uint16_t> emcy_codes() {
    std::vector<std::uint16_t> out;
    for (const auto& f : seen) {
      can::NodeId n;
      can::Emergency e;
      if (can::decode_emcy(f, n, e)) out.push_back(e.error_code);
    }
    return out;
  }
};

TEST_F(DriveTest, BootsIntoPreOperationalAndProducesHeartbeatOnceConfigured) {
  run_for_us(900);
  EXPECT_TRUE(seen.empty());
  run_for_us(300);
  ASSERT_EQ(seen.size(), 1u);
  can::NodeId n;
  can::NmtState s;
  ASSERT_TRUE(can::decode_heartbeat(seen[0], n, s));
  EXPECT_EQ(s, can::NmtState::boot_up);
  EXPECT_EQ(drive().nmt_state(), can::NmtState::pre_operational);
  EXPECT_EQ(drive().state(), PowerState::switch_on_disabled);

  ASSERT_EQ(sdo(can::encode_sdo_download(1, obj::kProducerHeartbeat, 20, 2)).kind, can::SdoKind::download_response);
  seen.clear();
  run_for_us(100'000);
  int beats = 0;
  for (const auto& f : seen) {
    if (can::decode_heartbeat(f, n, s)) {
      ++beats;
      EXPECT_EQ(s, can::NmtState::pre_operational);
    }
  }
  EXPECT_EQ(beats, 5);  // every 20 ms
}

TEST_F(DriveTest, SdoObjectsAndAborts) {
  run_for_us(2'000);
  EXPECT_EQ(sdo(can::encode_sdo_download(1, obj::kModesOfOperation, 10, 1)).kind, can::SdoKind::download_response);
  EXPECT_EQ(drive().mode_of_operation(), 10);
  can::SdoMessage m = sdo(can::encode_sdo_download(1, obj::kModesOfOperation, 3, 1));  // profile velocity: unsupported
  EXPECT_EQ(m.kind, can::SdoKind::abort);
  EXPECT_EQ(m.value, can::sdo_abort::kValueRange);
  m = sdo(can::encode_sdo_upload(1, obj::kRatedTorque));
  EXPECT_EQ(m.kind, can::SdoKind::upload_response);
  EXPECT_EQ(m.value, 10'000u);
  m = sdo(can::encode_sdo_download(1, obj::kStatusword, 0, 2));
  EXPECT_EQ(m.value, can::sdo_abort::kReadOnly);
  m = sdo(can::encode_sdo_download(1, {0x2345, 0}, 0, 2));
  EXPECT_EQ(m.value, can::sdo_abort::kNoObject);
  m = sdo(can::encode_sdo_download(1, obj::kLostCommReaction, 2, 4));
  EXPECT_EQ(m.value, can::sdo_abort::kLengthMismatch);
  EXPECT_EQ(sdo(can::encode_sdo_download(1, obj::kLostCommReaction, 2, 2)).kind, can::SdoKind::download_response);
  EXPECT_EQ(drive().lost_comm_reaction(), can::cia402::LostCommReaction::disable_voltage);
  m = sdo(can::encode_sdo_upload(1, obj::kDeviceType));
  EXPECT_EQ(m.value, can::cia402::kDeviceTypeServo);
}

TEST_F(DriveTest, PowerStateMachineThroughControlword) {
  boot_and_start();
  EXPECT_EQ(state_of(cycle(0, 0)), PowerState::switch_on_disabled);
  EXPECT_EQ(state_of(cycle(can::cia402::control::kShutdown, 0)), PowerState::ready_to_switch_on);
  EXPECT_EQ(state_of(cycle(can::cia402::control::kSwitchOn, 0)), PowerState::switched_on);
  EXPECT_TRUE(rig.plant().brake(0));
  EXPECT_EQ(drive().torque_nm(), 0.0);
  EXPECT_EQ(state_of(cycle(can::cia402::control::kEnableOperation, 500)), PowerState::operation_enabled);
  EXPECT_FALSE(rig.plant().brake(0));
  EXPECT_DOUBLE_EQ(drive().torque_nm(), 5.0);  // 500 ‰ of 10 N m
  // Disable operation: back to switched on, torque off, brake on.
  EXPECT_EQ(state_of(cycle(can::cia402::control::kDisableOperation, 500)), PowerState::switched_on);
  EXPECT_EQ(drive().torque_nm(), 0.0);
  EXPECT_TRUE(rig.plant().brake(0));
  EXPECT_EQ(state_of(cycle(can::cia402::control::kEnableOperation, 0)), PowerState::operation_enabled);
  // Quick stop, then (braked) switch on disabled.
  EXPECT_EQ(state_of(cycle(can::cia402::control::kQuickStop, 0)), PowerState::quick_stop_active);
  EXPECT_EQ(state_of(cycle(can::cia402::control::kQuickStop, 0)), PowerState::switch_on_disabled);
}

TEST_F(DriveTest, FaultSendsEmcyAndNeedsAResetEdge) {
  boot_and_start();
  cycle(0, 0);
  cycle(can::cia402::control::kShutdown, 0);
  cycle(can::cia402::control::kEnableOperation, 0);
  ASSERT_EQ(state_of(cycle(can::cia402::control::kEnableOperation, 200)), PowerState::operation_enabled);
  seen.clear();
  drive().inject_fault(can::emcy_code::kOverCurrent);
  run_for_us(500);
  EXPECT_EQ(emcy_codes(), (std::vector<std::uint16_t>{can::emcy_code::kOverCurrent}));
  EXPECT_EQ(drive().torque_nm(), 0.0);
  EXPECT_EQ(state_of(cycle(can::cia402::control::kEnableOperation, 200)), PowerState::fault);
  EXPECT_EQ(state_of(cycle(can::cia402::control::kEnableOperation, 200)), PowerState::fault);  // no edge
  const auto fb = cycle(can::cia402::control::kFaultReset, 0);
  EXPECT_EQ(state_of(fb), PowerState::switch_on_disabled);
  EXPECT_EQ(emcy_codes(), (std::vector<std::uint16_t>{can::emcy_code::kNoError}));
}

TEST_F(DriveTest, CommandWithBadCrcOrOtherCycleIsNotApplied) {
  boot_and_start();
  cycle(0, 0);
  cycle(can::cia402::control::kShutdown, 0);
  cycle(can::cia402::control::kEnableOperation, 0);
  cycle(can::cia402::control::kEnableOperation, 100);
  ASSERT_DOUBLE_EQ(drive().torque_nm(), 1.0);
  // A corrupted command (torque byte flipped) for this cycle.
  can::DriveCommand cmd{can::cia402::control::kEnableOperation, 900};
  hal::CanFrame bad = can::encode_fd_command(sync_counter, &cmd, 1);
  bad.data[4] ^= 0x01;
  send(bad);
  run_for_us(200);
  sync_counter = can::next_sync_counter(sync_counter);
  send(can::encode_sync(sync_counter));
  run_for_us(800);
  EXPECT_EQ(drive().counters().bad_crc, 1u);
  EXPECT_DOUBLE_EQ(drive().torque_nm(), 1.0);  // held
  // A valid command stamped with another cycle's counter.
  send(can::encode_fd_command(can::previous_sync_counter(sync_counter), &cmd, 1));
  run_for_us(200);
  sync_counter = can::next_sync_counter(sync_counter);
  send(can::encode_sync(sync_counter));
  run_for_us(800);
  EXPECT_EQ(drive().counters().stale_counter, 1u);
  EXPECT_DOUBLE_EQ(drive().torque_nm(), 1.0);
  EXPECT_EQ(drive().counters().commands_held, 2u + 1u);  // plus the first SYNC, before any command
}

TEST_F(DriveTest, LostSyncTriggersTheConfiguredReaction) {
  run_for_us(2'000);
  ASSERT_EQ(sdo(can::encode_sdo_download(1, obj::kModesOfOperation, 10, 1)).kind, can::SdoKind::download_response);
  ASSERT_EQ(sdo(can::encode_sdo_download(1, obj::kCommCyclePeriod, 1000, 4)).kind, can::SdoKind::download_response);
  ASSERT_EQ(sdo(can::encode_sdo_download(1, obj::kLostCommReaction, 2, 2)).kind, can::SdoKind::download_response);
  send(can::encode_nmt(can::NmtCommand::start, 1));
  run_for_us(500);
  cycle(0, 0);
  cycle(can::cia402::control::kShutdown, 0);
  cycle(can::cia402::control::kEnableOperation, 0);
  cycle(can::cia402::control::kEnableOperation, 300);
  ASSERT_EQ(drive().state(), PowerState::operation_enabled);
  // The last cycle's command went out; now the master goes silent. The deadline is
  // 1.5 periods after the last SYNC; cycle() already waited 0.8 ms of it.
  const can::DriveCommand cmd{can::cia402::control::kEnableOperation, 300};
  send(can::encode_fd_command(sync_counter, &cmd, 1));
  seen.clear();
  run_for_us(600);
  EXPECT_EQ(drive().state(), PowerState::operation_enabled);
  run_for_us(200);
  EXPECT_EQ(drive().state(), PowerState::switch_on_disabled);  // 0x6007 = 2: disable voltage
  EXPECT_EQ(drive().torque_nm(), 0.0);
  EXPECT_TRUE(rig.plant().brake(0));
  run_for_us(300);  // the EMCY's transmission
  EXPECT_EQ(emcy_codes(), (std::vector<std::uint16_t>{can::emcy_code::kCommunication}));
  EXPECT_EQ(drive().counters().sync_timeouts, 1u);
}

TEST_F(DriveTest, MissingCommandsHitTheRpdoDeadline) {
  run_for_us(2'000);
  ASSERT_EQ(sdo(can::encode_sdo_download(1, obj::kModesOfOperation, 10, 1)).kind, can::SdoKind::download_response);
  ASSERT_EQ(sdo(can::encode_sdo_download(1, obj::kRpdoEventTimer, 3, 2)).kind, can::SdoKind::download_response);
  send(can::encode_nmt(can::NmtCommand::start, 1));
  run_for_us(500);
  cycle(0, 0);
  cycle(can::cia402::control::kShutdown, 0);
  cycle(can::cia402::control::kEnableOperation, 0);
  ASSERT_EQ(drive().state(), PowerState::operation_enabled);
  seen.clear();
  // SYNC keeps coming, commands stop: after 3 ms the drive faults (0x6007 default 1).
  for (int k = 0; k < 5; ++k) {
    sync_counter = can::next_sync_counter(sync_counter);
    send(can::encode_sync(sync_counter));
    run_for_us(1000);
  }
  EXPECT_EQ(drive().state(), PowerState::fault);
  EXPECT_EQ(drive().counters().rpdo_timeouts, 1u);
  EXPECT_EQ(emcy_codes(), (std::vector<std::uint16_t>{can::emcy_code::kRpdoTimeout}));
}

TEST_F(DriveTest, BusOffTurnsTorqueOffAtOnce) {
  boot_and_start();
  cycle(0, 0);
  cycle(can::cia402::control::kShutdown, 0);
  cycle(can::cia402::control::kEnableOperation, 0);
  cycle(can::cia402::control::kEnableOperation, 400);
  ASSERT_DOUBLE_EQ(drive().torque_nm(), 4.0);
  rig.port(0).force_bus_off();
  rig.advance_to(now_ns);  // the very next poll
  EXPECT_EQ(drive().torque_nm(), 0.0);
  EXPECT_TRUE(rig.plant().brake(0));
  EXPECT_EQ(drive().state(), PowerState::fault);
  seen.clear();
  run_for_us(3'000);  // recovery after 1408 bit times, then EMCY "recovered from bus-off"
  const auto codes = emcy_codes();
  ASSERT_FALSE(codes.empty());
  EXPECT_EQ(codes.back(), can::emcy_code::kBusOffRecovered);
}

// DriveRig does not poll a drive with no frame waiting and no timer due. The same master
// script against a drive polled every 10 µs must give the same frames at the same times:
// boot-up, SDO set-up (heartbeat, SYNC period, RPDO deadline), enabling and torque, an
// injected fault and its reset, the RPDO deadline, the SYNC deadline, a power cycle,
// heartbeats throughout.
TEST(DriveRig, SkippingIdlePollsChangesNoFrameAndNoTime) {
  struct Passed {
    std::uint64_t end_ns;
    hal::CanFrame frame;
  };
  DriveRigConfig rc;
  rc.rated_torque_mnm = {10'000};
  rc.boot_delay_us = 1'000;
  const auto run = [&](auto&& make_world) {
    target_host::SimBus bus{target_host::SimBusConfig{{1'000'000, 5'000'000}}};
    target_host::SimCanPort& master = bus.attach("master");
    std::vector<Passed> passed;
    bus.set_monitor([&](const target_host::BusTraceEntry& e) { passed.push_back({e.end_ns, e.frame}); });
    auto world = make_world(bus);  // {advance(t_ns), drive()}
    std::uint64_t now_ns = 0;
    const auto run_us = [&](std::uint64_t us) {
      for (const std::uint64_t end = now_ns + us * 1000; now_ns < end;) {
        now_ns += 10'000;
        bus.advance_to(now_ns);
        world.advance(now_ns);
        hal::CanFrame f;
        while (master.receive(f)) {
        }
      }
    };
    const auto send = [&](const hal::CanFrame& f) { EXPECT_EQ(master.send(f), hal::SendResult::ok); };
    std::uint8_t counter = 0;
    const auto cycle = [&](std::uint16_t cw, std::int16_t torque, bool command, bool sync) {
      if (command && counter != 0) {
        const can::DriveCommand cmd{cw, torque};
        send(can::encode_fd_command(counter, &cmd, 1));
      }
      run_us(200);
      if (sync) {
        counter = can::next_sync_counter(counter);
        send(can::encode_sync(counter));
      }
      run_us(800);
    };
    run_us(2'000);
    for (const hal::CanFrame& f : {can::encode_sdo_download(1, obj::kProducerHeartbeat, 3, 2),
                                   can::encode_sdo_download(1, obj::kCommCyclePeriod, 1000, 4),
                                   can::encode_sdo_download(1, obj::kRpdoEventTimer, 4, 2),
                                   can::encode_sdo_download(1, obj::kModesOfOperation, 10, 1)}) {
      send(f);
      run_us(700);
    }
    send(can::encode_nmt(can::NmtCommand::start, can::kAllNodes));
    run_us(500);
    cycle(0, 0, true, true);
    cycle(can::cia402::control::kShutdown, 0, true, true);
    for (int k = 0; k < 5; ++k) cycle(can::cia402::control::kEnableOperation, 200, true, true);
    world.drive().inject_fault(0x2310);  // over-current: fault reaction, then Fault
    run_us(330);
    for (int k = 0; k < 3; ++k) cycle(can::cia402::control::kFaultReset, 0, true, true);
    cycle(can::cia402::control::kShutdown, 0, true, true);
    for (int k = 0; k < 3; ++k) cycle(can::cia402::control::kEnableOperation, -150, true, true);
    for (int k = 0; k < 6; ++k) cycle(0, 0, false, true);   // commands stop: the RPDO deadline, Fault
    for (int k = 0; k < 3; ++k) cycle(can::cia402::control::kFaultReset, 0, k > 0, true);
    cycle(0, 0, true, true);
    cycle(can::cia402::control::kShutdown, 0, true, true);
    for (int k = 0; k < 3; ++k) cycle(can::cia402::control::kEnableOperation, 100, true, true);
    run_us(7'000);  // SYNC and commands stop: the SYNC deadline first, Fault; heartbeats go on
    world.drive().power_cycle(now_ns / 1000);
    run_us(5'000);                                           // boot-up again, heartbeat off
    return passed;
  };

  const std::vector<Passed> skipping = run([&](target_host::SimBus& bus) {
    struct World {
      std::unique_ptr<DriveRig> rig;
      void advance(std::uint64_t t) { rig->advance_to(t); }
      SimDrive& drive() { return rig->drive(0); }
    };
    return World{std::make_unique<DriveRig>(bus, one_joint_chain(), JointPlant::Joints::Zero(), rc)};
  });
  const std::vector<Passed> polling = run([&](target_host::SimBus& bus) {
    struct World {  // what DriveRig did before: the plant in fixed steps, then every drive polled
      std::unique_ptr<JointPlant> plant;
      std::unique_ptr<SimDrive> d;
      double plant_time_s = 0;
      void advance(std::uint64_t t) {
        const double t_s = static_cast<double>(t) * 1e-9;
        while (plant_time_s + 1e-4 <= t_s + 1e-12) {
          plant->step(1e-4);
          plant_time_s += 1e-4;
        }
        d->poll(t / 1000u);
      }
      SimDrive& drive() { return *d; }
    };
    const JointPlant::Chain chain = one_joint_chain();
    World w;
    w.plant = std::make_unique<JointPlant>(chain, JointPlant::joints_from_chain(chain, JointPlant::Joints::Zero()),
                                           JointPlant::Joints::Zero());
    SimDriveConfig dc;
    dc.node = 1;
    dc.drives_on_bus = 1;
    dc.boot_delay_us = rc.boot_delay_us;
    dc.rated_torque_mnm = rc.rated_torque_mnm[0];
    w.d = std::make_unique<SimDrive>(dc, bus.attach("drive1"), *w.plant, 0);
    return w;
  });

  ASSERT_GT(polling.size(), 60u);  // the script's frames and the drive's answers
  ASSERT_EQ(skipping.size(), polling.size());
  for (std::size_t i = 0; i < polling.size(); ++i) {
    const hal::CanFrame& a = skipping[i].frame;
    const hal::CanFrame& b = polling[i].frame;
    ASSERT_EQ(skipping[i].end_ns, polling[i].end_ns) << "frame " << i;
    ASSERT_EQ(a.id, b.id) << "frame " << i;
    ASSERT_EQ(a.length, b.length) << "frame " << i;
    for (int k = 0; k < a.length; ++k) ASSERT_EQ(a.data[static_cast<std::size_t>(k)], b.data[static_cast<std::size_t>(k)]);
  }
}

TEST(JointPlant, GravityCompensationHoldsStill) {
  JointPlant::Chain c;
  c.dof = 2;
  c.joints[0].axis = Vec3<double>::UnitY();
  c.joints[0].link_mass_kg = 3;
  c.joints[0].link_com_m = Vec3<double>(0.2, 0, 0);
  c.joints[1].origin_position = Vec3<double>(0.4, 0, 0);
  c.joints[1].axis = Vec3<double>::UnitY();
  c.joints[1].link_mass_kg = 1;
  c.joints[1].link_com_m = Vec3<double>(0.15, 0, 0);
  JointPlant::Joints q0 = JointPlant::Joints::Zero();
  q0(0) = 0.3;
  q0(1) = -0.5;
  JointPlant p(c, JointPlant::joints_from_chain(c, q0), q0);
  p.set_brake(0, false);
  p.set_brake(1, false);
  for (int k = 0; k < 2'000; ++k) {
    const auto g = p.gravity();
    p.set_torque(0, g(0));
    p.set_torque(1, g(1));
    p.step(1e-4);
  }
  EXPECT_NEAR(p.q()(0), 0.3, 1e-9);
  EXPECT_NEAR(p.q()(1), -0.5, 1e-9);
  // Without compensation it falls.
  p.set_torque(0, 0);
  p.set_torque(1, 0);
  for (int k = 0; k < 1000; ++k) p.step(1e-4);
  EXPECT_GT(std::abs(p.q()(0) - 0.3), 0.01);
}

}  // namespace
}  // namespace pvg::host
