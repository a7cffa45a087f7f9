// Trial boot, confirm and fallback (test and confirm): an update installed while the app
// runs boots as a trial; whatever makes the app refuse it or fail with it before the
// confirm ends on the old image running, with no manual step, and it stays there across
// restarts. A good update is confirmed after trial_confirm_cycles healthy cycles and
// survives a restart. The app on the host target, on its A/B slots in a simulated NOR
// flash, against seven simulated CiA 402 drives in lockstep.
#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <string>

#include "app_rig.hpp"
#include "pvg/app/image_boot.hpp"
#include "pvg/app/image_rules.hpp"
#include "pvg/host/image_writer.hpp"
#include "pvg/target_host/simulated_nor_flash.hpp"
#include "data_dir.hpp"

namespace pvg::test {
namespace {

constexpr hal::FlashGeometry kGeometry{.sector_size_bytes = 4096, .sector_count = 32, .program_unit_bytes = 8};
constexpr std::uint32_t kConfirmCycles = 200;  // 0.2 s at 1 kHz: enough to see it, cheap to run

struct ImageSpec {
  std::uint32_t sequence = 10;
  GuideMode mode = GuideMode::hard;
  std::uint32_t tick_rate_hz = 1000;
  std::vector<DriveSpec> drives;
  std::string tip_link = "panda_tcp";
};

// Packed by the writer `pvg pack` uses, without the board check: these images are made to
// be refused by the app itself.
std::vector<std::uint8_t> packed(const ImageSpec& s) {
  host::GuideSet set;
  EXPECT_EQ(host::read_guide_set(pvg::test::data_path("guides/two_guides.json"), set), "");
  host::PackOptions o;
  o.sequence = s.sequence;
  o.created_unix_s = 1'700'000'000;
  o.params.default_mode = s.mode;
  o.params.tick_rate_hz = s.tick_rate_hz;
  o.drives = s.drives;
  o.board_check = false;
  host::RobotSource robot{pvg::test::data_path("robots/panda_like.urdf")};
  robot.tip_link = s.tip_link;
  std::vector<std::uint8_t> img;
  EXPECT_EQ(host::build_image(set, robot, o, img), "");
  return img;
}

// The board: the app boots from the flash slots (the board's path), standard profile.
struct Board {
  app::ImageBoot<float> boot;
  host::AppRig<float> rig;
  app::ControllerApp<float>& app = rig.app();

  explicit Board(hal::Flash& flash)
      : boot(flash, image::split_in_halves(kGeometry)), rig(test_inputs().robot, ready_pose(), boot, config(), options()) {}
  static app::ControllerApp<float>::Config config() {
    auto c = host::app_config<float>(test_inputs().robot, can::BusProfile::fd, {1'000'000, 5'000'000},
                                     can::CyclicProfile::standard);
    c.trial_confirm_cycles = kConfirmCycles;
    return c;
  }
  static host::AppRig<float>::Options options() {
    host::AppRig<float>::Options o;
    o.drives.plant_step_s = 1e-4;
    o.drives.rated_torque_mnm = host::rated_torques_mnm(test_inputs().robot);
    return o;
  }
  std::uint32_t sequence() const { return boot.running().header.sequence; }
};

// The old image (sequence 10, hard) on a factory-fresh board, running; then `update`
// installed through the running app's own slots, as an upload would.
void install_update_over_running(hal::Flash& flash, const std::vector<std::uint8_t>& update) {
  {
    image::ImageSlots<> factory(flash, image::split_in_halves(kGeometry));
    image::ImageModel<> scratch;
    (void)factory.boot(scratch);
    ASSERT_TRUE(factory.install(packed({})).ok());  // nothing runs: committed permanent
  }
  Board board(flash);
  ASSERT_TRUE(board.rig.run_to_running()) << app::to_string(board.app.fault_cause());
  ASSERT_FALSE(board.app.on_trial());
  const image::UpdateResult r = board.boot.slots().install(update);
  ASSERT_TRUE(r.ok()) << image::to_string(r.status);
  EXPECT_EQ(r.slot, 1);
}

struct RefusalCase {
  const char* name;
  ImageSpec update;
  app::FaultCause cause;
  app::ConfigCheck check = app::ConfigCheck::ok;  // for config_rejected
  // Something that happens to the trial once it runs (a fault before the confirm).
  std::function<void(Board&)> during_trial;
};

DriveSpec encoder(std::uint32_t counts, std::uint16_t num, std::uint16_t den) {
  DriveSpec d;
  d.counts_per_rev = counts;
  d.gear_num = num;
  d.gear_den = den;
  return d;
}

// The update: sequence 11, soft mode (the old one: 10, hard).
ImageSpec newer() {
  ImageSpec s;
  s.sequence = 11;
  s.mode = GuideMode::soft;
  return s;
}

std::vector<RefusalCase> refusal_cases() {
  std::vector<RefusalCase> cases;
  const auto update = [](auto&& tweak) {
    ImageSpec s = newer();
    tweak(s);
    return s;
  };
  // Every way check_app_config can refuse an image's content on this board.
  cases.push_back({"tick_rate_2000_bus_load", update([](ImageSpec& s) { s.tick_rate_hz = 2000; }),
                   app::FaultCause::config_rejected, app::ConfigCheck::bus_load, {}});
  cases.push_back({"tick_rate_3000_period", update([](ImageSpec& s) { s.tick_rate_hz = 3000; }),
                   app::FaultCause::config_rejected, app::ConfigCheck::tick_rate, {}});
  cases.push_back({"tick_rate_100_fault_timing", update([](ImageSpec& s) { s.tick_rate_hz = 100; }),
                   app::FaultCause::config_rejected, app::ConfigCheck::fault_timing, {}});
  cases.push_back({"six_joints_on_seven_drives", update([](ImageSpec& s) { s.tip_link = "panda_link6"; }),
                   app::FaultCause::config_rejected, app::ConfigCheck::drive_count, {}});
  cases.push_back({"encoder_not_whole_counts", update([](ImageSpec& s) { s.drives.assign(7, encoder(1000, 3, 7)); }),
                   app::FaultCause::config_rejected, app::ConfigCheck::encoder, {}});
  cases.push_back({"e2e_on_one_drive_of_a_shared_frame", update([](ImageSpec& s) {
                     s.drives.assign(7, DriveSpec{});
                     s.drives[0].flags = drive_flag::kE2e;
                   }),
                   app::FaultCause::config_rejected, app::ConfigCheck::e2e_mixed, {}});
  // Refused after boot, before the confirm: the drive set-up, and a drive fault while running.
  cases.push_back({"wrong_drive_identity", update([](ImageSpec& s) {
                     s.drives.assign(7, DriveSpec{host::SimDriveConfig::kExampleVendorId, 0x777, drive_flag::kCheckIdentity});
                   }),
                   app::FaultCause::sdo_failed, app::ConfigCheck::ok, {}});
  cases.push_back({"drive_fault_while_on_trial", update([](ImageSpec&) {}), app::FaultCause::emergency,
                   app::ConfigCheck::ok, [](Board& b) {
                     ASSERT_TRUE(b.rig.run_to_running());
                     ASSERT_TRUE(b.app.on_trial());
                     b.rig.run_cycles(kConfirmCycles / 2);
                     b.rig.drives().drive(3).inject_fault(0x2310);  // over-current
                   }});
  return cases;
}

void PrintTo(const RefusalCase& c, std::ostream* os) { *os << c.name; }

class TrialRefusal : public ::testing::TestWithParam<RefusalCase> {};

TEST_P(TrialRefusal, EndsOnTheOldImageRunning) {
  const RefusalCase& c = GetParam();
  target_host::SimulatedNorFlash flash(kGeometry);
  ASSERT_NO_FATAL_FAILURE(install_update_over_running(flash, packed(c.update)));
  {
    Board board(flash);  // the restart after the update
    if (c.during_trial) c.during_trial(board);
    ASSERT_TRUE(board.rig.run_until([&] { return board.app.trial_reverts() > 0; }, 1'000'000))
        << "the trial was not reverted; state " << app::to_string(board.app.state()) << ", fault "
        << app::to_string(board.app.fault_cause());
    EXPECT_EQ(board.app.reverted_fault(), c.cause) << app::to_string(board.app.reverted_fault());
    EXPECT_EQ(board.app.config_check(), c.check) << "the trial's check, as the app made it";
    EXPECT_TRUE(board.rig.log().contains("trial image refused"));
    // No manual step: the old image comes up on its own and runs. After a fault of the
    // moving arm it comes up disabled, and the host's enable starts it, as without a trial.
    if (app::arm_fault(c.cause)) {
      ASSERT_TRUE(board.rig.run_until([&] { return board.app.state() == app::AppState::disabled; }, 1'000'000))
          << app::to_string(board.app.state());
      EXPECT_EQ(board.sequence(), 10u);
      board.rig.run_cycles(50);
      EXPECT_EQ(board.app.state(), app::AppState::disabled) << "not enabled without the host";
      ASSERT_EQ(board.rig.send_host(can::HostCommandKind::enable, 0), hal::SendResult::ok);
    }
    ASSERT_TRUE(board.rig.run_to_running(1'000'000)) << app::to_string(board.app.fault_cause());
    EXPECT_EQ(board.sequence(), 10u);
    EXPECT_EQ(board.boot.last_boot().slot, 0);
    EXPECT_EQ(board.app.mode(), GuideMode::hard);
    EXPECT_FALSE(board.app.on_trial());
    EXPECT_EQ(board.app.config_check(), app::ConfigCheck::ok);
    board.rig.run_cycles(100);
    EXPECT_EQ(board.app.state(), app::AppState::running);
  }
  // And it stays there: the next restart does not try the failed trial again.
  Board again(flash);
  ASSERT_TRUE(again.rig.run_to_running()) << app::to_string(again.app.fault_cause());
  EXPECT_EQ(again.sequence(), 10u);
  EXPECT_EQ(again.app.trial_reverts(), 0u);
  EXPECT_EQ(again.boot.last_boot().slots[1].state, image::SlotState::trial_failed);
}

INSTANTIATE_TEST_SUITE_P(EveryReason, TrialRefusal, ::testing::ValuesIn(refusal_cases()),
                         [](const ::testing::TestParamInfo<RefusalCase>& p) { return std::string(p.param.name); });

// The config_rejected cases above are exactly what the board rules refuse: the validator
// (app/image_rules.hpp, what pvg pack and pvg inspect run) names the same check.
TEST(TrialRefusal, TheBoardRulesRefuseTheSameImagesWithTheirReason) {
  for (const RefusalCase& c : refusal_cases()) {
    if (c.cause != app::FaultCause::config_rejected) continue;
    const std::vector<std::uint8_t> img = packed(c.update);
    auto model = std::make_unique<image::ImageModel<>>();
    ASSERT_TRUE(image::load_image<DefaultLimits>(img, *model).ok()) << c.name;
    const auto board = Board::config();
    const image::ImageError e = app::check_for_board(*model, board);
    EXPECT_EQ(e.reason, app::to_image_reason(c.check)) << c.name << ": " << image::name(e.reason);
    EXPECT_TRUE(image::is_board_reason(e.reason)) << c.name;
  }
}

// A power cut (or reset, or watchdog) while the trial runs, before the confirm: the next
// boot runs the old image.
TEST(TrialBoot, ARestartBeforeTheConfirmReverts) {
  target_host::SimulatedNorFlash flash(kGeometry);
  ASSERT_NO_FATAL_FAILURE(install_update_over_running(flash, packed(newer())));
  {
    Board board(flash);
    ASSERT_TRUE(board.rig.run_to_running());
    EXPECT_TRUE(board.app.on_trial());
    EXPECT_EQ(board.sequence(), 11u);
    board.rig.run_cycles(kConfirmCycles / 2);
    EXPECT_TRUE(board.app.on_trial());
  }  // power off
  Board again(flash);
  ASSERT_TRUE(again.rig.run_to_running());
  EXPECT_EQ(again.sequence(), 10u);
  EXPECT_EQ(again.boot.last_boot().slots[1].state, image::SlotState::trial_failed);
}

// A good update: confirmed after the healthy cycles, and it keeps running after a restart.
TEST(TrialBoot, AGoodUpdateIsConfirmedAndStays) {
  target_host::SimulatedNorFlash flash(kGeometry);
  ASSERT_NO_FATAL_FAILURE(install_update_over_running(flash, packed(newer())));
  {
    Board board(flash);
    ASSERT_TRUE(board.rig.run_to_running());
    EXPECT_TRUE(board.app.on_trial());
    EXPECT_EQ(board.boot.slots().begin_update(2000).status, image::UpdateStatus::trial_pending);
    board.rig.run_cycles(kConfirmCycles + 5);
    EXPECT_FALSE(board.app.on_trial());
    EXPECT_TRUE(board.rig.log().contains("trial image confirmed after 200 cycles"));
    EXPECT_EQ(board.app.state(), app::AppState::running);
  }
  Board again(flash);
  ASSERT_TRUE(again.rig.run_to_running());
  EXPECT_EQ(again.sequence(), 11u);
  EXPECT_FALSE(again.app.on_trial());
  EXPECT_EQ(again.app.mode(), GuideMode::soft);
  EXPECT_EQ(again.boot.last_boot().slots[1].trial, image::TrialState::permanent);
}

}  // namespace
}  // namespace pvg::test
