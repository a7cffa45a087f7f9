// The bank-2 flash driver against tests/stm32g4's register MODEL of the flash interface
// (flash_model.hpp says what it follows of RM0440 and what it leaves out), and the A/B
// image slots on top of it through a power cut after every flash operation, with the
// part's ECC semantics: a torn double word reads as an error, not as a bit pattern.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <string>
#include <vector>

#include "flash_model.hpp"
#include "pvg/image/slots.hpp"
#include "support/synthetic_image.hpp"

namespace pvg::stm32g4 {
namespace {

using test::FlashModel;
using Driver = G4Flash<FlashModel>;

std::array<std::uint8_t, 16> pattern() {
  std::array<std::uint8_t, 16> p{};
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = static_cast<std::uint8_t>(0x10 + i);
  return p;
}

TEST(G4FlashOnModel, UnlocksErasesBank2AndProgramsDoubleWords) {
  FlashModel m;
  Driver f(m);
  ASSERT_EQ(f.erase_sector(5), hal::FlashStatus::ok);
  EXPECT_EQ(m.bank1_erases, 0);  // BKER set: never the bank the firmware runs from
  const auto p = pattern();
  ASSERT_EQ(f.program(5 * 2048 + 8, p), hal::FlashStatus::ok);
  std::array<std::uint8_t, 24> back{};
  ASSERT_EQ(f.read(5 * 2048, back), hal::FlashStatus::ok);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(back[static_cast<std::size_t>(i)], 0xFF);
  for (int i = 0; i < 16; ++i) EXPECT_EQ(back[static_cast<std::size_t>(8 + i)], p[static_cast<std::size_t>(i)]);
}

TEST(G4FlashOnModel, ProgrammingOverProgrammedCellsIsNotErasedAndChangesNothing) {
  FlashModel m;
  Driver f(m);
  ASSERT_EQ(f.erase_sector(0), hal::FlashStatus::ok);
  const auto p = pattern();
  ASSERT_EQ(f.program(0, p), hal::FlashStatus::ok);
  const std::array<std::uint8_t, 8> zeros{};
  EXPECT_EQ(f.program(0, zeros), hal::FlashStatus::not_erased);
  std::array<std::uint8_t, 8> back{};
  ASSERT_EQ(f.read(0, back), hal::FlashStatus::ok);
  EXPECT_EQ(back[0], p[0]);
}

TEST(G4FlashOnModel, RefusesWhatTheHardwareCannotDo) {
  FlashModel m;
  Driver f(m);
  const auto p = pattern();
  EXPECT_EQ(f.program(4, p), hal::FlashStatus::misaligned);  // not on a double word
  EXPECT_EQ(f.program(0, std::span(p).first(12)), hal::FlashStatus::misaligned);
  EXPECT_EQ(f.erase_sector(128), hal::FlashStatus::bad_sector);
  EXPECT_EQ(f.program(kBank2Geometry.size_bytes() - 8, p), hal::FlashStatus::out_of_range);
}

TEST(G4FlashOnModel, TheNonBlockingFormIsBusyUntilDoneAndReadsWait) {
  FlashModel m;
  m.busy_reads = 50;
  Driver f(m);
  ASSERT_EQ(f.start_erase(3, 0), hal::FlashStatus::ok);
  std::array<std::uint8_t, 8> back{};
  EXPECT_EQ(f.read(3 * 2048, back), hal::FlashStatus::busy);
  EXPECT_EQ(f.start_erase(4, 0), hal::FlashStatus::busy);
  int polls = 0;
  hal::FlashStatus s = hal::FlashStatus::busy;
  while ((s = f.poll_operation(0)) == hal::FlashStatus::busy) ++polls;
  EXPECT_EQ(s, hal::FlashStatus::ok);
  EXPECT_GE(polls, 40);
  const auto p = pattern();
  ASSERT_EQ(f.start_program(3 * 2048, p, 0), hal::FlashStatus::ok);  // two double words, one after the other
  while ((s = f.poll_operation(0)) == hal::FlashStatus::busy) {
  }
  EXPECT_EQ(s, hal::FlashStatus::ok);
  ASSERT_EQ(f.read(3 * 2048, back), hal::FlashStatus::ok);
  EXPECT_EQ(back[7], p[7]);
}

TEST(G4FlashOnModel, ATornDoubleWordReadsAsAHardwareFaultNotAsData) {
  FlashModel m;
  Driver f(m);
  ASSERT_EQ(f.erase_sector(0), hal::FlashStatus::ok);
  m.cut_power_after(m.operations() + 2);  // the second double word is cut off
  const auto p = pattern();
  (void)f.program(0, p);
  m.power_on();
  Driver after(m);
  std::array<std::uint8_t, 8> back{};
  EXPECT_EQ(after.read(0, back), hal::FlashStatus::ok);
  EXPECT_EQ(after.read(8, back), hal::FlashStatus::hardware_fault);
  EXPECT_TRUE(m.ecc_bad_at(8));
}

// ---- The A/B slots on bank 2, a power cut after every flash operation of an update.

using Slots = image::ImageSlots<DefaultLimits>;
using Model = image::ImageModel<DefaultLimits>;

std::vector<std::uint8_t> image_with(std::uint32_t sequence, int guides, int gaussians) {
  return pvg::test::make_synthetic({.guides = guides, .gaussians = gaussians, .dof = 7, .sequence = sequence,
                         .offset_m = 0.001f * static_cast<float>(sequence)})
      .encode();
}

TEST(G4FlashSlots, APowerCutAfterEveryOperationBootsTheOldImageOrTheNewOneNeverNothing) {
  const std::vector<std::uint8_t> running = image_with(2, 2, 3), update = image_with(3, 3, 3);
  const image::SlotLayout layout = image::split_in_halves(kBank2Geometry);
  auto prepared = [&] {
    FlashModel m;
    m.busy_reads = 0;
    Driver f(m);
    Slots slots(f, layout);
    Model model;
    (void)slots.boot(model);
    EXPECT_TRUE(slots.install(running).ok());
    return m;
  };
  FlashModel dry = prepared();
  const std::uint64_t before = dry.operations();
  {
    Driver f(dry);
    Slots slots(f, layout);
    Model model;
    ASSERT_TRUE(slots.boot(model).ok());
    ASSERT_TRUE(slots.install(update).ok());
  }
  const std::uint64_t operations = dry.operations() - before;
  std::printf("update on bank 2: %llu flash operations (erases and double words)\n",
              static_cast<unsigned long long>(operations));
  int old_boots = 0, new_boots = 0;
  for (const bool torn : {false, true}) {
    for (std::uint64_t cut = 1; cut <= operations; ++cut) {
      FlashModel m = prepared();
      {
        Driver f(m);
        Slots slots(f, layout);
        Model model;
        ASSERT_TRUE(slots.boot(model).ok());
        m.cut_power_after(m.operations() + cut, torn);
        (void)slots.install(update);
      }
      m.power_on();
      Driver f(m);
      Slots slots(f, layout);
      Model booted;
      const image::BootResult b = slots.boot(booted);
      const std::string where = std::string(torn ? "torn" : "clean") + " cut at operation " + std::to_string(cut) +
                                " of " + std::to_string(operations);
      ASSERT_TRUE(b.ok()) << where << ": nothing boots";
      ASSERT_TRUE(booted.header.sequence == 2 || booted.header.sequence == 3) << where;
      if (!torn && cut == operations) {
        EXPECT_EQ(booted.header.sequence, 3u) << where << ": the whole update must boot";
      }
      (booted.header.sequence == 3 ? new_boots : old_boots) += 1;
    }
  }
  EXPECT_GT(old_boots, 0);
  EXPECT_GT(new_boots, 0);
}

}  // namespace
}  // namespace pvg::stm32g4
