// The board's key area (core/include/pvg/keys/key_area.hpp) on the simulated NOR flash:
// it reads back what was provisioned, is written once (another key area, or a torn one,
// is refused and nothing is written), a damaged area reads as corrupt (the validator then
// refuses every image), and a power cut at any step of provisioning leaves either the
// blank area or the whole record, or a torn one that fails closed — never other keys.
#include <gtest/gtest.h>

#include "pvg/keys/key_area.hpp"
#include "pvg/target_host/simulated_nor_flash.hpp"
#include "test_keys.hpp"

namespace pvg::test {
namespace {

using keys::KeyAreaState;
using keys::KeyAreaStatus;
using target_host::PowerCut;
using target_host::SimulatedNorFlash;

constexpr hal::FlashGeometry kGeometry{.sector_size_bytes = 1024, .sector_count = 2, .program_unit_bytes = 8};
constexpr std::uint32_t kAt = 1024;  // the area: the second sector's start

keys::TrustedKeys two_keys_and_mac() {
  const TestKey a(1), b(2);
  keys::TrustedKeys t = trusting({&a, &b});
  t.has_mac_key = true;
  t.mac_key.fill(0x3C);
  return t;
}

TEST(KeyArea, BlankReadsAsNothingProvisionedAndNeedsNoSignature) {
  SimulatedNorFlash flash(kGeometry);
  keys::TrustedKeys t;
  ASSERT_EQ(keys::read_key_area(flash, kAt, t), KeyAreaStatus::ok);
  EXPECT_EQ(t.state, KeyAreaState::blank);
  EXPECT_FALSE(t.require_signature());
}

TEST(KeyArea, ProvisionedOnceReadsBackAndIsNeverWrittenAgain) {
  SimulatedNorFlash flash(kGeometry);
  const keys::TrustedKeys want = two_keys_and_mac();
  ASSERT_EQ(keys::provision_key_area(flash, kAt, want), KeyAreaStatus::ok);
  keys::TrustedKeys got;
  ASSERT_EQ(keys::read_key_area(flash, kAt, got), KeyAreaStatus::ok);
  EXPECT_EQ(got.state, KeyAreaState::provisioned);
  EXPECT_EQ(got.key_count, 2);
  EXPECT_EQ(got.keys[0], want.keys[0]);
  EXPECT_EQ(got.keys[1], want.keys[1]);
  EXPECT_TRUE(got.has_mac_key);
  EXPECT_EQ(got.mac_key, want.mac_key);
  EXPECT_TRUE(got.require_signature());
  EXPECT_NE(got.find(want.keys[1]), nullptr);
  EXPECT_EQ(got.find(TestKey(3).public_key()), nullptr);

  const std::uint64_t ops = flash.operation_count();
  EXPECT_EQ(keys::provision_key_area(flash, kAt, want), KeyAreaStatus::ok) << "the same keys again: a no-op";
  const TestKey other(3);
  EXPECT_EQ(keys::provision_key_area(flash, kAt, trusting({&other})), KeyAreaStatus::already_provisioned);
  keys::TrustedKeys reordered = want;
  std::swap(reordered.keys[0], reordered.keys[1]);
  EXPECT_EQ(keys::provision_key_area(flash, kAt, reordered), KeyAreaStatus::already_provisioned);
  for (std::size_t k = ops; k < flash.log().size(); ++k) {
    EXPECT_EQ(flash.log()[k].kind, target_host::FlashOperation::Kind::read) << "operation " << k + 1;
  }
}

TEST(KeyArea, RefusesWhatItCannotHold) {
  SimulatedNorFlash flash(kGeometry);
  const TestKey a(1);
  keys::TrustedKeys twice = trusting({&a, &a});
  EXPECT_EQ(keys::provision_key_area(flash, kAt, twice), KeyAreaStatus::bad_content);
  keys::TrustedKeys five = trusting({&a});
  five.key_count = 5;
  EXPECT_EQ(keys::provision_key_area(flash, kAt, five), KeyAreaStatus::bad_content);
  EXPECT_EQ(keys::provision_key_area(flash, kAt, keys::TrustedKeys{}), KeyAreaStatus::bad_content) << "nothing";
  keys::TrustedKeys blank;
  ASSERT_EQ(keys::read_key_area(flash, kAt, blank), KeyAreaStatus::ok);
  EXPECT_EQ(blank.state, KeyAreaState::blank) << "nothing was written";
  EXPECT_EQ(keys::provision_key_area(flash, 4, trusting({&a})), KeyAreaStatus::bad_address);
  EXPECT_EQ(keys::provision_key_area(flash, 2048 - 128, trusting({&a})), KeyAreaStatus::bad_address);
}

TEST(KeyArea, EveryFlippedBitReadsAsCorruptAndFailsClosed) {
  std::array<std::uint8_t, keys::kKeyAreaBytes> rec{};
  ASSERT_EQ(keys::encode_key_area(two_keys_and_mac(), rec), KeyAreaStatus::ok);
  ASSERT_EQ(keys::decode_key_area(rec).state, KeyAreaState::provisioned);
  for (std::size_t i = 0; i < rec.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      rec[i] ^= static_cast<std::uint8_t>(1u << bit);
      const keys::TrustedKeys t = keys::decode_key_area(rec);
      ASSERT_EQ(t.state, KeyAreaState::corrupt) << "byte " << i << " bit " << bit;
      ASSERT_TRUE(t.require_signature());
      ASSERT_EQ(t.find(two_keys_and_mac().keys[0]), nullptr) << "a corrupt area trusts no key";
      rec[i] ^= static_cast<std::uint8_t>(1u << bit);
    }
  }
}

TEST(KeyArea, ACorruptAreaIsNeverWrittenAgain) {
  SimulatedNorFlash flash(kGeometry);
  std::array<std::uint8_t, 8> junk{};
  junk.fill(0x00);
  ASSERT_EQ(flash.program(kAt + 64, junk), hal::FlashStatus::ok);
  EXPECT_EQ(keys::provision_key_area(flash, kAt, two_keys_and_mac()), KeyAreaStatus::corrupt);
}

// A cut after each flash operation of provisioning, clean or tearing it: what boots next
// is the blank area (cut before the program), the whole record, or a torn one read as
// corrupt — and a second provisioning of other keys never succeeds once the program began.
TEST(KeyArea, APowerCutAtAnyStepLeavesBlankWholeOrCorrupt) {
  const keys::TrustedKeys want = two_keys_and_mac();
  int whole = 0, torn = 0, blank = 0;
  for (const PowerCut kind : {PowerCut::clean, PowerCut::torn}) {
    for (std::uint64_t cut = 1;; ++cut) {
      SimulatedNorFlash flash(kGeometry);
      flash.cut_power_after(cut, kind);
      const KeyAreaStatus s = keys::provision_key_area(flash, kAt, want);
      const bool finished = flash.powered();
      flash.power_on();
      keys::TrustedKeys got;
      ASSERT_EQ(keys::read_key_area(flash, kAt, got), KeyAreaStatus::ok);
      if (got.state == KeyAreaState::provisioned) {
        EXPECT_EQ(got.keys[0], want.keys[0]);
        ++whole;
      } else if (got.state == KeyAreaState::corrupt) {
        EXPECT_TRUE(got.require_signature()) << "fails closed";
        ++torn;
      } else {
        ++blank;
        EXPECT_EQ(keys::provision_key_area(flash, kAt, want), KeyAreaStatus::ok) << "blank: provisioning may run again";
      }
      const TestKey other(9);
      if (got.state != KeyAreaState::blank) {
        EXPECT_NE(keys::provision_key_area(flash, kAt, trusting({&other})), KeyAreaStatus::ok) << "cut " << cut;
      }
      if (finished) {
        EXPECT_EQ(s, KeyAreaStatus::ok);
        break;
      }
    }
  }
  EXPECT_GT(whole, 0);
  EXPECT_GT(torn, 0) << "a torn program of the record was exercised";
  EXPECT_GT(blank, 0);
}

}  // namespace
}  // namespace pvg::test
