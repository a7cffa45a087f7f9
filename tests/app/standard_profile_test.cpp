// The standard CiA 402 profile end to end: the app configures simulated drives over SDO
// (identity, PDO communication and mapping, mode, heartbeat), starts them and runs the
// closed loop on the standard PDOs; on every bus profile, with and without the E2E header.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "app_rig.hpp"
#include "bundled.hpp"
#include "pvg/can/sdo.hpp"
#include "pvg/eds/read.hpp"
#include "pvg/eds/sim_drive_spec.hpp"
#include "pvg/can/standard_pdo.hpp"

namespace pvg::test {
namespace {

using App = app::ControllerApp<float>;
using app::AppState;
using app::Counter;

struct Case {
  const char* name;
  can::BusProfile bus;
  bool e2e;
  bool shared;
};

RigOptions options_for(const Case& c) {
  RigOptions o;
  o.profile = c.bus;
  if (c.bus == can::BusProfile::classic) {
    // Seven drives' classic PDOs fit 250 Hz (200 Hz with E2E), not 1 kHz (pvg busload).
    o.rates = {1'000'000, 1'000'000};
    o.tick_rate_hz = c.e2e ? 200 : 250;
  }
  return o;
}

auto standard(const Case& c, const std::function<void(App::Config&)>& more = {}) {
  return [c, more](App::Config& cfg) {
    cfg.cyclic = can::CyclicProfile::standard;
    cfg.shared_command = c.shared;
    if (c.bus == can::BusProfile::classic) cfg.hold_cycles = 1;  // 4–5 ms cycles: the ramp deadline is 10 ms
    for (auto& j : cfg.joints) j.e2e = c.e2e;
    if (more) more(cfg);
  };
}

// "ID#DATA" as candump writes a classic frame.
std::string text(const hal::CanFrame& f) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%03X#", static_cast<unsigned>(f.id));
  std::string out = buf;
  for (int i = 0; i < f.length; ++i) {
    std::snprintf(buf, sizeof buf, "%02X", f.data[static_cast<std::size_t>(i)]);
    out += buf;
  }
  return out;
}

std::string log_text(target_host::MemoryLog& log) {
  std::string out;
  for (const auto& l : log.lines()) out += l + "\n";
  return out;
}

// Every frame the app sent until `done` or `timeout_us`.
std::vector<hal::CanFrame> sent_frames(AppRig<float>& rig, std::uint64_t timeout_us, const std::function<bool()>& done) {
  std::vector<hal::CanFrame> out;
  rig.app_tap().record(true);
  const std::uint64_t end_us = rig.now_us() + timeout_us;
  while (rig.now_us() < end_us && !done()) {
    rig.step();
    out.insert(out.end(), rig.app_tap().sent.begin(), rig.app_tap().sent.end());
  }
  rig.app_tap().record(false);
  return out;
}

class StandardProfile : public ::testing::TestWithParam<Case> {};

// 10 000 closed-loop ticks: every cycle complete, and no drive ever applies more than its
// joint's torque limit (the URDF effort).
TEST_P(StandardProfile, RunsTheClosedLoopWithinTheLimits) {
  const Case c = GetParam();
  AppRig<float> rig(options_for(c), standard(c));
  ASSERT_TRUE(rig.run_to_running()) << to_string(rig.app().state()) << "\n" << log_text(rig.log());
  const std::vector<double> limits = host::torque_limits_nm(test_inputs().robot);
  double worst_margin_nm = 1e9;
  int ticked = 0;
  rig.on_cycle([&](const App::CycleReport& r) {
    ticked += r.ticked ? 1 : 0;
    for (int j = 0; j < rig.drives().drives(); ++j) {
      const double tau = rig.drives().drive(j).torque_nm();
      worst_margin_nm = std::min(worst_margin_nm, limits[static_cast<std::size_t>(j)] - std::abs(tau));
    }
  });
  rig.send_host(can::HostCommandKind::set_mode, 2);  // hard: the guides pull
  rig.run_cycles(10'000);
  EXPECT_EQ(rig.app().state(), AppState::running) << log_text(rig.log());
  EXPECT_EQ(ticked, 10'000);
  EXPECT_EQ(rig.app().counter(Counter::feedback_missing), 0u);
  EXPECT_EQ(rig.app().counter(Counter::e2e_crc_error), 0u);
  EXPECT_EQ(rig.app().counter(Counter::wrong_format), 0u);
  EXPECT_GE(worst_margin_nm, -1e-9);
  for (int j = 0; j < rig.drives().drives(); ++j) {
    EXPECT_EQ(rig.drives().drive(j).counters().bad_crc + rig.drives().drive(j).counters().bad_format, 0u) << j;
    EXPECT_GT(rig.drives().drive(j).counters().commands_applied, 9'000u) << j;
  }
}

INSTANTIATE_TEST_SUITE_P(Profiles, StandardProfile,
                         ::testing::Values(Case{"fd_shared", can::BusProfile::fd, false, true},
                                           Case{"fd_shared_e2e", can::BusProfile::fd, true, true},
                                           Case{"classic", can::BusProfile::classic, false, false},
                                           Case{"classic_e2e", can::BusProfile::classic, true, false}),
                         [](const auto& p) { return std::string(p.param.name); });

// CiA 301 start-up of drive 1 on the default bus (fd, shared command, no E2E), every frame
// the app sends it, as written out in docs/can-protocol.md.
TEST(StandardProfileStartUp, FrameByFrame) {
  const Case c{"fd_shared", can::BusProfile::fd, false, true};
  AppRig<float> rig(options_for(c), standard(c));
  const std::vector<hal::CanFrame> sent = sent_frames(rig, 300'000, [&] { return rig.app().state() == AppState::running; });
  ASSERT_EQ(rig.app().state(), AppState::running) << log_text(rig.log());
  std::vector<std::string> node1, node2;
  for (const hal::CanFrame& f : sent) {
    if (f.id == can::id::kNmt && (f.data[1] == 0 || f.data[1] == 1)) node1.push_back(text(f));
    if (f.id == can::id::sdo_request(1)) node1.push_back(text(f));
    if (f.id == can::id::sdo_request(2)) node2.push_back(text(f));
  }
  const std::vector<std::string> expected = {
      "000#8200",              // NMT reset communication, all nodes
      "000#8001",              // NMT enter pre-operational, node 1
      "601#4000100000000000",  // read 0x1000 device type
      "601#4018100100000000",  // read 0x1018:01 vendor
      "601#4018100200000000",  // read 0x1018:02 product
      "601#4008100000000000",  // read 0x1008 device name (answered: segmented, 23 bytes)
      "601#6000000000000000",  //   segment request, toggle 0
      "601#7000000000000000",  //   toggle 1
      "601#6000000000000000",  //   toggle 0
      "601#7000000000000000",  //   toggle 1 (the last segment comes back)
      "601#4076600000000000",  // read 0x6076 rated torque
      "601#2300140100020080",  // 0x1400:01 = 0x80000200  RPDO1 off (shared COB-ID 0x200)
      "601#2F00140201000000",  // 0x1400:02 = 1           synchronous
      "601#2F00160000000000",  // 0x1600:00 = 0           mapping off
      "601#2300160110004060",  // 0x1600:01 = 0x60400010  controlword
      "601#2300160210007160",  // 0x1600:02 = 0x60710010  target torque
      "601#2F00160002000000",  // 0x1600:00 = 2           mapping on
      "601#2300140100020000",  // 0x1400:01 = 0x200       RPDO1 on
      "601#2300180181010080",  // 0x1800:01 = 0x80000181  TPDO1 off
      "601#2F00180201000000",  // 0x1800:02 = 1
      "601#2F001A0000000000",  // 0x1A00:00 = 0
      "601#23001A0110004160",  // 0x1A00:01 = 0x60410010  statusword
      "601#23001A0220006460",  // 0x1A00:02 = 0x60640020  position actual
      "601#23001A0320006C60",  // 0x1A00:03 = 0x606C0020  velocity actual
      "601#23001A0410007760",  // 0x1A00:04 = 0x60770010  torque actual
      "601#2F001A0004000000",  // 0x1A00:00 = 4
      "601#2300180181010000",  // 0x1800:01 = 0x181       TPDO1 on
      "601#2301180181020080",  // 0x1801:01 = 0x80000281  TPDO2 off (fd: unused)
      "601#2B0014050A000000",  // 0x1400:05 = 10 ms       command deadline
      "601#2F6060000A000000",  // 0x6060 = 10             cyclic synchronous torque
      "601#2B07600003000000",  // 0x6007 = 3              quick stop on lost communication
      "601#2B17100064000000",  // 0x1017 = 100 ms         heartbeat
      "601#2B726000E8030000",  // 0x6072 = 1000 ‰         max torque (87 N m of 87 N m rated)
      "601#4061600000000000",  // read 0x6061 mode display
      "000#0100",              // NMT start, all nodes
  };
  EXPECT_EQ(node1, expected);
  EXPECT_TRUE(rig.log().contains("app: drive 1 is 'pvg simulated CST drive', vendor 0x00000000, product 0x00000102, "
                                 "rated torque 87000 mN m")) << log_text(rig.log());
  // Node 2's command sits after one dummy slot of the shared RPDO.
  EXPECT_NE(std::find(node2.begin(), node2.end(), "602#2300160120000700"), node2.end());  // 0x1600:01 = 0x00070020
  EXPECT_NE(std::find(node2.begin(), node2.end(), "602#2300160210004060"), node2.end());  // 0x1600:02 = controlword
}

// A drive whose TPDO mapping is not writable (its EDS says ro): the set-up stops at that
// object, the log names node, object and abort code, and no torque is ever commanded.
TEST(StandardProfileStartUp, RefusedMappingWriteLatchesBeforeAnyTorque) {
  const Case c{"fd_shared", can::BusProfile::fd, false, true};
  RigOptions o = options_for(c);
  std::vector<host::DriveObject> objects = host::DriveObjects::builtin().objects();
  for (host::DriveObject& obj : objects) {
    if (obj.address.index == 0x1A00) obj.access = host::ObjectAccess::ro;
  }
  o.drive_objects = std::make_shared<const host::DriveObjects>(std::move(objects), "test: TPDO mapping read-only");
  AppRig<float> rig(o, standard(c));
  const std::vector<hal::CanFrame> sent = sent_frames(rig, 300'000, [] { return false; });
  EXPECT_EQ(rig.app().state(), AppState::fault);
  EXPECT_EQ(rig.app().fault_cause(), app::FaultCause::sdo_failed);
  EXPECT_TRUE(rig.log().contains("drive 1 setup failed at object 0x1A00:0: SDO abort 0x06010002 (object is read-only)")) << log_text(rig.log());
  for (const hal::CanFrame& f : sent) {
    EXPECT_NE(f.id, can::id::kCommandFd) << "a command frame was sent";
    EXPECT_FALSE(f.id == can::id::kNmt && f.data[0] == 0x01) << "NMT start was sent";
  }
  for (int j = 0; j < rig.drives().drives(); ++j) EXPECT_EQ(rig.drives().drive(j).torque_nm(), 0.0) << j;
}

// SI units: the drive is told its encoder resolution and gear (0x608F, 0x6091) after the
// PDOs and before the mode; with counts the app converts and writes neither.
TEST(StandardProfileStartUp, SiUnitsWriteTheFactorGroup) {
  App::Config cfg;
  cfg.cyclic = can::CyclicProfile::standard;
  cfg.joints[0].units = app::EncoderUnits::si;
  cfg.joints[0].counts_per_rev = 4096;
  cfg.joints[0].gear_num = 101;
  cfg.joints[0].gear_den = 2;
  app::DriveSetup setup;
  setup.start(1, app::setup_values(cfg, 0), 20'000);
  std::vector<std::string> writes;
  for (int k = 0; k < setup.step_count(); ++k) {
    const app::SetupStep& s = setup.step(k);
    char buf[40];
    std::snprintf(buf, sizeof buf, "%04X:%02X=%u", s.address.index, s.address.subindex, s.value);
    if (!s.upload && (s.address.index == 0x608F || s.address.index == 0x6091 || s.address.index == 0x6060)) writes.push_back(buf);
  }
  EXPECT_EQ(writes, (std::vector<std::string>{"608F:01=4096", "608F:02=1", "6091:01=101", "6091:02=2", "6060:00=10"}));
  EXPECT_EQ(app::joint_counts_per_rev(cfg.joints[0]), 4096) << "the drive reports counts per joint revolution";
  cfg.joints[0].units = app::EncoderUnits::counts;
  EXPECT_EQ(app::joint_counts_per_rev(cfg.joints[0]), 4096 * 101 / 2);
  cfg.joints[0].gear_den = 3;
  EXPECT_EQ(app::joint_counts_per_rev(cfg.joints[0]), 0) << "not a whole number of counts per joint revolution";
}

// SI units end to end: the drive is told 4096 increments per revolution and reports the
// joint in them; the app reads them as such (a drive that ignored 0x608F would report its
// own 2²⁰ counts and the angles would be 256 times too large).
TEST(StandardProfileStartUp, SiUnitsTheDriveReportsTheJointInTheConfiguredCounts) {
  const Case c{"fd_shared", can::BusProfile::fd, false, true};
  AppRig<float> rig(options_for(c), standard(c, [](App::Config& cfg) {
                      for (auto& j : cfg.joints) {
                        j.units = app::EncoderUnits::si;
                        j.counts_per_rev = 4096;
                        j.gear_num = 100;
                      }
                    }));
  ASSERT_TRUE(rig.run_to_running()) << log_text(rig.log());
  rig.run_cycles(100);
  const auto& plant = rig.drives().plant();
  for (int j = 0; j < 7; ++j) {
    EXPECT_NEAR(static_cast<double>(rig.app().last_cycle().q_rad(j)), plant.q()(j), 2 * 6.2832 / 4096) << j;
  }
}

// A drive with one TPDO only: switching TPDO2 off is answered "object does not exist",
// which the set-up takes as done.
TEST(StandardProfileStartUp, ADriveWithoutASecondTpdoIsConfigured) {
  const Case c{"fd_shared", can::BusProfile::fd, false, true};
  RigOptions o = options_for(c);
  std::vector<host::DriveObject> objects;
  const host::DriveObjects builtin = host::DriveObjects::builtin();
  for (const host::DriveObject& obj : builtin.objects()) {
    if (obj.address.index != 0x1801 && obj.address.index != 0x1A01) objects.push_back(obj);
  }
  o.drive_objects = std::make_shared<const host::DriveObjects>(std::move(objects), "test: one TPDO");
  AppRig<float> rig(o, standard(c));
  ASSERT_TRUE(rig.run_to_running()) << log_text(rig.log());
  EXPECT_EQ(rig.app().counter(app::Counter::sdo_abort), 7u) << "one 0x06020000 per drive, at 0x1801:01";
}

// A drive that is not the configured one: refused at 0x1018, naming both product codes.
TEST(StandardProfileStartUp, WrongDriveIsRefused) {
  const Case c{"fd_shared", can::BusProfile::fd, false, true};
  AppRig<float> rig(options_for(c), standard(c, [](App::Config& cfg) {
                      cfg.joints[3].check_identity = true;
                      cfg.joints[3].vendor_id = host::SimDriveConfig::kExampleVendorId;
                      cfg.joints[3].product_code = 0x999;
                    }));
  rig.run_us(200'000);
  EXPECT_EQ(rig.app().fault_cause(), app::FaultCause::sdo_failed);
  EXPECT_TRUE(rig.log().contains(
      "drive 4 setup failed at object 0x1018:2: wrong drive: read 0x00000102, configured 0x00000999"))
      << log_text(rig.log());
}

// Drives described by each bundled EDS: 0x1008 is read in segments and named in the log,
// frame by frame in both directions.
TEST(StandardProfileStartUp, DeviceNameIsReadInSegmentsFromEachBundledEds) {
  struct EdsCase {
    const char* file;
    Case c;
    std::vector<std::string> frames;  // node 1's SDO exchange for 0x1008
    const char* log;
  };
  const std::vector<EdsCase> cases = {
      {"drives/pvg_fd_drive.eds", {"fd_shared", can::BusProfile::fd, false, true},
       {"601#4008100000000000", "581#4108100010000000",    // upload 0x1008; answer: segmented, 16 bytes
        "601#6000000000000000", "581#0070766720464420",    // segment, toggle 0: "pvg FD "
        "601#7000000000000000", "581#1043535420647269",    // toggle 1: "CST dri"
        "601#6000000000000000", "581#0B76650000000000"},   // toggle 0, last, 5 bytes unused: "ve"
       "app: drive 1 is 'pvg FD CST drive', vendor 0x00000000, product 0x00000102, rated torque 87000 mN m"},
      {"drives/pvg_classic_drive.eds", {"classic", can::BusProfile::classic, false, false},
       {"601#4008100000000000", "581#4108100015000000",    // 21 bytes
        "601#6000000000000000", "581#0070766720636C61",    // "pvg cla"
        "601#7000000000000000", "581#1073736963204353",    // "ssic CS"
        "601#6000000000000000", "581#0154206472697665"},   // last, all 7 bytes used: "T drive"
       "app: drive 1 is 'pvg classic CST drive', vendor 0x00000000, product 0x00000101"},
  };
  for (const EdsCase& e : cases) {
    SCOPED_TRACE(e.file);
    const eds::EdsReadResult r = eds::read_eds_file(data_path(e.file));
    ASSERT_TRUE(r.errors.empty()) << eds::to_string(r.errors);
    RigOptions o = options_for(e.c);
    const eds::SimDriveSpec spec = eds::sim_drive_spec(r.description, 1);
    o.drive_objects = spec.objects;
    o.drive_product_code = spec.product_code;
    AppRig<float> rig(o, standard(e.c));
    // SDO is strictly request / answer: the k-th answer belongs to the k-th request.
    std::vector<std::string> sent, received, exchange;
    rig.app_tap().record(true);
    const std::uint64_t end_us = rig.now_us() + 400'000;
    while (rig.now_us() < end_us && rig.app().state() != AppState::running) {
      rig.step();
      for (const hal::CanFrame& f : rig.app_tap().sent) {
        if (f.id == can::id::sdo_request(1)) sent.push_back(text(f));
      }
      for (const hal::CanFrame& f : rig.app_tap().received) {
        if (f.id == can::id::sdo_response(1)) received.push_back(text(f));
      }
    }
    rig.app_tap().record(false);
    ASSERT_EQ(rig.app().state(), AppState::running) << log_text(rig.log());
    ASSERT_EQ(sent.size(), received.size());
    const auto first = std::find(sent.begin(), sent.end(), "601#4008100000000000");
    ASSERT_NE(first, sent.end()) << ::testing::PrintToString(sent) << log_text(rig.log());
    for (auto k = static_cast<std::size_t>(first - sent.begin()); k < sent.size() && exchange.size() < e.frames.size(); ++k) {
      exchange.push_back(sent[k]);
      exchange.push_back(received[k]);
    }
    EXPECT_EQ(exchange, e.frames);
    EXPECT_TRUE(rig.log().contains(e.log)) << log_text(rig.log());
  }
}

// 0x1008 is optional (CiA 301): a drive without it is configured all the same; a name
// longer than the app keeps is aborted by the app (out of memory) and left out; a name the
// drive refuses to give (write-only here) fails the set-up, naming the object and code.
TEST(StandardProfileStartUp, DeviceNameMissingTooLongOrRefused) {
  const Case c{"fd_shared", can::BusProfile::fd, false, true};
  const auto with_name = [](std::optional<host::DriveObject> name) {
    std::vector<host::DriveObject> objects;
    const host::DriveObjects builtin = host::DriveObjects::builtin();
    for (const host::DriveObject& obj : builtin.objects()) {
      if (obj.address.index != 0x1008) objects.push_back(obj);
    }
    if (name) objects.push_back(*name);
    return std::make_shared<const host::DriveObjects>(std::move(objects), "test");
  };
  {
    RigOptions o = options_for(c);
    o.drive_objects = with_name(std::nullopt);
    AppRig<float> rig(o, standard(c));
    ASSERT_TRUE(rig.run_to_running()) << log_text(rig.log());
    EXPECT_TRUE(rig.log().contains("app: drive 7 is '', vendor")) << log_text(rig.log());
  }
  {
    RigOptions o = options_for(c);
    o.drive_objects = with_name(host::DriveObject{{0x1008, 0}, 0, host::ObjectAccess::constant, false, std::string(41, 'x')});
    AppRig<float> rig(o, standard(c));
    std::vector<std::string> sent;
    for (const hal::CanFrame& f : sent_frames(rig, 300'000, [&] { return rig.app().state() == AppState::running; })) {
      sent.push_back(text(f));
    }
    ASSERT_EQ(rig.app().state(), AppState::running) << log_text(rig.log());
    EXPECT_TRUE(rig.log().contains("app: drive 1 is '', vendor")) << log_text(rig.log());
    EXPECT_NE(std::find(sent.begin(), sent.end(), "601#8008100005000405"), sent.end()) << "the app's abort 0x05040005" << ::testing::PrintToString(sent) << log_text(rig.log());
  }
  {
    RigOptions o = options_for(c);
    o.drive_objects = with_name(host::DriveObject{{0x1008, 0}, 0, host::ObjectAccess::wo, false, "name"});
    AppRig<float> rig(o, standard(c));
    rig.run_us(200'000);
    EXPECT_EQ(rig.app().fault_cause(), app::FaultCause::sdo_failed);
    EXPECT_TRUE(rig.log().contains("drive 1 setup failed at object 0x1008:0: SDO abort 0x06010001")) << log_text(rig.log());
  }
}

}  // namespace
}  // namespace pvg::test
