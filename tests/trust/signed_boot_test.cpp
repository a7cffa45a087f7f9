// Signed images and anti-rollback on the board: the controller app boots through
// ImageBoot from the A/B slots of a simulated NOR flash, under the board's key area and
// security counter (BoardTrust), against seven simulated CiA 402 drives in lockstep.
// A signed image boots and runs; an unsigned, foreign-signed, badly signed or rolled-back
// one is refused with its reason; an update's confirm raises the counter, and a power cut
// at every flash operation of that confirm (the confirm mark, the counter's record, its
// move to the other sector) leaves a board that boots, with the counter never above the
// running image's security version and equal to it once the new image runs for good.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "../app/app_rig.hpp"
#include "pvg/app/image_boot.hpp"
#include "pvg/host/image_writer.hpp"
#include "pvg/target_host/simulated_nor_flash.hpp"
#include "test_keys.hpp"
#include "data_dir.hpp"

namespace pvg::test {
namespace {

using target_host::PowerCut;
using target_host::SimulatedNorFlash;

// 32 sectors of 4 KiB: the slots in sectors 0–13 and 14–27, the counter in 28 and 29,
// the key area at the start of sector 30.
constexpr hal::FlashGeometry kGeometry{.sector_size_bytes = 4096, .sector_count = 32, .program_unit_bytes = 8};
constexpr image::SlotLayout kSlots{{0, 14}, 14};
constexpr std::uint32_t kCounterA = 28, kCounterB = 29;
constexpr std::uint32_t kKeyAreaAt = 30 * 4096;
constexpr std::uint32_t kConfirmCycles = 100;

constexpr std::uint8_t kSeedA = 0x11, kSeedB = 0x22;

host::SigningKey signing_key(std::uint8_t seed) {
  host::SigningKey k;
  k.seed.fill(seed);
  k.public_key = TestKey(seed).public_key();
  return k;
}

struct Spec {
  std::uint32_t sequence = 10;
  std::uint32_t security_version = 1;
  int signer = kSeedA;  // 0: unsigned
  GuideMode mode = GuideMode::hard;
};

std::vector<std::uint8_t> packed(const Spec& s) {
  host::GuideSet set;
  EXPECT_EQ(host::read_guide_set(pvg::test::data_path("guides/two_guides.json"), set), "");
  host::PackOptions o;
  o.sequence = s.sequence;
  o.created_unix_s = 1'700'000'000;
  o.params.default_mode = s.mode;
  if (s.signer != 0) {
    o.signer = signing_key(static_cast<std::uint8_t>(s.signer));
    o.security_version = s.security_version;
  }
  std::vector<std::uint8_t> img;
  EXPECT_EQ(host::build_image(set, host::RobotSource{pvg::test::data_path("robots/panda_like.urdf")}, o, img), "");
  return img;
}

void provision(hal::Flash& flash, std::initializer_list<std::uint8_t> seeds) {
  keys::TrustedKeys t;
  t.state = keys::KeyAreaState::provisioned;
  for (const std::uint8_t s : seeds) t.keys[t.key_count++] = TestKey(s).public_key();
  ASSERT_EQ(keys::provision_key_area(flash, kKeyAreaAt, t), keys::KeyAreaStatus::ok);
}

// The factory (or anyone who can write the flash directly): installs without the board's
// trust, so what the board itself would refuse reaches its slots.
void factory_install(hal::Flash& flash, const std::vector<std::uint8_t>& img) {
  image::ImageSlots<> slots(flash, kSlots);
  auto scratch = std::make_unique<image::ImageModel<>>();
  (void)slots.boot(*scratch);
  const image::UpdateResult r = slots.install(img);
  ASSERT_TRUE(r.ok()) << image::to_string(r.status);
}

// Writes an image and its commit record into slot 0 directly, past every check (what no
// pvg path does: the validator refuses a bad signature even without keys).
void write_slot_directly(hal::Flash& flash, const std::vector<std::uint8_t>& img) {
  for (std::uint32_t s = 0; s < kSlots.sector_count; ++s) ASSERT_EQ(flash.erase_sector(s), hal::FlashStatus::ok);
  std::vector<std::uint8_t> padded = img;
  padded.resize((img.size() + 7) / 8 * 8, 0xFF);
  ASSERT_EQ(flash.program(0, padded), hal::FlashStatus::ok);
  image::CommitRecord rec;
  rec.total_size = static_cast<std::uint32_t>(img.size());
  rec.sequence = 10;
  std::copy(img.end() - 32, img.end(), rec.image_sha256.begin());
  std::array<std::uint8_t, image::kCommitRecordBytes> raw{};
  wire::encode(rec, std::span<std::uint8_t>(raw));
  ASSERT_EQ(flash.program(kSlots.sector_count * 4096 - image::kCommitRecordBytes, raw), hal::FlashStatus::ok);
}

void raise_counter(hal::Flash& flash, std::uint32_t to) {
  security::MonotonicCounter c(flash, kCounterA, kCounterB);
  ASSERT_EQ(c.mount(), security::CounterStatus::ok);
  ASSERT_EQ(c.raise_to(to), security::CounterStatus::ok);
}

std::uint32_t counter_value(hal::Flash& flash) {
  security::MonotonicCounter c(flash, kCounterA, kCounterB);
  EXPECT_EQ(c.mount(), security::CounterStatus::ok);
  return c.value();
}

// The board's trust, as its start-up reads it: the key area, the counter.
struct Trust {
  keys::TrustedKeys keys;
  security::MonotonicCounter counter;
  explicit Trust(hal::Flash& flash) : counter(flash, kCounterA, kCounterB) {
    (void)keys::read_key_area(flash, kKeyAreaAt, keys);
  }
  app::BoardTrust board() { return {&keys, &counter}; }
};

struct Board {
  Trust trust;
  app::ImageBoot<float> boot;
  host::AppRig<float> rig;
  app::ControllerApp<float>& app = rig.app();

  explicit Board(hal::Flash& flash)
      : trust(flash), boot(flash, kSlots, trust.board()), rig(test_inputs().robot, ready_pose(), boot, config(), options()) {}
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

TEST(SignedBoot, ASignedImageBootsAndRunsAndItsVersionBecomesTheFloor) {
  SimulatedNorFlash flash(kGeometry);
  provision(flash, {kSeedB, kSeedA});
  factory_install(flash, packed({.security_version = 4}));
  Board board(flash);
  ASSERT_TRUE(board.rig.run_to_running()) << app::to_string(board.app.fault_cause());
  board.rig.run_cycles(50);
  EXPECT_EQ(board.app.state(), app::AppState::running);
  EXPECT_EQ(board.boot.security_version(), 4u);
  EXPECT_EQ(counter_value(flash), 4u) << "the first image of a fresh board is permanent: the counter follows it";
}

struct Refusal {
  const char* name;
  Spec image;
  std::function<void(std::vector<std::uint8_t>&)> tamper;
  std::uint32_t counter = 0;
  image::Reason reason;
};

std::vector<Refusal> refusals() {
  return {
      {"unsigned", {.signer = 0}, {}, 0, image::Reason::unsigned_image},
      {"foreign_signed", {.signer = 0x33}, {}, 0, image::Reason::unknown_signing_key},
      {"bad_signature",
       {},
       [](std::vector<std::uint8_t>& b) {
         b[1000] ^= 0x01;  // a byte of the params, resealed: the SHA-256 matches, the signature does not
         image::seal_image(b);
       },
       0, image::Reason::bad_signature},
      {"rolled_back", {.security_version = 3}, {}, 5, image::Reason::security_version_too_low},
  };
}

void PrintTo(const Refusal& r, std::ostream* os) { *os << r.name; }
class SignedBootRefusal : public ::testing::TestWithParam<Refusal> {};

TEST_P(SignedBootRefusal, TheAppRefusesItWithItsReason) {
  const Refusal& c = GetParam();
  SimulatedNorFlash flash(kGeometry);
  provision(flash, {kSeedA});
  std::vector<std::uint8_t> img = packed(c.image);
  if (c.tamper) {
    c.tamper(img);
    write_slot_directly(flash, img);
  } else {
    factory_install(flash, img);
  }
  if (c.counter != 0) raise_counter(flash, c.counter);
  Board board(flash);
  ASSERT_TRUE(board.rig.run_until([&] { return board.app.state() == app::AppState::fault; }, 200'000))
      << app::to_string(board.app.state());
  EXPECT_EQ(board.app.fault_cause(), app::FaultCause::boot_failed);
  const image::BootResult& b = board.boot.last_boot();
  EXPECT_FALSE(b.ok());
  EXPECT_EQ(b.slots[0].state, image::SlotState::invalid_image);
  EXPECT_EQ(b.slots[0].image.reason, c.reason) << image::name(b.slots[0].image.reason);
  EXPECT_TRUE(board.rig.log().contains("boot failed"));
  if (c.counter != 0) {
    EXPECT_EQ(counter_value(flash), c.counter) << "never lowered";
  }
  // The same image and board through the host's judgement (pvg inspect --keys).
  keys::TrustedKeys keys;
  ASSERT_EQ(keys::read_key_area(flash, kKeyAreaAt, keys), keys::KeyAreaStatus::ok);
  EXPECT_EQ(image::check_image<DefaultLimits>(img, image::LengthRule::exact, {&keys, c.counter}).error.reason, c.reason);
}

INSTANTIATE_TEST_SUITE_P(Each, SignedBootRefusal, ::testing::ValuesIn(refusals()),
                         [](const ::testing::TestParamInfo<Refusal>& p) { return std::string(p.param.name); });

TEST(SignedBoot, ARolledBackSlotIsPassedOverForTheGoodOne) {
  SimulatedNorFlash flash(kGeometry);
  provision(flash, {kSeedA});
  factory_install(flash, packed({.sequence = 10, .security_version = 2}));
  factory_install(flash, packed({.sequence = 11, .security_version = 1, .mode = GuideMode::soft}));  // newer, but older security
  raise_counter(flash, 2);
  Board board(flash);
  ASSERT_TRUE(board.rig.run_to_running()) << app::to_string(board.app.fault_cause());
  EXPECT_EQ(board.sequence(), 10u);
  EXPECT_EQ(board.boot.last_boot().slots[1].image.reason, image::Reason::security_version_too_low);
}

TEST(SignedBoot, TheUpdatePathRefusesWhatTheBoardWouldNotBoot) {
  SimulatedNorFlash flash(kGeometry);
  provision(flash, {kSeedA});
  factory_install(flash, packed({.sequence = 10, .security_version = 2}));
  Board board(flash);
  ASSERT_TRUE(board.rig.run_to_running()) << app::to_string(board.app.fault_cause());
  for (const auto& [spec, reason] : std::vector<std::pair<Spec, image::Reason>>{
           {{.sequence = 11, .signer = 0}, image::Reason::unsigned_image},
           {{.sequence = 11, .signer = kSeedB}, image::Reason::unknown_signing_key},
           {{.sequence = 11, .security_version = 1}, image::Reason::security_version_too_low}}) {
    const image::UpdateResult r = board.boot.slots().install(packed(spec));
    EXPECT_EQ(r.status, image::UpdateStatus::invalid_image);
    EXPECT_EQ(r.image.reason, reason) << image::name(r.image.reason);
  }
  EXPECT_TRUE(board.boot.slots().install(packed({.sequence = 11, .security_version = 2})).ok());
}

// An update with a higher security version, confirmed by the app: the counter follows,
// and the image it replaced can never run again.
TEST(SignedBoot, TheConfirmRaisesTheCounterAndTheOldImageIsRefusedAfter) {
  SimulatedNorFlash flash(kGeometry);
  provision(flash, {kSeedA});
  factory_install(flash, packed({.sequence = 10, .security_version = 1}));
  {
    Board board(flash);
    ASSERT_TRUE(board.rig.run_to_running()) << app::to_string(board.app.fault_cause());
    ASSERT_TRUE(board.boot.slots().install(packed({.sequence = 11, .security_version = 3, .mode = GuideMode::soft})).ok());
  }
  {
    Board board(flash);  // the restart that boots the trial
    ASSERT_TRUE(board.rig.run_to_running()) << app::to_string(board.app.fault_cause());
    ASSERT_TRUE(board.app.on_trial());
    EXPECT_EQ(counter_value(flash), 1u) << "not raised during the trial";
    board.rig.run_cycles(kConfirmCycles + 10);
    ASSERT_FALSE(board.app.on_trial());
    EXPECT_EQ(counter_value(flash), 3u);
  }
  Board again(flash);
  ASSERT_TRUE(again.rig.run_to_running()) << app::to_string(again.app.fault_cause());
  EXPECT_EQ(again.sequence(), 11u);
  EXPECT_EQ(again.boot.last_boot().slots[0].image.reason, image::Reason::security_version_too_low);
}

// A counter that cannot be read: the floor is unknown, so nothing boots (fail closed).
TEST(SignedBoot, AnUnreadableCounterFailsTheBoot) {
  SimulatedNorFlash flash(kGeometry);
  provision(flash, {kSeedA});
  factory_install(flash, packed({}));
  keys::TrustedKeys keys;
  ASSERT_EQ(keys::read_key_area(flash, kKeyAreaAt, keys), keys::KeyAreaStatus::ok);
  security::MonotonicCounter broken(flash, kCounterA, kCounterA);  // one sector twice: bad_layout
  app::ImageBoot<float> boot(flash, kSlots, {&keys, &broken});
  auto engine = std::make_unique<GuideEngine<float>>();
  const app::BootResult r = boot.load(*engine);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.code, 0x2000u | static_cast<unsigned>(security::CounterStatus::bad_layout));
  EXPECT_EQ(engine->guide_count(), 0);
}

// A trial that fails keeps the counter: the old image it reverts to still boots.
TEST(SignedBoot, ARevertedTrialLeavesTheCounter) {
  SimulatedNorFlash flash(kGeometry);
  provision(flash, {kSeedA});
  factory_install(flash, packed({.sequence = 10, .security_version = 1}));
  {
    Board board(flash);
    ASSERT_TRUE(board.rig.run_to_running());
    ASSERT_TRUE(board.boot.slots().install(packed({.sequence = 11, .security_version = 3})).ok());
  }
  {
    Board board(flash);
    ASSERT_TRUE(board.rig.run_to_running());
    ASSERT_TRUE(board.app.on_trial());
    board.rig.run_cycles(kConfirmCycles / 2);
  }  // power off before the confirm
  Board again(flash);
  ASSERT_TRUE(again.rig.run_to_running()) << app::to_string(again.app.fault_cause());
  EXPECT_EQ(again.sequence(), 10u);
  EXPECT_EQ(counter_value(flash), 1u);
}

// The confirm path alone (ImageBoot as the app drives it: load, then confirm), with a
// power cut after each of its flash operations, clean or torn, and the counter's sector
// full so the raise must move to the other sector (an erase and a program). After the
// cut the board restarts: it must boot; the counter is never above the running image's
// security version, never below the old image's, and equals the new one's once the new
// image is the one that runs (confirmed).
TEST(SignedBoot, APowerCutAtEveryStepOfTheConfirmLeavesABootableBoard) {
  constexpr std::uint32_t kOld = 600, kNew = 601;
  int reverted = 0, confirmed = 0, cuts = 0;
  for (const PowerCut kind : {PowerCut::clean, PowerCut::torn}) {
    for (std::uint64_t cut = 1;; ++cut) {
      SimulatedNorFlash flash(kGeometry);
      provision(flash, {kSeedA});
      {  // a counter whose sector holds one free record slot: 511 raises, then the old image's
        security::MonotonicCounter c(flash, kCounterA, kCounterB);
        ASSERT_EQ(c.mount(), security::CounterStatus::ok);
        const std::uint32_t slots = c.slots_per_sector();
        for (std::uint32_t v = 1; v + 1 < slots; ++v) ASSERT_EQ(c.raise_to(v), security::CounterStatus::ok);
      }
      factory_install(flash, packed({.sequence = 10, .security_version = kOld}));
      {
        Trust t(flash);
        app::ImageBoot<float> boot(flash, kSlots, t.board());
        auto engine = std::make_unique<GuideEngine<float>>();
        ASSERT_TRUE(boot.load(*engine).ok);  // raises the counter to the old image's (the sector's last slot)
        ASSERT_EQ(t.counter.value(), kOld);
        ASSERT_TRUE(boot.slots().install(packed({.sequence = 11, .security_version = kNew})).ok());
      }
      bool finished = false;
      {
        Trust t(flash);
        app::ImageBoot<float> boot(flash, kSlots, t.board());
        auto engine = std::make_unique<GuideEngine<float>>();
        const app::BootResult trial = boot.load(*engine);
        ASSERT_TRUE(trial.ok && trial.trial);
        flash.cut_power_after(cut, kind);
        (void)boot.confirm();
        finished = flash.powered();
      }
      flash.power_on();
      Trust t(flash);
      app::ImageBoot<float> boot(flash, kSlots, t.board());
      auto engine = std::make_unique<GuideEngine<float>>();
      const app::BootResult after = boot.load(*engine);
      ASSERT_TRUE(after.ok) << "cut " << cut << ": " << after.reason << " code " << after.code;
      const std::uint32_t running = boot.security_version();
      ASSERT_TRUE(running == kOld || running == kNew) << running;
      ASSERT_LE(t.counter.value(), running) << "cut " << cut;
      ASSERT_GE(t.counter.value(), kOld) << "cut " << cut;
      if (running == kNew) {
        ASSERT_FALSE(after.trial) << "the new image runs only once confirmed";
        ASSERT_EQ(t.counter.value(), kNew) << "cut " << cut << ": the boot finishes the raise";
        ++confirmed;
      } else {
        ++reverted;
      }
      ++cuts;
      if (finished) break;
    }
  }
  EXPECT_GT(reverted, 0) << "cuts before the confirm mark was whole";
  EXPECT_GT(confirmed, 0) << "cuts after it";
  std::printf("confirm with a counter raise that moves sectors: %d power cuts, %d reverted, %d confirmed\n", cuts,
              reverted, confirmed);
}

}  // namespace
}  // namespace pvg::test
