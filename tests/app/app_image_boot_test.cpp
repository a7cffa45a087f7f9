// Boot from flash: the app takes its model from the newest valid committed image in the
// A/B slots of a simulated NOR flash (packed from the bundled guides and URDF by the
// same writer `pvg pack` uses), then brings up the drives on it.
#include <gtest/gtest.h>

#include "app_rig.hpp"
#include "pvg/app/image_boot.hpp"
#include "pvg/host/image_writer.hpp"
#include "pvg/target_host/simulated_nor_flash.hpp"
#include "data_dir.hpp"

namespace pvg::test {
namespace {

constexpr hal::FlashGeometry kGeometry{.sector_size_bytes = 4096, .sector_count = 32, .program_unit_bytes = 8};

std::vector<std::uint8_t> packed_image(std::uint32_t sequence, GuideMode mode, std::vector<DriveSpec> drives = {},
                                       std::uint8_t loss_window_cycles = 0, std::uint8_t loss_window_missing = 0) {
  host::GuideSet set;
  EXPECT_EQ(host::read_guide_set(pvg::test::data_path("guides/two_guides.json"), set), "");
  host::PackOptions o;
  o.sequence = sequence;
  o.created_unix_s = 1'700'000'000;
  o.params.default_mode = mode;
  o.params.loss_window_cycles = loss_window_cycles;
  o.params.loss_window_missing = loss_window_missing;
  o.drives = std::move(drives);
  std::vector<std::uint8_t> img;
  EXPECT_EQ(host::build_image(set, host::RobotSource{pvg::test::data_path("robots/panda_like.urdf")}, o, img), "");
  return img;
}

// The board's boot path: the app's engine from the newest valid image in the flash
// slots, on the host's lockstep rig.
struct FlashBootedApp {
  app::ImageBoot<float> boot;
  host::AppRig<float> rig_;
  app::ControllerApp<float>& app = rig_.app();
  host::DriveRig& drives = rig_.drives();
  target_host::MemoryLog& log = rig_.log();

  explicit FlashBootedApp(hal::Flash& flash, can::CyclicProfile cyclic = can::CyclicProfile::pvg_e2e)
      : boot(flash, image::split_in_halves(kGeometry)),
        rig_(test_inputs().robot, ready_pose(), boot,
             host::app_config<float>(test_inputs().robot, can::BusProfile::fd, {1'000'000, 5'000'000}, cyclic), options()) {}
  static host::AppRig<float>::Options options() {
    host::AppRig<float>::Options o;
    o.drives.plant_step_s = 1e-4;
    o.drives.rated_torque_mnm = host::rated_torques_mnm(test_inputs().robot);
    return o;
  }
  void run_us(std::uint64_t us) { rig_.run_us(us); }
};

TEST(AppImageBoot, RunsOnTheNewestValidImageInTheSlots) {
  target_host::SimulatedNorFlash flash(kGeometry);
  {
    image::ImageSlots<> installer(flash, image::split_in_halves(kGeometry));
    image::ImageModel<> scratch;
    (void)installer.boot(scratch);  // empty flash: nothing runs yet
    ASSERT_TRUE(installer.install(packed_image(10, GuideMode::hard)).ok());
    (void)installer.boot(scratch);
    ASSERT_TRUE(installer.install(packed_image(11, GuideMode::soft)).ok());
  }
  FlashBootedApp rig(flash);
  rig.run_us(300'000);
  ASSERT_EQ(rig.app.state(), app::AppState::running) << app::to_string(rig.app.fault_cause());
  EXPECT_EQ(rig.boot.last_boot().slot, 1);  // the second install went to the other slot
  EXPECT_EQ(rig.boot.running().header.sequence, 11u);
  EXPECT_EQ(rig.app.mode(), GuideMode::soft);  // the newer image's default mode
  EXPECT_EQ(rig.app.engine().guide_count(), 2);
  EXPECT_EQ(rig.app.engine().chain().dof, 7);
  for (int j = 0; j < 7; ++j) EXPECT_EQ(rig.drives.drive(j).state(), can::cia402::PowerState::operation_enabled);
}

// The image's intermittent-loss window replaces the board's: with more than 3 missing in
// 40 cycles, four lost frames of one drive, each followed by good cycles, latch
// feedback_intermittent (the board's default, more than 20 in 210, would not).
TEST(AppImageBoot, TheImagesLossWindowIsTheOneInForce) {
  target_host::SimulatedNorFlash flash(kGeometry);
  {
    image::ImageSlots<> installer(flash, image::split_in_halves(kGeometry));
    image::ImageModel<> scratch;
    (void)installer.boot(scratch);
    ASSERT_TRUE(installer.install(packed_image(10, GuideMode::hard, {}, 40, 3)).ok());
  }
  FlashBootedApp rig(flash);
  rig.run_us(300'000);
  ASSERT_EQ(rig.app.state(), app::AppState::running) << app::to_string(rig.app.fault_cause());
  for (int k = 0; k < 4; ++k) {
    target_host::FaultRule r;
    r.kind = target_host::FaultClass::loss;
    r.match_id = can::id::tpdo1(5);
    r.not_before_ns = rig.rig_.now_ns();
    rig.rig_.bus().add_fault(r);
    rig.rig_.run_cycles(5);
  }
  EXPECT_EQ(rig.app.fault_cause(), app::FaultCause::feedback_intermittent);
  EXPECT_EQ(rig.app.counter(app::Counter::feedback_missing), 4u);
}

TEST(AppImageBoot, FallsBackToTheOlderImageWhenTheNewerIsDamaged) {
  target_host::SimulatedNorFlash flash(kGeometry);
  {
    image::ImageSlots<> installer(flash, image::split_in_halves(kGeometry));
    image::ImageModel<> scratch;
    (void)installer.boot(scratch);
    ASSERT_TRUE(installer.install(packed_image(10, GuideMode::hard)).ok());
    (void)installer.boot(scratch);
    ASSERT_TRUE(installer.install(packed_image(11, GuideMode::soft)).ok());
  }
  // Bit rot inside the newer image (slot 1 starts half-way through the flash).
  flash.flip_bits(kGeometry.sector_size_bytes * kGeometry.sector_count / 2 + 200, 0x10);
  FlashBootedApp rig(flash);
  rig.run_us(300'000);
  ASSERT_EQ(rig.app.state(), app::AppState::running);
  EXPECT_EQ(rig.boot.last_boot().slot, 0);
  EXPECT_EQ(rig.boot.last_boot().slots[1].state, image::SlotState::invalid_image);
  EXPECT_EQ(rig.app.mode(), GuideMode::hard);
}

TEST(AppImageBoot, NoValidImageLatchesBootFailedWithTheSlotStates) {
  target_host::SimulatedNorFlash flash(kGeometry);  // erased: both slots empty
  FlashBootedApp rig(flash);
  rig.run_us(10'000);
  EXPECT_EQ(rig.app.state(), app::AppState::fault);
  EXPECT_EQ(rig.app.fault_cause(), app::FaultCause::boot_failed);
  const std::uint16_t empty = static_cast<std::uint16_t>(image::SlotState::empty);
  EXPECT_EQ(rig.app.boot_result().code, 0x8000 | (empty << 4) | empty);
  EXPECT_TRUE(rig.log.contains("no valid committed image"));
  // Nothing was sent to the drives: no image, no torque.
  for (int j = 0; j < 7; ++j) EXPECT_EQ(rig.drives.drive(j).nmt_state(), can::NmtState::pre_operational);
}

void install(hal::Flash& flash, const std::vector<std::uint8_t>& img) {
  image::ImageSlots<> installer(flash, image::split_in_halves(kGeometry));
  image::ImageModel<> scratch;
  (void)installer.boot(scratch);
  ASSERT_TRUE(installer.install(img).ok());
}

// The image's drives (`pvg pack --drive-eds`): every drive checked against the identity
// the image names and run with the E2E header it asks for.
TEST(AppImageBoot, TheImagesDrivesAreCheckedAndRunAsItSays) {
  const DriveSpec example{host::SimDriveConfig::kExampleVendorId, host::SimDriveConfig::kExampleProductCode,
                          drive_flag::kCheckIdentity | drive_flag::kE2e};
  {
    target_host::SimulatedNorFlash flash(kGeometry);
    install(flash, packed_image(10, GuideMode::hard, std::vector<DriveSpec>(7, example)));
    FlashBootedApp rig(flash, can::CyclicProfile::standard);
    rig.run_us(300'000);
    ASSERT_EQ(rig.app.state(), app::AppState::running) << app::to_string(rig.app.fault_cause());
    for (int j = 0; j < 7; ++j) {
      EXPECT_TRUE(rig.app.config().joints[static_cast<std::size_t>(j)].check_identity);
      EXPECT_TRUE(rig.app.drive(j).e2e) << "drive " << j + 1 << " runs the E2E header the image asks for";
    }
  }
  {
    std::vector<DriveSpec> drives(7, example);
    drives[5].product_code = 0x777;  // joint 6 is said to be another drive
    target_host::SimulatedNorFlash flash(kGeometry);
    install(flash, packed_image(10, GuideMode::hard, drives));
    FlashBootedApp rig(flash, can::CyclicProfile::standard);
    rig.run_us(300'000);
    EXPECT_EQ(rig.app.fault_cause(), app::FaultCause::sdo_failed);
    EXPECT_TRUE(rig.log.contains("drive 6 setup failed at object 0x1018:2: wrong drive: read 0x00000102, configured 0x00000777"));
  }
}

}  // namespace
}  // namespace pvg::test
