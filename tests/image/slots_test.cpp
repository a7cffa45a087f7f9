// A/B image slots over the simulated NOR flash: boot picks the newest valid committed
// image; updates go to the other slot; a power cut after any flash operation of an
// update, clean or torn, leaves the board booting the complete old or the complete new
// image, never neither and never a mix.
#include <gtest/gtest.h>

#include <filesystem>
#include <cstdio>
#include <random>
#include <unistd.h>

#include "image_test_util.hpp"
#include "pvg/image/slots.hpp"
#include "pvg/target_host/file_flash.hpp"
#include "pvg/target_host/simulated_nor_flash.hpp"
#include "support/synthetic_image.hpp"

namespace pvg::test {
namespace {

using image::ImageSlots;
using image::SlotState;
using image::UpdateStatus;
using target_host::FlashOperation;
using target_host::PowerCut;
using target_host::SimulatedNorFlash;

// 8 sectors of 512 B: two slots of 2 KiB, room for 1984-byte images.
constexpr hal::FlashGeometry kGeometry{.sector_size_bytes = 512, .sector_count = 8, .program_unit_bytes = 4};
using Slots = ImageSlots<DefaultLimits>;
using Model = image::ImageModel<DefaultLimits>;

std::vector<std::uint8_t> image_with(std::uint32_t sequence, int guides = 2, int gaussians = 3) {
  return make_synthetic({.guides = guides, .gaussians = gaussians, .dof = 7, .sequence = sequence,
                         .offset_m = 0.001f * static_cast<float>(sequence)})
      .encode();
}

// The model an image loads into, for comparison.
Model model_of(const std::vector<std::uint8_t>& bytes) {
  Model m;
  EXPECT_TRUE(image::load_image<DefaultLimits>(bytes, m).ok());
  return m;
}

// Compares what two models carry, float by float (memcmp would compare padding too).
bool same_model(const Model& a, const Model& b) {
  if (a.header.sequence != b.header.sequence || a.header.total_size != b.header.total_size ||
      a.guide_count != b.guide_count || a.chain.dof != b.chain.dof) {
    return false;
  }
  for (int j = 0; j < a.chain.dof; ++j) {
    const auto ra = image::joint_record(a.chain.joints[static_cast<std::size_t>(j)], a.joint_limits.joints[static_cast<std::size_t>(j)]);
    const auto rb = image::joint_record(b.chain.joints[static_cast<std::size_t>(j)], b.joint_limits.joints[static_cast<std::size_t>(j)]);
    if (std::memcmp(&ra, &rb, sizeof ra) != 0) return false;
  }
  const auto pa = image::params_record(a.params), pb = image::params_record(b.params);
  if (std::memcmp(&pa, &pb, sizeof pa) != 0) return false;
  for (int g = 0; g < a.guide_count; ++g) {
    const auto& ga = a.guides[static_cast<std::size_t>(g)];
    const auto& gb = b.guides[static_cast<std::size_t>(g)];
    if (ga.id != gb.id || ga.name != gb.name || ga.gmr.count != gb.gmr.count) return false;
    for (int e = 0; e < ga.gmr.count; ++e) {
      const auto ea = image::gaussian_record(ga.gmr.components[static_cast<std::size_t>(e)]);
      const auto eb = image::gaussian_record(gb.gmr.components[static_cast<std::size_t>(e)]);
      if (std::memcmp(&ea, &eb, sizeof ea) != 0) return false;
    }
  }
  return true;
}

// Writes an image in chunks of `chunk` bytes (as a CAN upload would).
image::UpdateResult upload(Slots& slots, const std::vector<std::uint8_t>& img, std::size_t chunk) {
  image::UpdateResult r = slots.begin_update(static_cast<std::uint32_t>(img.size()));
  for (std::size_t at = 0; r.ok() && at < img.size(); at += chunk) {
    r = slots.write(std::span<const std::uint8_t>(img).subspan(at, std::min(chunk, img.size() - at)));
  }
  if (r.ok()) r = slots.finish_update();
  return r;
}

TEST(ImageSlots, FreshFlashBootsNothing) {
  SimulatedNorFlash flash(kGeometry);
  Slots slots(flash, image::split_in_halves(kGeometry));
  ASSERT_TRUE(slots.layout_ok());
  EXPECT_EQ(slots.capacity_bytes(), 2048u - 192u);  // below the trial marks and the commit record
  Model m;
  const image::BootResult b = slots.boot(m);
  EXPECT_FALSE(b.ok());
  EXPECT_EQ(b.slots[0].state, SlotState::empty);
  EXPECT_EQ(b.slots[1].state, SlotState::empty);
}

TEST(ImageSlots, UpdatesAlternateAndBootRunsTheNewest) {
  SimulatedNorFlash flash(kGeometry);
  Slots slots(flash, image::split_in_halves(kGeometry));
  Model m;
  (void)slots.boot(m);
  for (std::uint32_t seq = 1; seq <= 4; ++seq) {
    const std::vector<std::uint8_t> img = image_with(seq);
    const image::UpdateResult r = slots.install(img);
    ASSERT_TRUE(r.ok()) << image::to_string(r.status);
    EXPECT_EQ(r.slot, seq % 2 == 1 ? 0 : 1) << "the update goes to the slot that is not running";
    const image::BootResult b = slots.boot(m);
    ASSERT_TRUE(b.ok());
    EXPECT_EQ(b.slot, r.slot);
    EXPECT_EQ(slots.running_trial(), seq > 1) << "an update over a running image boots as a trial";
    ASSERT_TRUE(slots.confirm().ok());
    EXPECT_EQ(slots.running_sequence(), seq);
    EXPECT_TRUE(same_model(m, model_of(img)));
    if (seq > 1) {
      EXPECT_EQ(b.slots[static_cast<std::size_t>(1 - b.slot)].state, SlotState::valid);
    }
  }
}

TEST(ImageSlots, RefusesAnImageThatIsNotNewerAndKeepsRunning) {
  SimulatedNorFlash flash(kGeometry);
  Slots slots(flash, image::split_in_halves(kGeometry));
  Model m;
  (void)slots.boot(m);
  ASSERT_TRUE(slots.install(image_with(5)).ok());
  ASSERT_TRUE(slots.boot(m).ok());
  const image::UpdateResult r = slots.install(image_with(5));
  EXPECT_EQ(r.status, UpdateStatus::not_newer);
  Model after;
  Slots reboot(flash, image::split_in_halves(kGeometry));
  const image::BootResult b = reboot.boot(after);
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(reboot.running_sequence(), 5u);
  EXPECT_EQ(b.slots[1].state, SlotState::empty) << "an image that was refused is never committed";
}

TEST(ImageSlots, RefusesAnInvalidImageWithTheValidatorsReason) {
  SimulatedNorFlash flash(kGeometry);
  Slots slots(flash, image::split_in_halves(kGeometry));
  Model m;
  (void)slots.boot(m);
  ASSERT_TRUE(slots.install(image_with(1)).ok());
  ASSERT_TRUE(slots.boot(m).ok());
  std::vector<std::uint8_t> bad = image_with(2);
  bad[700] ^= 0x01;
  const image::UpdateResult r = slots.install(bad);
  EXPECT_EQ(r.status, UpdateStatus::invalid_image);
  EXPECT_EQ(r.image.reason, image::Reason::hash_mismatch);
  Slots reboot(flash, image::split_in_halves(kGeometry));
  ASSERT_TRUE(reboot.boot(m).ok());
  EXPECT_EQ(reboot.running_sequence(), 1u);
}

TEST(ImageSlots, RefusesMisuse) {
  SimulatedNorFlash flash(kGeometry);
  Slots slots(flash, image::split_in_halves(kGeometry));
  const std::vector<std::uint8_t> img = image_with(1);
  EXPECT_EQ(slots.begin_update(static_cast<std::uint32_t>(img.size())).status, UpdateStatus::not_booted);
  Model m;
  (void)slots.boot(m);
  EXPECT_EQ(slots.write(img).status, UpdateStatus::no_update);
  EXPECT_EQ(slots.finish_update().status, UpdateStatus::no_update);
  EXPECT_EQ(slots.begin_update(95).status, UpdateStatus::bad_size);
  EXPECT_EQ(slots.begin_update(slots.capacity_bytes() + 1).status, UpdateStatus::bad_size);
  ASSERT_TRUE(slots.begin_update(static_cast<std::uint32_t>(img.size())).ok());
  EXPECT_EQ(slots.begin_update(static_cast<std::uint32_t>(img.size())).status, UpdateStatus::busy);
  ASSERT_TRUE(slots.write(std::span<const std::uint8_t>(img).first(100)).ok());
  EXPECT_EQ(slots.finish_update().status, UpdateStatus::incomplete);
  ASSERT_TRUE(slots.begin_update(static_cast<std::uint32_t>(img.size() - 1)).ok());
  EXPECT_EQ(slots.write(img).status, UpdateStatus::overrun);
  // Announced one byte short: the image as written is checked against the announced size.
  ASSERT_TRUE(slots.begin_update(static_cast<std::uint32_t>(img.size() + 4)).ok());
  ASSERT_TRUE(slots.write(img).ok());
  ASSERT_TRUE(slots.write(std::vector<std::uint8_t>(4, 0xFF)).ok());
  const image::UpdateResult padded = slots.finish_update();
  EXPECT_EQ(padded.status, UpdateStatus::invalid_image);
  EXPECT_EQ(padded.image.reason, image::Reason::trailing_bytes);
  EXPECT_FALSE(Slots(flash, {{0, 2}, 4}).layout_ok()) << "overlapping slots";
  EXPECT_FALSE(Slots(flash, {{0, 6}, 4}).layout_ok()) << "beyond the flash";
}

TEST(ImageSlots, AnyChunkingAndProgramUnitGiveTheSameImage) {
  const std::vector<std::uint8_t> img = image_with(3, 3, 3);
  for (const std::uint32_t unit : {1u, 4u, 8u, 16u, 64u}) {
    for (const std::size_t chunk : {1u, 3u, 7u, 61u, 64u, 500u, 4096u}) {
      hal::FlashGeometry g = kGeometry;
      g.program_unit_bytes = unit;
      SimulatedNorFlash flash(g);
      Slots slots(flash, image::split_in_halves(g));
      Model m;
      (void)slots.boot(m);
      const image::UpdateResult r = upload(slots, img, chunk);
      ASSERT_TRUE(r.ok()) << "unit " << unit << " chunk " << chunk << ": " << image::to_string(r.status) << " "
                          << hal::to_string(r.flash);
      EXPECT_TRUE(std::equal(img.begin(), img.end(), flash.contents().begin()));
      ASSERT_TRUE(slots.boot(m).ok());
      EXPECT_TRUE(same_model(m, model_of(img)));
    }
  }
}

TEST(ImageSlots, BitRotInTheNewestSlotFallsBackToTheOther) {
  SimulatedNorFlash flash(kGeometry);
  Slots slots(flash, image::split_in_halves(kGeometry));
  Model m;
  (void)slots.boot(m);
  const std::vector<std::uint8_t> old_image = image_with(1);
  ASSERT_TRUE(slots.install(old_image).ok());
  ASSERT_TRUE(slots.boot(m).ok());
  ASSERT_TRUE(slots.install(image_with(2)).ok());
  Model booted;
  Slots check(flash, image::split_in_halves(kGeometry));
  ASSERT_TRUE(check.boot(booted).ok());
  const int newest = check.running_slot();
  flash.flip_bits(static_cast<std::uint32_t>(newest) * 2048u + 900u, 0x04);
  Slots reboot(flash, image::split_in_halves(kGeometry));
  const image::BootResult b = reboot.boot(booted);
  ASSERT_TRUE(b.ok());
  EXPECT_NE(b.slot, newest);
  EXPECT_EQ(b.slots[static_cast<std::size_t>(newest)].state, SlotState::invalid_image);
  EXPECT_EQ(b.slots[static_cast<std::size_t>(newest)].image.reason, image::Reason::hash_mismatch);
}

TEST(ImageSlots, ACommitRecordForAnotherImageDoesNotCommit) {
  SimulatedNorFlash flash(kGeometry);
  Slots slots(flash, image::split_in_halves(kGeometry));
  Model m;
  (void)slots.boot(m);
  ASSERT_TRUE(slots.install(image_with(1)).ok());
  ASSERT_TRUE(slots.boot(m).ok());
  ASSERT_TRUE(slots.install(image_with(2)).ok());
  // Make slot 0's commit record a copy of slot 1's (bit flips, outside the NOR rules).
  const auto bytes = flash.contents();
  for (std::uint32_t i = 0; i < 64; ++i) {
    const std::uint8_t diff = static_cast<std::uint8_t>(bytes[1984 + i] ^ bytes[2048 + 1984 + i]);
    if (diff != 0) flash.flip_bits(1984 + i, diff);
  }
  Slots reboot(flash, image::split_in_halves(kGeometry));
  const image::BootResult b = reboot.boot(m);
  EXPECT_EQ(b.slots[0].state, SlotState::commit_mismatch);
  EXPECT_EQ(b.slot, 1);
}

// ---- Power cuts ----

// The flash with the update's starting point: the old image (sequence 2) running. With
// `both`, the slot the update will overwrite holds an even older valid image (sequence 1).
struct Start {
  bool both;
  bool ecc = false;  // the flash in ECC mode: a torn unit reads as hardware_fault (simulated_nor_flash.hpp)
  std::vector<std::uint8_t> running = image_with(2);
  std::vector<std::uint8_t> older = image_with(1, 2, 2);
  std::vector<std::uint8_t> update = image_with(3, 3, 3);  // larger: reaches the commit record's sector
};

std::unique_ptr<SimulatedNorFlash> prepare(const Start& s) {
  auto flash = std::make_unique<SimulatedNorFlash>(kGeometry);
  flash->set_ecc(s.ecc);
  Slots slots(*flash, image::split_in_halves(kGeometry));
  Model m;
  (void)slots.boot(m);
  if (s.both) {
    EXPECT_TRUE(slots.install(s.older).ok());  // slot 0
    EXPECT_TRUE(slots.boot(m).ok());
  }
  EXPECT_TRUE(slots.install(s.running).ok());  // slot 1 when both, else slot 0
  if (s.both) {  // a trial: boot it once and confirm it, as the app would
    EXPECT_TRUE(slots.boot(m).ok());
    EXPECT_TRUE(slots.confirm().ok());
  }
  return flash;
}

struct CutOutcome {
  std::uint64_t operations = 0;   // the update's flash operations
  std::uint64_t commit_op = 0;    // 1-based index of the commit record's program among them
};

CutOutcome dry_run(const Start& s, std::size_t chunk) {
  auto flash = prepare(s);
  Slots slots(*flash, image::split_in_halves(kGeometry));
  Model m;
  EXPECT_TRUE(slots.boot(m).ok());
  const std::size_t before = flash->log().size();
  const image::UpdateResult r = upload(slots, s.update, chunk);
  EXPECT_TRUE(r.ok()) << image::to_string(r.status);
  CutOutcome out;
  out.operations = flash->log().size() - before;
  const std::uint32_t commit_at = static_cast<std::uint32_t>(r.slot) * 2048u + 1984u;
  for (std::size_t k = before; k < flash->log().size(); ++k) {
    const FlashOperation& op = flash->log()[k];
    if (op.kind == FlashOperation::Kind::program && op.address == commit_at) out.commit_op = k - before + 1;
  }
  EXPECT_GT(out.commit_op, 0u);
  return out;
}

void cut_after_every_operation(bool both, std::size_t chunk, bool ecc = false) {
  const Start s{both, ecc};
  const Model old_model = model_of(s.running);
  const Model new_model = model_of(s.update);
  const CutOutcome plan = dry_run(s, chunk);
  std::printf("update: %llu flash operations, the commit record is operation %llu\n",
              static_cast<unsigned long long>(plan.operations), static_cast<unsigned long long>(plan.commit_op));
  int saw_old = 0, saw_new = 0;
  for (const PowerCut kind : {PowerCut::clean, PowerCut::torn}) {
    for (std::uint64_t cut = 1; cut <= plan.operations; ++cut) {
      auto flash = prepare(s);
      {
        Slots running(*flash, image::split_in_halves(kGeometry));
        Model in_use;
        ASSERT_TRUE(running.boot(in_use).ok());
        flash->cut_power_after(cut, kind);
        (void)upload(running, s.update, chunk);
        // The model in use was never touched by the update.
        ASSERT_TRUE(same_model(in_use, old_model));
      }
      flash->power_on();
      Slots rebooted(*flash, image::split_in_halves(kGeometry));
      Model booted;
      const image::BootResult b = rebooted.boot(booted);
      const bool committed = cut > plan.commit_op || (cut == plan.commit_op && kind == PowerCut::clean);
      const std::string where = std::string(kind == PowerCut::clean ? "clean" : "torn") + " cut after operation " +
                                std::to_string(cut) + " of " + std::to_string(plan.operations);
      ASSERT_TRUE(b.ok()) << where << ": no image boots";
      ASSERT_TRUE(same_model(booted, committed ? new_model : old_model))
          << where << ": booted sequence " << booted.header.sequence << ", expected " << (committed ? 3 : 2);
      (committed ? saw_new : saw_old) += 1;
    }
  }
  EXPECT_EQ(saw_old + saw_new, static_cast<int>(2 * plan.operations));
  EXPECT_GT(saw_old, 0);
  EXPECT_GT(saw_new, 0);
}

TEST(ImageSlotsPowerCut, AfterEveryOperationOneSlotInUse) { cut_after_every_operation(false, 64); }
TEST(ImageSlotsPowerCut, AfterEveryOperationBothSlotsInUse) { cut_after_every_operation(true, 64); }
TEST(ImageSlotsPowerCut, AfterEveryOperationOddChunks) { cut_after_every_operation(true, 37); }
// A part with ECC (the STM32G4's flash): a torn unit is not a bit pattern the validator
// rejects but a read error; the slots must treat it the same.
TEST(ImageSlotsPowerCut, AfterEveryOperationWithEcc) { cut_after_every_operation(true, 64, true); }

TEST(ImageSlotsPowerCut, TornCommitLeavesTheSlotUncommitted) {
  const Start s{false};
  const CutOutcome plan = dry_run(s, 64);
  auto flash = prepare(s);
  Slots slots(*flash, image::split_in_halves(kGeometry));
  Model m;
  ASSERT_TRUE(slots.boot(m).ok());
  flash->cut_power_after(plan.commit_op, PowerCut::torn);
  EXPECT_EQ(upload(slots, s.update, 64).status, UpdateStatus::flash_error);
  flash->power_on();
  Slots rebooted(*flash, image::split_in_halves(kGeometry));
  const image::BootResult b = rebooted.boot(m);
  EXPECT_EQ(b.slots[1].state, SlotState::uncommitted);
  EXPECT_EQ(rebooted.running_sequence(), 2u);
  // The image under the torn record is whole and valid; only the commit is missing.
  EXPECT_TRUE(image::check_image<DefaultLimits>(image::FlashSource(*flash, 2048, 1984), image::LengthRule::at_most).ok());
}

// Many updates in a row, each cut at a random point (or not at all): the board always
// boots the newest image whose commit record was whole.
TEST(ImageSlotsPowerCut, RandomUpdateSequences) {
  std::mt19937 rng(2024);
  SimulatedNorFlash flash(kGeometry);
  std::uint32_t expected_seq = 0;
  std::vector<std::uint8_t> expected_image;
  std::uint32_t next_seq = 1;
  for (int round = 0; round < 150; ++round) {
    Slots slots(flash, image::split_in_halves(kGeometry));
    Model m;
    const image::BootResult b = slots.boot(m);
    if (expected_seq == 0) {
      ASSERT_FALSE(b.ok()) << "round " << round;
    } else {
      ASSERT_TRUE(b.ok()) << "round " << round;
      ASSERT_TRUE(same_model(m, model_of(expected_image))) << "round " << round;
      ASSERT_TRUE(slots.confirm().ok()) << "round " << round;  // as the app does once it runs well
    }
    const std::vector<std::uint8_t> img =
        image_with(next_seq, 1 + static_cast<int>(rng() % 3), 1 + static_cast<int>(rng() % 3));
    ++next_seq;
    const bool cut = rng() % 4 != 0;
    const PowerCut kind = rng() % 2 == 0 ? PowerCut::clean : PowerCut::torn;
    const std::size_t before = flash.log().size();
    if (cut) flash.cut_power_after(1 + rng() % 60, kind);
    const image::UpdateResult r = upload(slots, img, 1 + rng() % 200);
    // Did the commit record's program run to its end?
    const std::uint32_t commit_at = static_cast<std::uint32_t>(r.slot) * 2048u + 1984u;
    bool committed = false;
    for (std::size_t k = before; k < flash.log().size(); ++k) {
      const FlashOperation& op = flash.log()[k];
      if (op.kind != FlashOperation::Kind::program || op.address != commit_at) continue;
      const bool last = k + 1 == flash.log().size();
      committed = !(last && !flash.powered() && kind == PowerCut::torn);
    }
    if (r.ok()) {
      EXPECT_TRUE(committed);
    }
    if (committed) {
      expected_seq = next_seq - 1;
      expected_image = img;
    }
    flash.power_on();
  }
}

// ---- Trial boot (test and confirm) ----

constexpr std::uint32_t kSlot1 = 2048;
constexpr std::uint32_t kCommitAt = 2048 - 64, kAttemptAt = 2048 - 128, kConfirmAt = 2048 - 192;  // within a slot

// Slot 0: the old image (sequence 2), installed on an empty board, so permanent. Slot 1:
// the update (sequence 3), installed while slot 0 ran, so a trial not booted yet.
struct TrialStart {
  std::vector<std::uint8_t> old_image = image_with(2);
  std::vector<std::uint8_t> update = image_with(3, 3, 3);
};

std::unique_ptr<SimulatedNorFlash> with_trial(const TrialStart& t) {
  auto flash = std::make_unique<SimulatedNorFlash>(kGeometry);
  Slots slots(*flash, image::split_in_halves(kGeometry));
  Model m;
  (void)slots.boot(m);
  EXPECT_TRUE(slots.install(t.old_image).ok());
  EXPECT_TRUE(slots.boot(m).ok());
  EXPECT_FALSE(slots.running_trial()) << "the first image on an empty board has nothing to fall back to";
  EXPECT_TRUE(slots.install(t.update).ok());
  return flash;
}

TEST(ImageSlotsTrial, ATrialRunsOnceAndRevertsUnlessConfirmed) {
  const TrialStart t;
  auto flash = with_trial(t);
  Model m;
  {
    Slots slots(*flash, image::split_in_halves(kGeometry));
    EXPECT_EQ(slots.inspect(1).trial, image::TrialState::pending);
    const image::BootResult b = slots.boot(m);
    ASSERT_EQ(b.slot, 1);
    EXPECT_TRUE(slots.running_trial());
    EXPECT_TRUE(same_model(m, model_of(t.update)));
    EXPECT_EQ(slots.inspect(1).state, SlotState::trial_failed) << "were it to restart now, it would not run again";
    EXPECT_EQ(slots.begin_update(1000).status, UpdateStatus::trial_pending) << "the fallback must stay";
  }  // restart without a confirm
  Slots slots(*flash, image::split_in_halves(kGeometry));
  const image::BootResult b = slots.boot(m);
  ASSERT_EQ(b.slot, 0);
  EXPECT_FALSE(slots.running_trial());
  EXPECT_EQ(b.slots[1].state, SlotState::trial_failed);
  EXPECT_EQ(b.slots[1].trial, image::TrialState::started);
  EXPECT_TRUE(same_model(m, model_of(t.old_image)));
  EXPECT_EQ(b.slots[0].trial, image::TrialState::permanent);
  // The next update goes over the failed trial, and is a trial in turn.
  const image::UpdateResult r = slots.install(image_with(4));
  ASSERT_TRUE(r.ok()) << image::to_string(r.status);
  EXPECT_EQ(r.slot, 1);
  EXPECT_EQ(slots.inspect(1).trial, image::TrialState::pending);
}

TEST(ImageSlotsTrial, AConfirmedTrialIsPermanent) {
  const TrialStart t;
  auto flash = with_trial(t);
  Model m;
  {
    Slots slots(*flash, image::split_in_halves(kGeometry));
    ASSERT_EQ(slots.boot(m).slot, 1);
    const std::size_t before = flash->log().size();
    ASSERT_TRUE(slots.confirm().ok());
    EXPECT_EQ(flash->log().size() - before, 3u) << "reads the commit record, programs the mark, reads it back";
    EXPECT_FALSE(slots.running_trial());
    EXPECT_TRUE(slots.confirm().ok()) << "confirming a permanent image does nothing";
    EXPECT_EQ(flash->log().size() - before, 3u);
  }
  for (int restart = 0; restart < 2; ++restart) {
    Slots slots(*flash, image::split_in_halves(kGeometry));
    const image::BootResult b = slots.boot(m);
    ASSERT_EQ(b.slot, 1);
    EXPECT_FALSE(slots.running_trial());
    EXPECT_EQ(b.slots[1].trial, image::TrialState::permanent);
    EXPECT_TRUE(same_model(m, model_of(t.update)));
  }
}

// A mark names its image: a confirm mark left from another image does not confirm this one.
TEST(ImageSlotsTrial, AConfirmMarkForAnotherImageDoesNotConfirm) {
  const TrialStart t;
  auto flash = with_trial(t);
  Model m;
  {
    Slots slots(*flash, image::split_in_halves(kGeometry));
    ASSERT_EQ(slots.boot(m).slot, 1);
  }
  // A confirm mark as it would be for the same size and sequence but another hash.
  std::array<std::uint8_t, image::kCommitRecordBytes> record{};
  ASSERT_EQ(flash->read(kSlot1 + kCommitAt, record), hal::FlashStatus::ok);
  image::CommitRecord rec;
  wire::decode(std::span<const std::uint8_t>(record), rec);
  rec.magic = image::kConfirmMagic;
  rec.image_sha256[0] ^= 1;
  wire::encode(rec, std::span<std::uint8_t>(record));
  ASSERT_EQ(flash->program(kSlot1 + kConfirmAt, record), hal::FlashStatus::ok);
  Slots slots(*flash, image::split_in_halves(kGeometry));
  EXPECT_EQ(slots.boot(m).slot, 0);
}

// Slots written before trials existed (a permanent record, an image reaching into what are
// now the mark areas) still boot.
TEST(ImageSlotsTrial, ARecordFromBeforeTrialsStillBoots) {
  const std::vector<std::uint8_t> big = image_with(5, 2, 5);  // longer than the new capacity
  ASSERT_GT(big.size(), 2048u - 192u);
  ASSERT_LE(big.size(), 2048u - 64u);
  SimulatedNorFlash flash(kGeometry);
  std::vector<std::uint8_t> padded = big;
  padded.resize((big.size() + 3) / 4 * 4, 0xFF);
  ASSERT_EQ(flash.program(0, padded), hal::FlashStatus::ok);
  image::CommitRecord rec;
  rec.total_size = static_cast<std::uint32_t>(big.size());
  rec.sequence = 5;
  std::copy(big.end() - 32, big.end(), rec.image_sha256.begin());
  std::array<std::uint8_t, image::kCommitRecordBytes> record{};
  wire::encode(rec, std::span<std::uint8_t>(record));
  ASSERT_EQ(flash.program(kCommitAt, record), hal::FlashStatus::ok);
  Slots slots(flash, image::split_in_halves(kGeometry));
  Model m;
  const image::BootResult b = slots.boot(m);
  ASSERT_EQ(b.slot, 0) << image::to_string(b.slots[0].state);
  EXPECT_FALSE(slots.running_trial());
  EXPECT_TRUE(same_model(m, model_of(big)));
}

// A power cut after every flash operation of the trial's boot (its scan, the attempt mark,
// the load) and of its confirm, clean and torn: the next boot runs the trial again (the
// cut came before its attempt mark), the old image (the trial started, its confirm not
// whole) or the confirmed update for good, and never nothing.
TEST(ImageSlotsTrialPowerCut, AfterEveryOperationOfTheTrialBootAndTheConfirm) {
  const TrialStart t;
  const Model old_model = model_of(t.old_image), new_model = model_of(t.update);
  std::uint64_t operations = 0, attempt_op = 0, confirm_op = 0;
  {
    auto flash = with_trial(t);
    const std::size_t before = flash->log().size();
    Slots slots(*flash, image::split_in_halves(kGeometry));
    Model m;
    ASSERT_EQ(slots.boot(m).slot, 1);
    ASSERT_TRUE(slots.confirm().ok());
    operations = flash->log().size() - before;
    for (std::size_t k = before; k < flash->log().size(); ++k) {
      const FlashOperation& op = flash->log()[k];
      if (op.kind != FlashOperation::Kind::program) continue;
      if (op.address == kSlot1 + kAttemptAt) attempt_op = k - before + 1;
      if (op.address == kSlot1 + kConfirmAt) confirm_op = k - before + 1;
    }
  }
  ASSERT_GT(attempt_op, 0u);
  ASSERT_GT(confirm_op, attempt_op);
  std::printf("trial boot + confirm: %llu flash operations, the attempt mark is operation %llu, the confirm %llu\n",
              static_cast<unsigned long long>(operations), static_cast<unsigned long long>(attempt_op),
              static_cast<unsigned long long>(confirm_op));
  int again = 0, reverted = 0, confirmed = 0;
  for (const PowerCut kind : {PowerCut::clean, PowerCut::torn}) {
    for (std::uint64_t cut = 1; cut <= operations; ++cut) {
      auto flash = with_trial(t);
      {
        Slots slots(*flash, image::split_in_halves(kGeometry));
        Model m;
        flash->cut_power_after(cut, kind);
        (void)slots.boot(m);
        (void)slots.confirm();
      }
      flash->power_on();
      const std::string where = std::string(kind == PowerCut::clean ? "clean" : "torn") + " cut after operation " +
                                std::to_string(cut) + " of " + std::to_string(operations);
      const bool marked = cut >= attempt_op;
      const bool whole_confirm = cut > confirm_op || (cut == confirm_op && kind == PowerCut::clean);
      for (int restart = 0; restart < 2; ++restart) {  // and the verdict holds at the restart after
        Slots slots(*flash, image::split_in_halves(kGeometry));
        Model m;
        const image::BootResult b = slots.boot(m);
        ASSERT_TRUE(b.ok()) << where << ": no image boots";
        if (whole_confirm) {
          ASSERT_EQ(b.slot, 1) << where;
          ASSERT_FALSE(slots.running_trial()) << where;
          ASSERT_TRUE(same_model(m, new_model)) << where;
        } else if (marked || restart > 0) {  // the reboot before this one started the trial
          ASSERT_EQ(b.slot, 0) << where;
          ASSERT_EQ(b.slots[1].state, SlotState::trial_failed) << where;
          ASSERT_TRUE(same_model(m, old_model)) << where;
        } else {
          ASSERT_EQ(b.slot, 1) << where << ": the trial never started, so it runs now";
          ASSERT_TRUE(slots.running_trial()) << where;
          ASSERT_TRUE(same_model(m, new_model)) << where;
        }
        if (restart == 0) (whole_confirm ? confirmed : marked ? reverted : again) += 1;
      }
    }
  }
  EXPECT_GT(again, 0);
  EXPECT_GT(reverted, 0);
  EXPECT_GT(confirmed, 0);
}

TEST(ImageSlots, FileFlashKeepsTheImagesAcrossRestarts) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("pvg-slots." + std::to_string(::getpid()) + ".flash")).string();
  std::filesystem::remove(path);
  const std::vector<std::uint8_t> img = image_with(7);
  std::string error;
  {
    auto flash = target_host::FileFlash::open(path, kGeometry, error);
    ASSERT_TRUE(flash) << error;
    Slots slots(*flash, image::split_in_halves(kGeometry));
    Model m;
    (void)slots.boot(m);
    ASSERT_TRUE(slots.install(img).ok());
  }
  auto flash = target_host::FileFlash::open(path, kGeometry, error);
  ASSERT_TRUE(flash) << error;
  Slots slots(*flash, image::split_in_halves(kGeometry));
  Model m;
  ASSERT_TRUE(slots.boot(m).ok());
  EXPECT_TRUE(same_model(m, model_of(img)));
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace pvg::test
