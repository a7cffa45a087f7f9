// The board's rules on an image (app/image_rules.hpp): each way the app's boot check can
// refuse what an image says, on a board, gives its own board_* reason; the verdict is
// check_app_config's on the board configuration the app itself would run.
#include <gtest/gtest.h>

#include <functional>
#include <set>
#include <string>

#include "pvg/app/image_rules.hpp"

namespace pvg::test {
namespace {

using Board = app::AppConfig<float, config::kMaxDof>;

// The bundled arm as an image describes it: 7 joints with efforts, 2 guides, 1 kHz.
app::ImageFacts arm() {
  app::ImageFacts f;
  f.dof = 7;
  f.tick_rate_hz = 1000;
  f.guides = 2;
  f.joint_limits.dof = 7;
  for (auto& l : f.joint_limits.joints) l = {-2.8f, 2.8f, 2.0f, 12.0f};
  return f;
}

struct Case {
  const char* name;
  std::function<void(Board&, app::ImageFacts&)> make;
  app::ConfigCheck check;
  image::Reason reason;
};

std::vector<Case> cases() {
  using C = app::ConfigCheck;
  using R = image::Reason;
  return {
      {"chain_longer_than_the_drives", [](Board&, app::ImageFacts& f) { f.dof = 6; }, C::drive_count, R::board_drive_count},
      {"no_torque_limit", [](Board& b, app::ImageFacts& f) {
         f.joint_limits.dof = 0;  // none in the image
         b.joints[2].torque_limit_nm = 0.0f;
       }, C::torque_limit, R::board_torque_limit},
      {"encoder_not_whole", [](Board&, app::ImageFacts& f) {
         f.drives.dof = 7;
         f.drives.drives[1] = DriveSpec{0, 0, 0, 1000, 3, 7};
       }, C::encoder, R::board_encoder},
      {"bus_load_at_2000_hz", [](Board&, app::ImageFacts& f) { f.tick_rate_hz = 2000; }, C::bus_load, R::board_bus_load},
      {"one_joint_at_2500_hz_cycle_too_long", [](Board& b, app::ImageFacts& f) {  // 47 % load, a 447 us cycle in 400 us
         b.drives = 1;
         f.dof = 1;
         f.joint_limits.dof = 1;
         f.tick_rate_hz = 2500;
       }, C::cycle_too_long, R::board_cycle_too_long},
      {"bit_rate_zero", [](Board& b, app::ImageFacts&) { b.rates = {0, 0}; }, C::bad_bus, R::board_bad_bus},
      {"deadline_too_early", [](Board& b, app::ImageFacts&) { b.feedback_deadline_permille = 50; }, C::deadline,
       R::board_deadline},
      {"hold_outlasts_ramp_at_100_hz", [](Board&, app::ImageFacts& f) { f.tick_rate_hz = 100; }, C::fault_timing,
       R::board_fault_timing},
      {"telemetry_above_tick_rate", [](Board& b, app::ImageFacts& f) {
         f.tick_rate_hz = 250;
         b.telemetry_hz = 500;
       }, C::telemetry_rate, R::board_telemetry_rate},
      {"period_not_whole_us_at_3000_hz", [](Board&, app::ImageFacts& f) { f.tick_rate_hz = 3000; }, C::tick_rate,
       R::board_tick_rate},
      {"e2e_on_some_drives_of_a_shared_frame", [](Board&, app::ImageFacts& f) {
         f.drives.dof = 7;
         f.drives.drives[0] = DriveSpec{0, 0, drive_flag::kE2e, 0, 0, 0};
       }, C::e2e_mixed, R::board_e2e_mixed},
      {"loss_window_n_not_below_m", [](Board& b, app::ImageFacts&) { b.loss_window = {10, 10}; }, C::loss_window,
       R::board_loss_window},
      {"escape_rearm_below_its_threshold", [](Board& b, app::ImageFacts&) {
         b.escape.hold_ms = 300;
         b.escape.weight = 0.3f;
         b.escape.rearm_weight = 0.2f;
       }, C::escape, R::board_escape},
      {"tool_telemetry_above_tick_rate", [](Board& b, app::ImageFacts& f) {
         f.tick_rate_hz = 250;
         b.tool_telemetry_hz = 500;
       }, C::telemetry_rate, R::board_telemetry_rate},
  };
}

TEST(ImageRules, TheDefaultBoardRunsTheBundledArm) {
  EXPECT_EQ(app::check_image_on_board(app::default_board<float, config::kMaxDof>(7), arm()), app::ConfigCheck::ok);
}

TEST(ImageRules, EveryRefusalHasItsBoardReason) {
  std::set<image::Reason> seen;
  for (const Case& c : cases()) {
    Board board = app::default_board<float, config::kMaxDof>(7);
    app::ImageFacts facts = arm();
    c.make(board, facts);
    const app::ConfigCheck got = app::check_image_on_board(board, facts);
    EXPECT_EQ(got, c.check) << c.name << ": " << app::to_string(got);
    EXPECT_EQ(app::to_image_reason(got), c.reason) << c.name;
    seen.insert(app::to_image_reason(got));
  }
  for (const image::Reason r : image::kAllReasons) {
    if (image::is_board_reason(r)) {
      EXPECT_TRUE(seen.count(r)) << image::name(r) << " has no case";
    }
  }
}

// The image's part goes in as the app takes it: the efforts are the torque limits where
// the board leaves them at 0, the drives' E2E and encoder settings replace the board's.
TEST(ImageRules, TheImageFillsWhatTheBoardLeavesOpen) {
  Board board = app::default_board<float, config::kMaxDof>(7);
  board.joints[4].torque_limit_nm = 3.0f;
  app::take_torque_limits(board, arm().joint_limits);
  EXPECT_EQ(board.joints[0].torque_limit_nm, 12.0f);
  EXPECT_EQ(board.joints[4].torque_limit_nm, 3.0f) << "a board's own limit stays";
  DriveSpecs<config::kMaxDof> drives;
  drives.dof = 7;
  drives.drives[3] = DriveSpec{0x11, 0x22, drive_flag::kCheckIdentity | drive_flag::kSiUnits, 4096, 1, 1};
  app::take_drives(board, drives);
  EXPECT_TRUE(board.joints[3].check_identity);
  EXPECT_EQ(board.joints[3].product_code, 0x22u);
  EXPECT_EQ(board.joints[3].counts_per_rev, 4096);
  EXPECT_EQ(board.joints[3].units, app::EncoderUnits::si);
  EXPECT_FALSE(board.joints[2].check_identity);
}

}  // namespace
}  // namespace pvg::test
