// Every single-bit flip of a representative image (2 guides × 3 Gaussians, 7 joints) is
// rejected, and so is every truncation, each with the reason the documented check order
// predicts: framing fields by their own checks, everything else by the SHA-256.
#include <gtest/gtest.h>

#include "image_test_util.hpp"
#include "support/synthetic_image.hpp"

namespace pvg::test {
namespace {

using image::Reason;

std::vector<std::uint8_t> representative() {
  return make_synthetic({.guides = 2, .gaussians = 3, .dof = 7}).encode();
}

// What the validator must say about an image whose total_size field reads `total`
// while `available` bytes are there (exact length rule).
Reason total_size_verdict(std::uint32_t total, std::size_t available) {
  if (total < image::kMinImageBytes) return Reason::total_size_too_small;
  if (total > image::max_image_bytes<DefaultLimits>(image::kFormatVersion)) return Reason::image_too_large;
  if (total > available) return Reason::truncated;
  if (total < available) return Reason::trailing_bytes;
  return Reason::hash_mismatch;  // unreachable for a flipped bit: the value changed
}

Reason expected_for_flip(std::size_t byte, const std::vector<std::uint8_t>& flipped) {
  if (byte < 4) return Reason::bad_magic;
  // Version 2 → 3 (bit 0 of byte 4) is the signed format: read on, the hash refuses it.
  if (byte < 6) return get_le<std::uint16_t>(flipped, 4) == image::kSignedFormatVersion ? Reason::hash_mismatch
                                                                                        : Reason::unsupported_version;
  if (byte < 8) return Reason::bad_header_size;
  if (byte < 12) return total_size_verdict(get_le<std::uint32_t>(flipped, 8), flipped.size());
  return Reason::hash_mismatch;  // every other byte is only believed once the hash matches
}

TEST(ImageCorruption, TheRepresentativeImageIsValid) {
  const std::vector<std::uint8_t> image = representative();
  EXPECT_EQ(image.size(), 64u + 64 + 7 * 112 + 100 + 2 * (36 + 3 * 76) + 32);
  EXPECT_EQ(reason_of(image), Reason::ok);
}

TEST(ImageCorruption, EverySingleBitFlipIsRejectedWithTheExpectedReason) {
  std::vector<std::uint8_t> image = representative();
  std::size_t flips = 0;
  for (std::size_t byte = 0; byte < image.size(); ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      const auto mask = static_cast<std::uint8_t>(1u << bit);
      image[byte] ^= mask;
      const Reason expected = expected_for_flip(byte, image);
      const image::ImageCheck got = image::check_image<DefaultLimits>(image);
      image[byte] ^= mask;
      ASSERT_EQ(got.error.reason, expected)
          << "byte " << byte << " bit " << bit << ": " << describe(got.error) << ", expected "
          << image::name(expected);
      ++flips;
    }
  }
  EXPECT_EQ(flips, 8 * image.size());
  EXPECT_EQ(reason_of(image), Reason::ok);  // restored
}

TEST(ImageCorruption, EveryTruncationIsRejected) {
  const std::vector<std::uint8_t> image = representative();
  for (std::size_t length = 0; length < image.size(); ++length) {
    const std::span<const std::uint8_t> cut(image.data(), length);
    const Reason expected = length < image::kHeaderBytes ? Reason::truncated_header : Reason::truncated;
    const image::ImageCheck got = image::check_image<DefaultLimits>(cut);
    ASSERT_EQ(got.error.reason, expected) << "length " << length << ": " << describe(got.error);
    // Also where the image may be followed by more bytes (a flash slot): still truncated.
    ASSERT_EQ(reason_of(cut, image::LengthRule::at_most), expected) << "length " << length;
  }
}

TEST(ImageCorruption, TrailingBytesAreRefusedInFilesAndAllowedInSlots) {
  std::vector<std::uint8_t> image = representative();
  image.push_back(0xFF);
  EXPECT_EQ(reason_of(image), Reason::trailing_bytes);
  EXPECT_EQ(reason_of(image, image::LengthRule::at_most), Reason::ok);
}

TEST(ImageCorruption, ByteSwapsAndZeroedBlocksAreRejected) {
  // Damage that keeps every byte's value plausible: swapping two Gaussians, or a
  // 64-byte block zeroed as by a bad flash page.
  std::vector<std::uint8_t> image = representative();
  const std::size_t first_gaussian = 64 + 64 + 7 * 76 + 100 + 36;
  std::vector<std::uint8_t> swapped = image;
  std::swap_ranges(swapped.begin() + static_cast<std::ptrdiff_t>(first_gaussian),
                   swapped.begin() + static_cast<std::ptrdiff_t>(first_gaussian + 76),
                   swapped.begin() + static_cast<std::ptrdiff_t>(first_gaussian + 76));
  EXPECT_EQ(reason_of(swapped), Reason::hash_mismatch);
  for (std::size_t at = 64; at + 64 <= image.size(); at += 64) {
    std::vector<std::uint8_t> zeroed = image;
    std::fill_n(zeroed.begin() + static_cast<std::ptrdiff_t>(at), 64, 0);
    EXPECT_EQ(reason_of(zeroed), Reason::hash_mismatch) << "block at " << at;
  }
}

}  // namespace
}  // namespace pvg::test
