// SHA-256 against the FIPS 180-2 examples and NIST's short/long message vectors, and
// against OpenSSL on many lengths fed in random chunk sizes.
#include <openssl/evp.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "pvg/crypto/sha256.hpp"

namespace pvg::crypto {
namespace {

std::string hex(const Sha256Digest& d) {
  std::string s;
  char buf[3];
  for (const std::uint8_t b : d) {
    std::snprintf(buf, sizeof buf, "%02x", b);
    s += buf;
  }
  return s;
}

std::span<const std::uint8_t> bytes_of(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

Sha256Digest openssl_sha256(std::span<const std::uint8_t> data) {
  Sha256Digest d{};
  unsigned int len = 0;
  EXPECT_EQ(EVP_Digest(data.data(), data.size(), d.data(), &len, EVP_sha256(), nullptr), 1);
  EXPECT_EQ(len, d.size());
  return d;
}

TEST(Sha256, Fips180Examples) {
  // FIPS 180-2 appendix B.1 (one block), B.2 (two blocks), B.3 (one million 'a').
  EXPECT_EQ(hex(sha256(bytes_of("abc"))), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(hex(sha256(bytes_of("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"))),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  const std::string million(1000000, 'a');
  EXPECT_EQ(hex(sha256(bytes_of(million))), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, EmptyAndPaddingBoundaries) {
  EXPECT_EQ(hex(sha256({})), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  // NIST SHAVS-style long message (896 bits) from FIPS 180-4 examples.
  EXPECT_EQ(hex(sha256(bytes_of("abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmnoijklmnopjklmnopqklmno"
                                "pqrlmnopqrsmnopqrstnopqrstu"))),
            "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1");
}

TEST(Sha256, MatchesOpenSslForEveryLengthUpTo300AndChunking) {
  std::mt19937 rng(7);
  std::vector<std::uint8_t> data(300);
  for (auto& b : data) b = static_cast<std::uint8_t>(rng());
  for (std::size_t n = 0; n <= data.size(); ++n) {
    const std::span<const std::uint8_t> msg(data.data(), n);
    const Sha256Digest want = openssl_sha256(msg);
    ASSERT_EQ(sha256(msg), want) << "length " << n;
    // Same message in random pieces, zero-length pieces included.
    Sha256 h;
    std::size_t at = 0;
    while (at < n) {
      const std::size_t piece = std::min<std::size_t>(rng() % 70, n - at);
      h.update(msg.subspan(at, piece));
      at += piece;
    }
    ASSERT_EQ(h.finish(), want) << "length " << n << " in chunks";
  }
}

TEST(Sha256, MatchesOpenSslOnLargeRandomMessages) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<std::uint8_t> data(rng() % 20000);
    for (auto& b : data) b = static_cast<std::uint8_t>(rng());
    EXPECT_EQ(sha256(data), openssl_sha256(data)) << "trial " << trial << ", " << data.size() << " bytes";
  }
}

TEST(Sha256, FinishResetsForTheNextMessage) {
  Sha256 h;
  h.update(bytes_of("something else first"));
  (void)h.finish();
  h.update(bytes_of("abc"));
  EXPECT_EQ(hex(h.finish()), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

}  // namespace
}  // namespace pvg::crypto
