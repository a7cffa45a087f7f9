#include "pvg/crypto/ed25519.hpp"

#include "pvg/crypto/detail/scalar25519.hpp"

namespace pvg::crypto {
namespace {

constexpr std::size_t kHalf = kEd25519SignatureBytes / 2;  // R ‖ S, 32 bytes each

std::span<const std::uint8_t, kHalf> r_of(const std::array<std::uint8_t, kEd25519SignatureBytes>& sig) noexcept {
  return std::span<const std::uint8_t, kEd25519SignatureBytes>(sig).first<kHalf>();
}
std::span<const std::uint8_t, kHalf> s_of(const std::array<std::uint8_t, kEd25519SignatureBytes>& sig) noexcept {
  return std::span<const std::uint8_t, kEd25519SignatureBytes>(sig).last<kHalf>();
}

// y of an encoding (bit 255 cleared) below p = 2^255 − 19: the top 31 bytes are not all
// 0xFF (after masking), or the low byte is below 0xED.
bool y_is_canonical(std::span<const std::uint8_t, kHalf> encoding) noexcept {
  if ((encoding[31] & 0x7F) != 0x7F) return true;
  for (std::size_t i = 1; i < 31; ++i) {
    if (encoding[i] != 0xFF) return true;
  }
  return encoding[0] < 0xED;
}

}  // namespace

Ed25519Status Ed25519Verifier::begin(std::span<const std::uint8_t> public_key,
                                     std::span<const std::uint8_t> signature) noexcept {
  phase_ = Phase::idle;
  key_decoded_ = false;
  if (public_key.size() != kEd25519PublicKeyBytes) return Ed25519Status::wrong_key_length;
  if (signature.size() != kEd25519SignatureBytes) return Ed25519Status::wrong_signature_length;
  for (std::size_t i = 0; i < kEd25519SignatureBytes; ++i) signature_[i] = signature[i];
  if (!detail::scalar_is_canonical(s_of(signature_))) return Ed25519Status::non_canonical_s;
  if (!y_is_canonical(r_of(signature_))) return Ed25519Status::non_canonical_r;
  const auto key = public_key.first<kEd25519PublicKeyBytes>();
  if (!decoder_.start(key)) return Ed25519Status::bad_public_key;
  hash_.reset();
  hash_.update(r_of(signature_));
  hash_.update(key);
  phase_ = Phase::message;
  return Ed25519Status::ok;
}

Ed25519Status Ed25519Verifier::start(std::span<const std::uint8_t> public_key,
                                     std::span<const std::uint8_t> signature) noexcept {
  const Ed25519Status s = begin(public_key, signature);
  if (s != Ed25519Status::ok) return s;
  Ed25519Status d = Ed25519Status::pending;
  while (d == Ed25519Status::pending) d = step_decode();
  if (d != Ed25519Status::ok) return end(d);
  phase_ = Phase::message;
  return Ed25519Status::ok;
}

void Ed25519Verifier::update(std::span<const std::uint8_t> message_part) noexcept {
  if (phase_ == Phase::message) hash_.update(message_part);
}

// The key's square root by kSquaringsPerStep: pending, ok once decoded, or bad_public_key.
Ed25519Status Ed25519Verifier::step_decode() noexcept {
  if (!decoder_.step(kSquaringsPerStep)) return Ed25519Status::pending;
  if (!decoder_.ok()) return Ed25519Status::bad_public_key;
  key_ = decoder_.point();
  key_decoded_ = true;
  return Ed25519Status::ok;
}

Ed25519Status Ed25519Verifier::step() noexcept {
  switch (phase_) {
    case Phase::idle: return Ed25519Status::not_started;
    case Phase::message:
      phase_ = key_decoded_ ? Phase::reducing : Phase::decoding;
      return step();
    case Phase::decoding: {
      const Ed25519Status d = step_decode();
      if (d == Ed25519Status::ok) phase_ = Phase::reducing;
      return d == Ed25519Status::ok ? Ed25519Status::pending : d == Ed25519Status::pending ? d : end(d);
    }
    case Phase::reducing: {
      const Sha512Digest digest = hash_.finish();
      const detail::Scalar k = detail::scalar_reduce(digest);
      detail::Scalar s{};
      for (std::size_t i = 0; i < kHalf; ++i) s[i] = signature_[kHalf + i];
      mul_.start(s, k, key_);
      phase_ = Phase::multiplying;
      return Ed25519Status::pending;
    }
    case Phase::multiplying:
      if (mul_.step(kDigitsPerStep)) {
        inverse_.start(mul_.result().z, detail::FieldPower::invert);
        phase_ = Phase::inverting;
      }
      return Ed25519Status::pending;
    case Phase::inverting: {
      if (!inverse_.step(kSquaringsPerStep)) return Ed25519Status::pending;
      const detail::FieldBytes r_check = detail::encode_point(mul_.result(), inverse_.result());
      for (std::size_t i = 0; i < kHalf; ++i) {
        if (r_check[i] != signature_[i]) return end(Ed25519Status::bad_signature);
      }
      return end(Ed25519Status::ok);
    }
  }
  return end(Ed25519Status::not_started);
}

Ed25519Status Ed25519Verifier::finish() noexcept {
  Ed25519Status s = step();
  while (s == Ed25519Status::pending) s = step();
  return s;
}

Ed25519Status ed25519_verify(std::span<const std::uint8_t> public_key, std::span<const std::uint8_t> message,
                             std::span<const std::uint8_t> signature) noexcept {
  Ed25519Verifier verifier;
  const Ed25519Status started = verifier.start(public_key, signature);
  if (started != Ed25519Status::ok) return started;
  verifier.update(message);
  return verifier.finish();
}

}  // namespace pvg::crypto
