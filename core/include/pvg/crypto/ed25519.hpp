// Ed25519 signature verification (RFC 8032 §5.1.7), allocation-free, for signed images:
// the message may be streamed in chunks of any size, straight out of flash.
//
// Which equation. This verifier is *cofactorless*: it accepts when
// encode([S]B − [k]A) equals the 32 bytes R of the signature, byte for byte, which is
// the check RFC 8032 calls sufficient ([S]B = R + [k]A) together with its decoding
// rules for R (a non-canonical R can never equal an encoding). Chosen because:
//   - it is the check OpenSSL's verifier makes (R recomputed, compared byte for byte),
//     and OpenSSL signs our images, so host and board give the same verdict on every
//     signature, including ones crafted around small-order components;
//   - with it every case of Wycheproof's ed25519_test.json gets its expected verdict
//     (tests/crypto: 88 valid accepted, 63 invalid refused);
//   - R is never decoded, which saves a square root.
// A cofactored verifier ([8][S]B = [8]R + [8][k]A, R decoded by §5.1.3) accepts a
// superset: signatures whose R or A carry a small-order (torsion) component that a
// cofactorless one refuses. Wycheproof's file does not tell the two apart: a cofactored
// variant of this code, run once over its 151 cases, also gave every expected verdict.
// Only a signer who holds the private key, or picks a weak public key, can make such
// signatures, and images are signed by our own host, so the choice decides nothing
// here beyond agreeing with OpenSSL.
//
// Checks, each with its own reason: key and signature lengths; S < L (malleability,
// §5.1.7 and §8.4); R's y below p; A decodes to a curve point with its y below p
// (§5.1.3); the equation. Small-order public keys are not refused (RFC 8032 does not
// ask for it); a key is trusted because it was provisioned, not because of its order.
//
// Timing. Verification handles no secret: the key, the message and the signature
// are public, so the code branches and indexes tables on them (wNAF digits, early
// returns) and is not constant time. Signing would need constant time wherever the
// secret scalar or the nonce r touch the computation: the base-point multiplications
// [r]B and [a]B (fixed windows, table lookups by masked selection, no early start),
// the scalar arithmetic mod L (r, k·a + r), and the SHA-512 of the secret key's
// halves. The field arithmetic itself (field25519) has no data-dependent branches.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "pvg/crypto/detail/edwards25519.hpp"
#include "pvg/crypto/sha512.hpp"

namespace pvg::crypto {

inline constexpr std::size_t kEd25519PublicKeyBytes = 32;
inline constexpr std::size_t kEd25519SignatureBytes = 64;

enum class Ed25519Status : std::uint8_t {
  ok = 0,
  wrong_key_length,        // the public key is not 32 bytes
  wrong_signature_length,  // the signature is not 64 bytes (truncated, or with bytes appended)
  bad_public_key,          // the key's y is not below p, or (x, y) is not on the curve (§5.1.3)
  non_canonical_r,         // the signature's R has y ≥ p: not an encoding (§5.1.3)
  non_canonical_s,         // the signature's S ≥ L: a malleated signature (§5.1.7, §8.4)
  bad_signature,           // well-formed, but [S]B − [k]A is not R: wrong key, message or signature
  not_started,             // finish() or step() without a successful start() or begin()
  pending,                 // step(): not finished, call step() again
};

constexpr const char* to_string(Ed25519Status s) noexcept {
  switch (s) {
    case Ed25519Status::ok: return "ok";
    case Ed25519Status::wrong_key_length: return "public key is not 32 bytes";
    case Ed25519Status::wrong_signature_length: return "signature is not 64 bytes";
    case Ed25519Status::bad_public_key: return "public key is not a valid curve point encoding";
    case Ed25519Status::non_canonical_r: return "signature's R is not a canonical encoding";
    case Ed25519Status::non_canonical_s: return "signature's S is not below the group order";
    case Ed25519Status::bad_signature: return "signature does not match key and message";
    case Ed25519Status::not_started: return "verification was not started";
    case Ed25519Status::pending: return "verification not finished";
  }
  return "unknown Ed25519 status";
}

// Streaming verification: start() checks the key and the signature's form (so a
// malformed one is refused before any flash is read), update() feeds the message,
// finish() gives the verdict.
//
// In bounded steps (a verification spread over a loop's idle time, e.g. an update's
// commit between 1 kHz ticks): begin() makes the form checks but leaves the key's square
// root for later, update() feeds the message, then step() until it returns anything but
// `pending`. Each step is one of: kSquaringsPerStep squarings of the key's root or of the
// final inversion; the hash finished and reduced, both scalars recoded; A's table;
// kDigitsPerStep positions of [S]B − [k]A. start() and finish() are the same steps run
// to the end, so both forms give the same verdict on every input. docs/timing.md,
// "Ed25519 in steps", counts the steps on the boards.
//
// State: sizeof(Ed25519Verifier), 3 592 bytes on the M4F (the key's decoder with its
// chain, A's table and both recodings, the inversion's chain, the decoded key, the
// signature and the SHA-512 state), so that no step needs more than a few hundred bytes
// of stack beyond it.
class Ed25519Verifier {
 public:
  static constexpr unsigned kSquaringsPerStep = 64;
  static constexpr unsigned kDigitsPerStep = 8;

  Ed25519Status start(std::span<const std::uint8_t> public_key, std::span<const std::uint8_t> signature) noexcept;
  void update(std::span<const std::uint8_t> message_part) noexcept;
  Ed25519Status finish() noexcept;

  Ed25519Status begin(std::span<const std::uint8_t> public_key, std::span<const std::uint8_t> signature) noexcept;
  Ed25519Status step() noexcept;

 private:
  enum class Phase : std::uint8_t { idle, message, decoding, reducing, multiplying, inverting };
  Ed25519Status step_decode() noexcept;
  Ed25519Status end(Ed25519Status s) noexcept {
    phase_ = Phase::idle;
    return s;
  }

  detail::PointDecoder decoder_{};  // A's root
  detail::DoubleScalarMul mul_{};
  detail::FieldChain inverse_{};    // 1/Z of [S]B − [k]A
  detail::ExtendedPoint key_{};     // A, decoded
  std::array<std::uint8_t, kEd25519SignatureBytes> signature_{};
  Sha512 hash_;  // of R ‖ A ‖ message
  Phase phase_ = Phase::idle;
  bool key_decoded_ = false;
};

// One-shot convenience.
Ed25519Status ed25519_verify(std::span<const std::uint8_t> public_key, std::span<const std::uint8_t> message,
                             std::span<const std::uint8_t> signature) noexcept;

}  // namespace pvg::crypto
