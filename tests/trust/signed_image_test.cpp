// Signed images (format 3) through the firmware validator under a board's trust policy
// (image/trust.hpp): signed by OpenSSL, verified by core. Each refusal has its reason:
// unsigned where a key is provisioned (93), a malformed signature section (94), a key the
// board does not hold (95), a signature that does not verify (96), a security version
// below the board's counter (97). Without keys an unsigned image passes as before and a
// signed one only has to be self-consistent.
#include <gtest/gtest.h>

#include <vector>

#include "pvg/image/validate.hpp"
#include "support/synthetic_image.hpp"
#include "test_keys.hpp"

namespace pvg::test {
namespace {

using image::Reason;

const TestKey& key_a() {
  static const TestKey k(0xA1);
  return k;
}
const TestKey& key_b() {
  static const TestKey k(0xB2);
  return k;
}

std::vector<std::uint8_t> signed_by(const TestKey& key, std::uint32_t security_version = 0, bool sign = true) {
  SyntheticImage img = make_synthetic();
  img.signed_image = true;
  img.security_version = security_version;
  img.signer = key.public_key();
  std::vector<std::uint8_t> bytes = img.encode();
  if (sign) key.sign_image(bytes);
  return bytes;
}

std::vector<std::uint8_t> unsigned_image() { return make_synthetic().encode(); }

image::ImageError check(const std::vector<std::uint8_t>& bytes, const keys::TrustedKeys* keys = nullptr,
                        std::uint32_t counter = 0) {
  return image::check_image<DefaultLimits>(bytes, image::LengthRule::exact, {keys, counter}).error;
}

std::size_t signature_at(const std::vector<std::uint8_t>& bytes) { return image::signed_bytes(bytes); }

TEST(SignedImage, LayoutIsTheUnsignedOnePlusTheSignatureSection) {
  const std::vector<std::uint8_t> u = unsigned_image(), s = signed_by(key_a(), 7);
  EXPECT_EQ(s.size(), u.size() + image::kSignatureBytes);
  EXPECT_EQ(u[4], image::kFormatVersion);
  EXPECT_EQ(s[4], image::kSignedFormatVersion);
  EXPECT_EQ(s[56], 7) << "security version at byte 56";
  // Everything but the version, the total size, the guides section's size and the
  // security version is the same bytes: the sections are the unsigned image's.
  for (std::size_t i = 0; i < u.size() - image::kTrailerBytes; ++i) {
    if (i == 4 || (i >= 8 && i < 12) || (i >= 52 && i < 60)) continue;
    ASSERT_EQ(u[i], s[i]) << "byte " << i;
  }
  const std::size_t at = signature_at(s);
  EXPECT_EQ(at, u.size() - image::kTrailerBytes);
  const keys::KeyId id = keys::key_id(key_a().public_key());
  EXPECT_TRUE(std::equal(id.begin(), id.end(), s.begin() + static_cast<std::ptrdiff_t>(at + 4)));
}

TEST(SignedImage, WithoutKeysUnsignedAndSelfConsistentSignedImagesPass) {
  EXPECT_EQ(check(unsigned_image()).reason, Reason::ok);
  EXPECT_EQ(check(signed_by(key_a())).reason, Reason::ok);
  EXPECT_EQ(check(signed_by(key_b(), 9)).reason, Reason::ok);
  const keys::TrustedKeys blank;  // a blank key area: the same
  EXPECT_EQ(check(unsigned_image(), &blank).reason, Reason::ok);
  // A key area with a MAC key only asks for no signature either.
  keys::TrustedKeys mac_only;
  mac_only.state = keys::KeyAreaState::provisioned;
  mac_only.has_mac_key = true;
  EXPECT_EQ(check(unsigned_image(), &mac_only).reason, Reason::ok);
}

TEST(SignedImage, AProvisionedBoardTakesOnlyImagesItsKeysSigned) {
  const keys::TrustedKeys board = trusting({&key_b(), &key_a()});
  EXPECT_EQ(check(signed_by(key_a()), &board).reason, Reason::ok);
  EXPECT_EQ(check(signed_by(key_b()), &board).reason, Reason::ok);
  const image::ImageError u = check(unsigned_image(), &board);
  EXPECT_EQ(u.reason, Reason::unsigned_image);
  EXPECT_EQ(u.offset, 4u) << "the format version";
  const keys::TrustedKeys only_b = trusting({&key_b()});
  const std::vector<std::uint8_t> by_a = signed_by(key_a());
  const image::ImageError foreign = check(by_a, &only_b);
  EXPECT_EQ(foreign.reason, Reason::unknown_signing_key);
  EXPECT_EQ(foreign.offset, signature_at(by_a) + 4) << "the key id";
}

TEST(SignedImage, ACorruptKeyAreaRefusesEveryImage) {
  keys::TrustedKeys corrupt;
  corrupt.state = keys::KeyAreaState::corrupt;
  EXPECT_EQ(check(unsigned_image(), &corrupt).reason, Reason::unsigned_image);
  EXPECT_EQ(check(signed_by(key_a()), &corrupt).reason, Reason::unknown_signing_key);
}

TEST(SignedImage, AnUnsignedSignatureSectionIsABadSignature) {
  const keys::TrustedKeys board = trusting({&key_a()});
  const std::vector<std::uint8_t> zero_signature = signed_by(key_a(), 0, false);
  EXPECT_EQ(check(zero_signature, &board).reason, Reason::bad_signature);
  EXPECT_EQ(check(zero_signature).reason, Reason::bad_signature) << "self-consistency without keys";
}

// Any change to a signed byte, resealed so the SHA-256 matches: the signature refuses it
// (past the framing fields, which their own checks refuse first).
TEST(SignedImage, EveryAlteredSignedByteIsRefused) {
  const keys::TrustedKeys board = trusting({&key_a()});
  const std::vector<std::uint8_t> good = signed_by(key_a(), 3);
  const std::size_t end = signature_at(good);
  int refused = 0;
  for (std::size_t i = 12; i < end; ++i) {
    std::vector<std::uint8_t> bad = good;
    bad[i] ^= 0x10;
    reseal(bad);
    const Reason got = check(bad, &board).reason;
    ASSERT_EQ(got, Reason::bad_signature) << "byte " << i;
    ASSERT_EQ(check(bad).reason, Reason::bad_signature) << "byte " << i << ", self-consistency";
    ++refused;
  }
  EXPECT_EQ(refused, static_cast<int>(end - 12));
}

TEST(SignedImage, EveryAlteredSignatureByteIsRefused) {
  const keys::TrustedKeys board = trusting({&key_a()});
  const std::vector<std::uint8_t> good = signed_by(key_a());
  const std::size_t sig = signature_at(good) + 44;
  for (std::size_t i = 0; i < 64; ++i) {
    std::vector<std::uint8_t> bad = good;
    bad[sig + i] ^= 0x01;
    reseal(bad);
    ASSERT_EQ(check(bad, &board).reason, Reason::bad_signature) << "signature byte " << i;
  }
}

TEST(SignedImage, AMalformedSignatureSectionIsRefused) {
  const keys::TrustedKeys board = trusting({&key_a()});
  const std::vector<std::uint8_t> good = signed_by(key_a());
  const std::size_t at = signature_at(good);
  std::vector<std::uint8_t> algorithm = good;
  algorithm[at] = 2;
  reseal(algorithm);
  EXPECT_EQ(check(algorithm, &board).reason, Reason::bad_signature_section);
  std::vector<std::uint8_t> reserved = good;
  reserved[at + 2] = 1;
  reseal(reserved);
  EXPECT_EQ(check(reserved, &board).reason, Reason::reserved_not_zero);
  std::vector<std::uint8_t> id = good;
  id[at + 5] ^= 1;
  reseal(id);
  EXPECT_EQ(check(id, &board).reason, Reason::bad_signature_section) << "the key id must be its key's";
  // Key a's signature with key b's key in the section: b is trusted, the signature is not b's.
  const keys::TrustedKeys both = trusting({&key_a(), &key_b()});
  std::vector<std::uint8_t> swapped = good;
  const keys::KeyId b_id = keys::key_id(key_b().public_key());
  std::copy(b_id.begin(), b_id.end(), swapped.begin() + static_cast<std::ptrdiff_t>(at + 4));
  std::copy(key_b().public_key().begin(), key_b().public_key().end(), swapped.begin() + static_cast<std::ptrdiff_t>(at + 12));
  reseal(swapped);
  EXPECT_EQ(check(swapped, &both).reason, Reason::bad_signature);
}

TEST(SignedImage, ASecurityVersionBelowTheCounterIsARollback) {
  const keys::TrustedKeys board = trusting({&key_a()});
  const std::vector<std::uint8_t> v3 = signed_by(key_a(), 3);
  EXPECT_EQ(check(v3, &board, 3).reason, Reason::ok);
  EXPECT_EQ(check(v3, &board, 2).reason, Reason::ok);
  const image::ImageError low = check(v3, &board, 4);
  EXPECT_EQ(low.reason, Reason::security_version_too_low);
  EXPECT_EQ(low.offset, 56u);
  EXPECT_EQ(check(v3, nullptr, 4).reason, Reason::security_version_too_low) << "a counter without keys";
  // An unsigned image's security version is 0.
  EXPECT_EQ(check(unsigned_image(), nullptr, 0).reason, Reason::ok);
  EXPECT_EQ(check(unsigned_image(), nullptr, 1).reason, Reason::security_version_too_low);
  // ... and its bytes 56..59 are reserved.
  std::vector<std::uint8_t> u = unsigned_image();
  u[56] = 1;
  reseal(u);
  const image::ImageError reserved = check(u);
  EXPECT_EQ(reserved.reason, Reason::reserved_not_zero);
  EXPECT_EQ(reserved.offset, 56u);
}

TEST(SignedImage, TheLargestSignedImageIsTheLargestAccepted) {
  using L = DefaultLimits;
  SyntheticImage img = make_synthetic({.guides = L::kMaxGuides, .gaussians = L::kMaxGaussians, .dof = L::kMaxDof});
  img.signed_image = true;
  img.signer = key_a().public_key();
  std::vector<std::uint8_t> bytes = img.encode();
  key_a().sign_image(bytes);
  EXPECT_EQ(bytes.size(), image::max_image_bytes<L>(image::kSignedFormatVersion));
  EXPECT_EQ(check(bytes).reason, Reason::ok);
  // The same size claimed by an unsigned header is beyond its version's largest image.
  const std::vector<std::uint8_t> u = make_synthetic({.guides = L::kMaxGuides, .gaussians = L::kMaxGaussians, .dof = L::kMaxDof}).encode();
  EXPECT_EQ(u.size(), image::max_image_bytes<L>(image::kFormatVersion));
}

TEST(SignedImage, LoadingASignedImageGivesItsSecurityVersion) {
  const keys::TrustedKeys board = trusting({&key_a()});
  const std::vector<std::uint8_t> bytes = signed_by(key_a(), 42);
  image::ImageModel<DefaultLimits> model;
  const image::ImageCheck c = image::load_image<DefaultLimits>(bytes, model, image::LengthRule::exact, {&board, 0});
  ASSERT_TRUE(c.ok()) << image::name(c.error.reason);
  EXPECT_TRUE(c.signed_image);
  EXPECT_EQ(c.signature.key_id, keys::key_id(key_a().public_key()));
  EXPECT_EQ(model.header.security_version, 42u);
  EXPECT_EQ(model.guide_count, 2);
}

}  // namespace
}  // namespace pvg::test
