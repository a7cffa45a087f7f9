// Ed25519 keys for the trust tests, made and used by OpenSSL (the signer the host tools
// use), so the board's verifier is checked against an independent implementation.
#pragma once

#include <openssl/evp.h>

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <vector>

#include "pvg/image/encode.hpp"
#include "pvg/keys/key_area.hpp"

namespace pvg::test {

class TestKey {
 public:
  // A key from a fixed 32-byte seed, so every run signs the same bytes.
  explicit TestKey(std::uint8_t seed_byte) {
    seed_.fill(seed_byte);
    key_.reset(EVP_PKEY_new_raw_private_key(EVP_PKEY_ED25519, nullptr, seed_.data(), seed_.size()));
    std::size_t n = public_key_.size();
    if (!key_ || EVP_PKEY_get_raw_public_key(key_.get(), public_key_.data(), &n) != 1) {
      throw std::runtime_error("OpenSSL: no Ed25519 key");
    }
  }
  const keys::PublicKey& public_key() const { return public_key_; }

  std::array<std::uint8_t, 64> sign(std::span<const std::uint8_t> message) const {
    std::array<std::uint8_t, 64> sig{};
    std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> ctx(EVP_MD_CTX_new(), &EVP_MD_CTX_free);
    std::size_t n = sig.size();
    if (EVP_DigestSignInit(ctx.get(), nullptr, nullptr, nullptr, key_.get()) != 1 ||
        EVP_DigestSign(ctx.get(), sig.data(), &n, message.data(), message.size()) != 1) {
      throw std::runtime_error("OpenSSL: signing failed");
    }
    return sig;
  }

  // Signs an image encoded with this key as its signer (image::ImageRecords::signer).
  void sign_image(std::vector<std::uint8_t>& image) const {
    const std::array<std::uint8_t, 64> sig = sign(std::span<const std::uint8_t>(image.data(), image::signed_bytes(image)));
    if (!image::sign_image(image, sig)) throw std::runtime_error("not a signed image");
  }

 private:
  struct Free {
    void operator()(EVP_PKEY* p) const { EVP_PKEY_free(p); }
  };
  std::array<std::uint8_t, 32> seed_{};
  std::unique_ptr<EVP_PKEY, Free> key_;
  keys::PublicKey public_key_{};
};

inline keys::TrustedKeys trusting(std::initializer_list<const TestKey*> ks) {
  keys::TrustedKeys t;
  t.state = keys::KeyAreaState::provisioned;
  for (const TestKey* k : ks) t.keys[t.key_count++] = k->public_key();
  return t;
}

}  // namespace pvg::test
