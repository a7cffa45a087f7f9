// The image upload over the bus into the inactive slot (app/update_session.hpp), end to
// end: the running app on its A/B slots in a simulated NOR flash with MCU timing (25 ms
// per sector erase, 90 µs per 8-byte program), seven simulated drives, and the host's
// uploader (host/image_uploader.hpp) on its own port of the same simulated bus, in
// lockstep. A good upload trial-boots and is confirmed after a restart; a second uploader,
// an abort, a timeout and a corrupted segment leave the running guides untouched and the
// inactive slot unable to boot; the control cycle misses nothing meanwhile, on FD and on
// classic CAN, and the app's poll allocates nothing while the upload runs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "../trust/test_keys.hpp"
#include "pvg/can/bit_timing.hpp"
#include "pvg/can/sync.hpp"
#include "pvg/image/encode.hpp"
#include "update_board.hpp"
#include "data_dir.hpp"

namespace pvg::test {
namespace {

struct UploadOverTheBus : ::testing::Test {
  std::unique_ptr<target_host::SimulatedNorFlash> flash = std::make_unique<target_host::SimulatedNorFlash>(kGeometry);
  std::vector<std::uint8_t> old_image = packed(10, GuideMode::hard);
  std::vector<std::uint8_t> new_image = packed(11, GuideMode::soft);

  void SetUp() override {
    ASSERT_NO_FATAL_FAILURE(factory_install(*flash, old_image));
    flash->set_timing(target_host::kMcuFlashTiming);
  }
  // After a failed upload: the running app never noticed, and a restart runs the old image.
  void expect_old_image_survives(Board& b) {
    EXPECT_EQ(b.app.state(), app::AppState::running);
    EXPECT_EQ(b.sequence(), 10u);
    EXPECT_EQ(b.app.mode(), GuideMode::hard);
    EXPECT_EQ(b.app.counter(app::Counter::feedback_missing), 0u);
    EXPECT_EQ(b.app.counter(app::Counter::overrun), 0u);
    EXPECT_NE(b.inactive().state, image::SlotState::valid) << image::to_string(b.inactive().state);
    b.rig.run_cycles(20);  // the flash settles (no operation left pending)
    Board again(*flash);
    ASSERT_TRUE(again.rig.run_to_running()) << app::to_string(again.app.fault_cause());
    EXPECT_EQ(again.sequence(), 10u);
    EXPECT_FALSE(again.app.on_trial());
  }
};

TEST_F(UploadOverTheBus, AGoodUploadTrialBootsAtRestartAndIsConfirmed) {
  {
    Board b(*flash);
    ASSERT_TRUE(b.rig.run_to_running());
    host::ImageUploader up(b.uploader_port, {});
    up.start(new_image);
    ASSERT_TRUE(upload_until(b, up, [&] { return up.finished(); }, 5'000'000)) << "upload did not finish";
    ASSERT_TRUE(up.ok()) << up.error();
    EXPECT_EQ(up.acknowledged_bytes(), new_image.size());
    EXPECT_EQ(b.session.commits(), 1u);
    // The running guides are untouched: the old image runs on, nothing missed.
    EXPECT_EQ(b.app.state(), app::AppState::running);
    EXPECT_EQ(b.sequence(), 10u);
    EXPECT_EQ(b.app.mode(), GuideMode::hard);
    EXPECT_EQ(b.app.counter(app::Counter::feedback_missing), 0u);
    EXPECT_EQ(b.app.counter(app::Counter::overrun), 0u);
    const image::SlotReport r = b.inactive();
    EXPECT_EQ(r.state, image::SlotState::valid);
    EXPECT_EQ(r.trial, image::TrialState::pending);
    EXPECT_EQ(r.sequence, 11u);
    b.rig.run_cycles(5);
  }
  Board again(*flash);  // the restart
  ASSERT_TRUE(again.rig.run_to_running()) << app::to_string(again.app.fault_cause());
  EXPECT_EQ(again.sequence(), 11u);
  EXPECT_TRUE(again.app.on_trial());
  EXPECT_EQ(again.app.mode(), GuideMode::soft);
  {
    host::ImageUploader early(again.uploader_port, {});
    early.start(packed(12, GuideMode::hard));
    ASSERT_TRUE(upload_until(again, early, [&] { return early.finished(); }, 1'000'000));
    ASSERT_TRUE(early.last_reply().has_value());
    EXPECT_EQ(early.last_reply()->result, static_cast<std::uint8_t>(can::UpdateCode::trial_pending)) << early.error();
  }
  again.rig.run_cycles(kConfirmCycles + 5);
  EXPECT_FALSE(again.app.on_trial());
  EXPECT_TRUE(again.rig.log().contains("trial image confirmed"));
  // While the trial is unconfirmed a new upload is refused (its fallback is the other slot);
  // after the confirm the next one goes to slot 0.
  host::ImageUploader next(again.uploader_port, {});
  next.start(packed(12, GuideMode::hard));
  ASSERT_TRUE(upload_until(again, next, [&] { return next.finished(); }, 5'000'000));
  EXPECT_TRUE(next.ok()) << next.error();
  EXPECT_EQ(again.session.target_slot(), 0);
}

// The board keeps no model beside the engine's guides: the boot loads an image's index
// (no Gaussians: they stay in the slot) into ImageBoot's storage, and an upload's commit
// loads into the same storage; the running image is known by its header and guide ids
// alone from its boot on. A boot that reloads the storage takes the committed index away
// from the session.
TEST_F(UploadOverTheBus, ACommitLoadsIntoTheBootsOneModelStorage) {
  static_assert(sizeof(app::UpdateSession) < sizeof(image::ImageModel<>), "the session holds no model of its own");
  static_assert(sizeof(app::ImageBoot<float>) < sizeof(image::ImageModel<>) / 4,
                "the boot's storage is an index, not a second copy of the guides");
  Board b(*flash);
  ASSERT_TRUE(b.rig.run_to_running());
  ASSERT_EQ(b.boot.running().guide_count, 2);
  const std::uint16_t id0 = b.boot.guide_id(0), id1 = b.boot.guide_id(1);
  host::ImageUploader up(b.uploader_port, {});
  up.start(packed(11, GuideMode::soft, 1000, 2));  // four guides, two of them new ids
  ASSERT_TRUE(upload_until(b, up, [&] { return up.finished(); }, 5'000'000)) << "upload did not finish";
  ASSERT_TRUE(up.ok()) << up.error();
  const image::ImageIndex<>* committed = b.session.committed();
  ASSERT_NE(committed, nullptr);
  EXPECT_EQ(committed, b.boot.model_storage());
  EXPECT_EQ(committed->header.sequence, 11u);
  EXPECT_EQ(committed->guide_count, 4);
  // The running image as before, though its model is gone from the storage.
  EXPECT_EQ(b.sequence(), 10u);
  EXPECT_EQ(b.boot.running().guide_count, 2);
  EXPECT_EQ(b.boot.guide_id(0), id0);
  EXPECT_EQ(b.boot.guide_id(1), id1);
  b.rig.run_cycles(20);
  EXPECT_EQ(b.app.state(), app::AppState::running);
  EXPECT_EQ(b.app.counter(app::Counter::feedback_missing), 0u);
  // A boot reloads the storage (here the new image, the newest, on trial).
  const std::uint32_t loads = b.boot.storage_loads();
  auto engine = std::make_unique<GuideEngine<float>>();
  EXPECT_TRUE(b.boot.load(*engine).ok);
  EXPECT_EQ(b.boot.storage_loads(), loads + 1);
  EXPECT_EQ(b.session.committed(), nullptr);
  EXPECT_EQ(b.boot.running().header.sequence, 11u);
  EXPECT_EQ(b.boot.running().guide_count, 4);
}

TEST_F(UploadOverTheBus, ASecondUploaderIsRefusedWithBusyAndTheFirstGoesOn) {
  Board b(*flash);
  ASSERT_TRUE(b.rig.run_to_running());
  host::ImageUploader first(b.uploader_port, {});
  target_host::SimCanPort& second_port = b.rig.bus().attach("second uploader");
  host::ImageUploader second(second_port, {});
  bool first_paused = false;
  first.start(new_image);
  // The first uploader's first data piece is being programmed; then it pauses.
  ASSERT_TRUE(upload_until(b, first, [&] { return b.session.state() == can::UpdateState::programming; }, 1'000'000));
  first_paused = true;
  ASSERT_TRUE(upload_until(b, first, [&] { return b.session.state() == can::UpdateState::receiving; }, 1'000'000,
                           &first_paused));
  second.start(packed(12, GuideMode::zero));
  ASSERT_TRUE(upload_until(b, second, [&] { return second.finished(); }, 1'000'000));
  ASSERT_FALSE(second.ok());
  ASSERT_TRUE(second.last_reply().has_value());
  EXPECT_EQ(second.last_reply()->result, static_cast<std::uint8_t>(can::UpdateCode::busy));
  EXPECT_NE(second.error().find("busy"), std::string::npos) << second.error();
  first_paused = false;
  ASSERT_TRUE(upload_until(b, first, [&] { return first.finished(); }, 5'000'000));
  EXPECT_TRUE(first.ok()) << first.error();
  EXPECT_EQ(b.inactive().sequence, 11u);
}

TEST_F(UploadOverTheBus, AnAbortLeavesTheInactiveSlotInvalid) {
  Board b(*flash);
  ASSERT_TRUE(b.rig.run_to_running());
  host::ImageUploader up(b.uploader_port, {});
  up.start(new_image);
  ASSERT_TRUE(upload_until(b, up, [&] { return up.acknowledged_bytes() > 0; }, 1'000'000));
  up.request_abort();
  ASSERT_TRUE(upload_until(b, up, [&] { return up.finished(); }, 1'000'000));
  EXPECT_FALSE(up.ok());
  EXPECT_NE(up.error().find("aborted"), std::string::npos) << up.error();
  EXPECT_FALSE(b.session.open());
  expect_old_image_survives(b);
}

TEST_F(UploadOverTheBus, ASessionWithoutRequestsTimesOut) {
  Board b(*flash);
  ASSERT_TRUE(b.rig.run_to_running());
  host::ImageUploader up(b.uploader_port, {});
  bool paused = false;
  up.start(new_image);
  ASSERT_TRUE(upload_until(b, up, [&] { return up.acknowledged_bytes() > 0; }, 1'000'000));
  paused = true;  // the uploader is gone
  ASSERT_TRUE(upload_until(b, up, [&] { return !b.session.open(); }, 2 * kIdleTimeoutUs, &paused));
  EXPECT_EQ(b.session.last_end(), can::UpdateCode::timed_out);
  // A status request says so; a data request of the old session is refused.
  host::ImageUploader probe(b.uploader_port, {});
  probe.send_request(can::UpdateKind::status);
  ASSERT_TRUE(upload_until(b, probe, [&] { return probe.finished(); }, 100'000));
  ASSERT_TRUE(probe.last_reply().has_value());
  EXPECT_EQ(probe.last_reply()->result, static_cast<std::uint8_t>(can::UpdateCode::timed_out));
  EXPECT_EQ(probe.last_reply()->detail, static_cast<std::uint8_t>(can::UpdateState::idle));
  expect_old_image_survives(b);
}

TEST_F(UploadOverTheBus, ACorruptedSegmentIsRefusedAtCommit) {
  Board b(*flash);
  ASSERT_TRUE(b.rig.run_to_running());
  host::ImageUploader up(b.uploader_port, {});
  up.corrupt_byte_at(1500);
  up.start(new_image);
  ASSERT_TRUE(upload_until(b, up, [&] { return up.finished(); }, 5'000'000));
  EXPECT_FALSE(up.ok());
  ASSERT_TRUE(up.last_reply().has_value());
  EXPECT_EQ(up.last_reply()->result, static_cast<std::uint8_t>(can::UpdateCode::sha_mismatch));
  EXPECT_NE(up.error().find("SHA-256"), std::string::npos) << up.error();
  expect_old_image_survives(b);
}

// The app's own rules decide at commit, as its boot would: an image the validator refuses
// (a damaged header), and one valid in itself that this board refuses (tick rate 2000 Hz:
// the bus load), each with its reason; neither becomes the trial.
TEST_F(UploadOverTheBus, AnImageTheValidatorRefusesIsRefusedAtCommitWithItsReason) {
  Board b(*flash);
  ASSERT_TRUE(b.rig.run_to_running());
  host::ImageUploader up(b.uploader_port, {});
  std::vector<std::uint8_t> bad = packed(11, GuideMode::soft);
  bad[8] ^= 0xFF;  // total_size in the header
  up.start(bad);
  ASSERT_TRUE(upload_until(b, up, [&] { return up.finished(); }, 5'000'000));
  EXPECT_FALSE(up.ok());
  ASSERT_TRUE(up.last_reply().has_value());
  EXPECT_EQ(up.last_reply()->result, static_cast<std::uint8_t>(can::UpdateCode::invalid_image));
  EXPECT_NE(up.error().find("image reason"), std::string::npos) << up.error();
  expect_old_image_survives(b);
}

TEST_F(UploadOverTheBus, AnImageThisBoardWouldRefuseIsRefusedAtCommitWithItsReason) {
  Board b(*flash);
  ASSERT_TRUE(b.rig.run_to_running());
  host::ImageUploader up(b.uploader_port, {});
  up.start(packed(11, GuideMode::soft, 2000));
  ASSERT_TRUE(upload_until(b, up, [&] { return up.finished(); }, 5'000'000));
  EXPECT_FALSE(up.ok());
  ASSERT_TRUE(up.last_reply().has_value());
  EXPECT_EQ(up.last_reply()->result, static_cast<std::uint8_t>(can::UpdateCode::invalid_image));
  EXPECT_EQ(up.last_reply()->detail, static_cast<std::uint8_t>(image::Reason::board_bus_load)) << up.error();
  EXPECT_NE(up.error().find(image::to_string(image::Reason::board_bus_load)), std::string::npos) << up.error();
  expect_old_image_survives(b);
}

// The bundled two guides packed and signed (Ed25519, OpenSSL's signer as `pvg pack --sign`).
// A board without a key area still checks a signed image's signature (against the key it
// carries), so its commit pays the whole verification.
std::vector<std::uint8_t> signed_packed(std::uint32_t sequence, GuideMode mode) {
  const TestKey key(0x11);
  host::PackOptions o;
  o.sequence = sequence;
  o.created_unix_s = 1'700'000'000;
  o.params.default_mode = mode;
  o.board_check = false;
  o.signer = host::SigningKey{key.public_key(), {}};
  o.signer->seed.fill(0x11);
  o.security_version = 1;
  std::vector<std::uint8_t> img;
  EXPECT_EQ(host::build_image(two_guides(), host::RobotSource{pvg::test::data_path("robots/panda_like.urdf")}, o, img),
            "");
  return img;
}

// Runs the upload to its end, counting the polls spent verifying the commit.
struct VerifyWatch {
  std::uint32_t polls = 0;  // rig steps (app polls) with the session verifying
};
bool upload_watching_verify(Board& b, host::ImageUploader& up, VerifyWatch& w, std::uint64_t timeout_us,
                            const std::function<bool()>& done) {
  b.rig.before_drives([&] { up.poll(b.rig.now_us()); });
  const std::uint64_t end = b.rig.now_us() + timeout_us;
  while (!done() && b.rig.now_us() < end) {
    b.rig.step();
    if (b.session.state() == can::UpdateState::verifying) ++w.polls;
  }
  b.rig.before_drives({});
  return done();
}

TEST_F(UploadOverTheBus, ASignedImageVerifiesInBoundedStepsOverIdlePollsAndMissesNothing) {
  Board b(*flash);
  ASSERT_TRUE(b.rig.run_to_running());
  const std::uint32_t missing0 = b.app.counter(app::Counter::feedback_missing);
  const std::uint32_t late0 = b.app.counter(app::Counter::feedback_late);
  const std::uint32_t overrun0 = b.app.counter(app::Counter::overrun);
  const std::uint32_t hold0 = b.app.counter(app::Counter::hold_ticks);
  const std::vector<std::uint8_t> img = signed_packed(11, GuideMode::soft);
  host::ImageUploader up(b.uploader_port, {});
  up.start(img);
  VerifyWatch w;
  ASSERT_TRUE(upload_watching_verify(b, up, w, 5'000'000, [&] { return up.finished(); }));
  ASSERT_TRUE(up.ok()) << up.error();
  EXPECT_EQ(b.session.commits(), 1u);
  // The verification is spread: the SHA-256 by 384 bytes, the signed bytes' SHA-512 by
  // 384, ~40 steps of the Ed25519 equation, one per guide; never more than one a poll.
  std::printf("[signed commit] %zu bytes: %u validator steps over %u polls\n", img.size(), b.session.verify_steps(), w.polls);
  EXPECT_GE(b.session.verify_steps(), 40u);
  EXPECT_GE(w.polls, b.session.verify_steps());
  EXPECT_EQ(b.app.counter(app::Counter::feedback_missing) - missing0, 0u);
  EXPECT_EQ(b.app.counter(app::Counter::feedback_late) - late0, 0u);
  EXPECT_EQ(b.app.counter(app::Counter::overrun) - overrun0, 0u);
  EXPECT_EQ(b.app.counter(app::Counter::hold_ticks) - hold0, 0u);
  EXPECT_EQ(b.sequence(), 10u) << "the running guides are untouched";
  const image::SlotReport r = b.inactive();
  EXPECT_EQ(r.state, image::SlotState::valid);
  EXPECT_EQ(r.sequence, 11u);
}

TEST_F(UploadOverTheBus, ATamperedSignatureIsRefusedAtCommitWithItsReason) {
  Board b(*flash);
  ASSERT_TRUE(b.rig.run_to_running());
  std::vector<std::uint8_t> img = signed_packed(11, GuideMode::soft);
  img[img.size() - 32 - 1] ^= 0x01;  // the signature's last byte (S), the SHA-256 resealed
  image::seal_image(img);
  host::ImageUploader up(b.uploader_port, {});
  up.start(img);
  ASSERT_TRUE(upload_until(b, up, [&] { return up.finished(); }, 5'000'000));
  EXPECT_FALSE(up.ok());
  ASSERT_TRUE(up.last_reply().has_value());
  EXPECT_EQ(up.last_reply()->result, static_cast<std::uint8_t>(can::UpdateCode::invalid_image));
  EXPECT_EQ(up.last_reply()->detail, static_cast<std::uint8_t>(image::Reason::bad_signature)) << up.error();
  EXPECT_GE(b.session.verify_steps(), 40u) << "refused by the equation, after the steps";
  expect_old_image_survives(b);
}

// An abort from the bus, or a power cut, while the commit is half verified: nothing is
// committed, the running guides never change, a restart runs the old image.
TEST_F(UploadOverTheBus, AnAbortOrAPowerCutDuringTheSteppedVerifyLeavesTheOldImage) {
  const std::vector<std::uint8_t> img = signed_packed(11, GuideMode::soft);
  {
    Board b(*flash);
    ASSERT_TRUE(b.rig.run_to_running());
    host::ImageUploader up(b.uploader_port, {});
    up.start(img);
    VerifyWatch w;
    ASSERT_TRUE(upload_watching_verify(b, up, w, 5'000'000, [&] { return b.session.verify_steps() >= 20; }));
    host::ImageUploader second(b.rig.bus().attach("second uploader"), {});
    second.send_request(can::UpdateKind::abort);
    ASSERT_TRUE(upload_until(b, second, [&] { return second.finished(); }, 1'000'000));
    ASSERT_TRUE(second.last_reply().has_value());
    EXPECT_EQ(second.last_reply()->kind, static_cast<std::uint8_t>(can::UpdateKind::abort));
    EXPECT_EQ(second.last_reply()->result, static_cast<std::uint8_t>(can::UpdateCode::ok));
    EXPECT_FALSE(b.session.open());
    EXPECT_EQ(b.session.commits(), 0u);
    expect_old_image_survives(b);
  }
  {
    Board b(*flash);  // the power cut: this board stops mid-verify, the next one boots
    ASSERT_TRUE(b.rig.run_to_running());
    host::ImageUploader up(b.uploader_port, {});
    up.start(img);
    VerifyWatch w;
    ASSERT_TRUE(upload_watching_verify(b, up, w, 5'000'000, [&] { return b.session.verify_steps() >= 20; }));
    EXPECT_EQ(b.session.state(), can::UpdateState::verifying);
    EXPECT_EQ(b.sequence(), 10u);
    EXPECT_NE(b.inactive().state, image::SlotState::valid) << image::to_string(b.inactive().state);
  }  // the power goes: nothing more of that session runs
  Board again(*flash);
  ASSERT_TRUE(again.rig.run_to_running()) << app::to_string(again.app.fault_cause());
  EXPECT_EQ(again.sequence(), 10u);
  EXPECT_FALSE(again.app.on_trial());
  EXPECT_NE(again.inactive().state, image::SlotState::valid);
}

// The commit's validator loads the upload into ImageBoot's model storage over many polls.
// A boot in between reloads that storage: the commit must then give no verdict (nothing
// committed, the slot not valid) rather than judge a model that mixes two images.
TEST_F(UploadOverTheBus, ABootDuringTheSteppedVerifyVoidsTheCommit) {
  Board b(*flash);
  ASSERT_TRUE(b.rig.run_to_running());
  host::ImageUploader up(b.uploader_port, {});
  up.start(signed_packed(11, GuideMode::soft));
  VerifyWatch w;
  ASSERT_TRUE(upload_watching_verify(b, up, w, 5'000'000, [&] { return b.session.verify_steps() >= 20; }));
  ASSERT_EQ(b.session.state(), can::UpdateState::verifying);
  auto engine = std::make_unique<GuideEngine<float>>();
  ASSERT_TRUE(b.boot.load(*engine).ok);  // the old image again: the new one is not committed
  EXPECT_EQ(b.boot.running().header.sequence, 10u);
  ASSERT_TRUE(upload_until(b, up, [&] { return up.finished(); }, 5'000'000));
  EXPECT_FALSE(up.ok());
  ASSERT_TRUE(up.last_reply().has_value());
  EXPECT_EQ(up.last_reply()->kind, static_cast<std::uint8_t>(can::UpdateKind::commit));
  EXPECT_NE(up.last_reply()->result, static_cast<std::uint8_t>(can::UpdateCode::ok)) << up.error();
  EXPECT_EQ(b.session.commits(), 0u);
  EXPECT_EQ(b.session.committed(), nullptr);
  expect_old_image_survives(b);
}

TEST_F(UploadOverTheBus, AnOlderImageIsRefusedAtBegin) {
  Board b(*flash);
  ASSERT_TRUE(b.rig.run_to_running());
  host::ImageUploader up(b.uploader_port, {});
  up.start(packed(10, GuideMode::soft));
  ASSERT_TRUE(upload_until(b, up, [&] { return up.finished(); }, 1'000'000));
  ASSERT_TRUE(up.last_reply().has_value());
  EXPECT_EQ(up.last_reply()->result, static_cast<std::uint8_t>(can::UpdateCode::not_newer));
  EXPECT_EQ(b.inactive().state, image::SlotState::empty) << "nothing was erased or written";
}

// ---- The control cycle during an upload: bus load, late SYNCs, missed feedback ----

struct CycleImpact {
  double load_before = 0, load_during = 0;  // bus load [0..1]
  std::uint64_t syncs = 0, late_syncs = 0;
  double worst_sync_delay_us = 0;         // during the upload: SYNC start on the bus after its slot [µs]
  double worst_sync_delay_before_us = 0;  // the same before it
  double late_after_us = 0;               // the lateness threshold: one longest frame [µs]
  std::uint64_t frames_before = 0, frames_during = 0;
  std::uint32_t missing = 0, late_feedback = 0, overruns = 0;
  double upload_s = 0;
  std::size_t bytes = 0;
};

// A SYNC is late when it starts on the bus more than one longest frame of the profile
// after its slot on the period grid: the one blocking frame `pvg busload` budgets for.
CycleImpact measure(const BoardOptions& o, std::uint32_t tick_rate_hz, int copies = 1) {
  CycleImpact m;
  auto flash = std::make_unique<target_host::SimulatedNorFlash>(kGeometry);
  factory_install(*flash, packed(10, GuideMode::hard, tick_rate_hz));
  flash->set_timing(target_host::kMcuFlashTiming);
  const std::vector<std::uint8_t> image = packed(11, GuideMode::soft, tick_rate_hz, copies);
  Board b(*flash, o);
  if (!b.rig.run_to_running()) {
    ADD_FAILURE() << "not running: " << app::to_string(b.app.fault_cause()) << ", " << app::to_string(b.app.config_check());
    return m;
  }
  const std::uint64_t period_ns = 1'000'000'000ull / tick_rate_hz;
  const can::BitRates rates = Board::rates(o);
  const bool fd = o.profile == can::BusProfile::fd;
  const auto longest_ns = static_cast<double>(
      can::duration_ns(can::worst_case_frame_bits(fd, fd, false, fd ? std::uint8_t{64} : std::uint8_t{8}), rates));
  m.late_after_us = longest_ns / 1000;
  std::uint64_t first_sync_ns = 0, syncs = 0;
  bool measuring = false;
  b.rig.bus().set_monitor([&](const target_host::BusTraceEntry& e) {
    std::uint8_t counter = 0;
    if (e.error || !can::decode_sync(e.frame, counter)) return;
    if (syncs == 0) first_sync_ns = e.start_ns;
    const std::uint64_t slot = first_sync_ns + syncs * period_ns;
    ++syncs;
    const double delay = e.start_ns > slot ? static_cast<double>(e.start_ns - slot) : 0.0;
    if (!measuring) {
      m.worst_sync_delay_before_us = std::max(m.worst_sync_delay_before_us, delay / 1000);
      return;
    }
    m.worst_sync_delay_us = std::max(m.worst_sync_delay_us, delay / 1000);
    ++m.syncs;
    if (delay > longest_ns) ++m.late_syncs;
  });
  b.rig.run_cycles(2);  // the monitor sees SYNCs on the grid from here
  b.rig.bus().reset_stats();
  b.rig.run_us(200'000);
  m.load_before = b.rig.bus().stats().load();
  m.frames_before = b.rig.bus().stats().frames;
  const std::uint32_t missing0 = b.app.counter(app::Counter::feedback_missing);
  const std::uint32_t late0 = b.app.counter(app::Counter::feedback_late);
  const std::uint32_t overrun0 = b.app.counter(app::Counter::overrun);
  host::UploadOptions uo;
  uo.profile = o.profile;
  host::ImageUploader up(b.uploader_port, uo);
  b.rig.bus().reset_stats();
  measuring = true;
  const std::uint64_t t0 = b.rig.now_ns();
  up.start(image);
  EXPECT_TRUE(upload_until(b, up, [&] { return up.finished(); }, 10'000'000));
  EXPECT_TRUE(up.ok()) << up.error();
  m.load_during = b.rig.bus().stats().load();
  m.frames_during = b.rig.bus().stats().frames;
  m.upload_s = static_cast<double>(b.rig.now_ns() - t0) * 1e-9;
  m.bytes = image.size();
  m.missing = b.app.counter(app::Counter::feedback_missing) - missing0;
  m.late_feedback = b.app.counter(app::Counter::feedback_late) - late0;
  m.overruns = b.app.counter(app::Counter::overrun) - overrun0;
  b.rig.bus().set_monitor({});
  EXPECT_EQ(b.app.state(), app::AppState::running);
  return m;
}

void print(const char* name, const CycleImpact& m) {
  std::printf(
      "[upload %s] %zu bytes in %.3f s (simulated)\n"
      "  bus load %.1f %% before (200 ms, %llu frames), %.1f %% during (%llu frames)\n"
      "  %llu SYNCs during, %llu late (> %.1f us after the slot); worst SYNC delay %.1f us during, %.1f us before\n"
      "  feedback missing %u, late %u; overruns %u\n",
      name, m.bytes, m.upload_s, 100 * m.load_before, static_cast<unsigned long long>(m.frames_before),
      100 * m.load_during, static_cast<unsigned long long>(m.frames_during), static_cast<unsigned long long>(m.syncs),
      static_cast<unsigned long long>(m.late_syncs), m.late_after_us, m.worst_sync_delay_us, m.worst_sync_delay_before_us, m.missing,
      m.late_feedback, m.overruns);
}

TEST(UploadRateLimit, FdStandardProfileAt1kHzMissesNothing) {
  const CycleImpact m = measure({can::BusProfile::fd, can::CyclicProfile::standard}, 1000);
  print("fd standard 1 kHz", m);
  EXPECT_EQ(m.late_syncs, 0u);
  EXPECT_EQ(m.missing, 0u);
  EXPECT_EQ(m.late_feedback, 0u);
  EXPECT_EQ(m.overruns, 0u);
  EXPECT_LT(m.load_during, 0.70) << "within the bus-load limit";
}

TEST(UploadRateLimit, FdPvgProfileAt1kHzMissesNothing) {
  const CycleImpact m = measure({can::BusProfile::fd, can::CyclicProfile::pvg_e2e}, 1000);
  print("fd pvg_e2e 1 kHz", m);
  EXPECT_EQ(m.late_syncs, 0u);
  EXPECT_EQ(m.missing, 0u);
  EXPECT_EQ(m.late_feedback, 0u);
  EXPECT_EQ(m.overruns, 0u);
  EXPECT_LT(m.load_during, 0.70);
}

// Eight guides (the default limit): a larger image, and eight guide frames in the telemetry.
TEST(UploadRateLimit, FdEightGuidesAt1kHzMissesNothing) {
  const CycleImpact m = measure({can::BusProfile::fd, can::CyclicProfile::standard}, 1000, 4);
  print("fd standard 1 kHz, 8 guides", m);
  EXPECT_EQ(m.late_syncs, 0u);
  EXPECT_EQ(m.missing, 0u);
  EXPECT_EQ(m.late_feedback, 0u);
  EXPECT_EQ(m.overruns, 0u);
}

// Classic CAN cannot carry seven drives at 1 kHz (pvg busload: 269 %); at 250 Hz it can.
TEST(UploadRateLimit, ClassicAt250HzMissesNothing) {
  const CycleImpact m = measure({can::BusProfile::classic, can::CyclicProfile::pvg_e2e}, 250);
  print("classic pvg_e2e 250 Hz", m);
  EXPECT_EQ(m.late_syncs, 0u);
  EXPECT_EQ(m.missing, 0u);
  EXPECT_EQ(m.late_feedback, 0u);
  EXPECT_EQ(m.overruns, 0u);
}

}  // namespace
}  // namespace pvg::test
