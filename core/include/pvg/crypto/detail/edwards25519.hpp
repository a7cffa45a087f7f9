// The twisted Edwards curve of Ed25519, −x² + y² = 1 + d·x²·y² over GF(2^255 − 19)
// (RFC 8032 §5.1), core-internal: point decoding, encoding and the double-scalar
// multiplication a verification needs.
//
// Coordinates (Hisil, Wong, Carter, Dawson 2008):
//   - extended (X:Y:Z:T), x = X/Z, y = Y/Z, x·y = T/Z: the input of an addition;
//   - projective (X:Y:Z), T not kept: enough for a doubling, and a doubling is what
//     follows most steps of the multiplication, so no multiply is spent on T there;
//   - completed ((E, F, G, H) with X = E·F, Y = G·H, Z = F·G, T = E·H): the output of
//     an addition or doubling before the last multiplies, so that the caller pays only
//     for the coordinates the next step reads;
//   - cached (Y + X, Y − X, 2Z, 2d·T): a table entry, ready to be added.
// The formulas are complete on this curve (a = −1 is a square, d is not), so there
// are no exceptional cases: the identity, small-order points and P + P all go through
// the same addition.
//
// Timing: the multiplication branches on the scalars' digits and indexes its tables
// by them. The scalars of a verification are public (S from the signature, k a hash of
// public data), so this is fine here; a signer's [r]B and [a]B would need a fixed
// window with constant-time table selection and no early start.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "pvg/crypto/detail/field25519.hpp"

namespace pvg::crypto::detail {

struct ExtendedPoint {
  Fe x, y, z, t;
};

// Decodes a point per RFC 8032 §5.1.3. Fails (returns false) when the y coordinate is
// not canonical (≥ p), when x² = (y² − 1)/(d·y² + 1) has no root, and when x = 0 but the
// sign bit asks for the other root.
bool decode_point(std::span<const std::uint8_t, kFieldBytes> bytes, ExtendedPoint& out) noexcept;

// The encoding of §5.1.2: y canonical, bit 255 the sign of x.
FieldBytes encode_point(const ExtendedPoint& p) noexcept;
// The same with 1/Z already computed (by a FieldChain run in steps).
FieldBytes encode_point(const ExtendedPoint& p, const Fe& z_inverse) noexcept;

// Scalars as 32 little-endian bytes below 2^253 (reduced scalars and S < L both are).
using ScalarBytes = std::array<std::uint8_t, 32>;

// [s]B − [k]A for the base point B, by interleaved signed windows (wNAF; width 8 over a
// compile-time table of B, width 5 over a table of A built here) with one shared chain
// of doublings (Straus–Shamir). The result is projective: its T is not computed.
// Runs DoubleScalarMul (below) to the end.
ExtendedPoint double_scalar_mul_base(const ScalarBytes& s, const ScalarBytes& k, const ExtendedPoint& a) noexcept;

// A table entry: (Y + X, Y − X, 2Z, 2d·T), ready to be added.
struct CachedPoint {
  Fe y_plus_x, y_minus_x, z2, t2d;
};

// The same multiplication, resumable: start() takes the scalars and the point, the first
// step() recodes both scalars (wNAF), the second builds A's table, every step after them
// runs at most `digits` positions of the shared chain (one doubling each, plus the
// additions the digits ask for). A window of w positions holds at most one non-zero wNAF
// digit, so 8 positions cost at most 8 doublings, 1 addition of B and 2 of A. State: A's
// table (8 cached points, 1 280 B), both recodings (512 B), the scalars (64 B), A and
// the accumulator (320 B): ≈ 2 180 bytes.
class DoubleScalarMul {
 public:
  static constexpr std::size_t kTableEntries = 8;  // A's odd multiples, width 5
  static constexpr unsigned kAllDigits = 256;

  void start(const ScalarBytes& s, const ScalarBytes& k, const ExtendedPoint& a) noexcept;
  bool step(unsigned digits) noexcept;  // true once result() holds [s]B − [k]A
  bool done() const noexcept { return done_; }
  const ExtendedPoint& result() const noexcept { return r_; }

 private:
  std::array<CachedPoint, kTableEntries> a_table_{};
  std::array<std::int8_t, 256> s_digits_{};
  std::array<std::int8_t, 256> k_digits_{};
  ScalarBytes s_{}, k_{};
  ExtendedPoint a_{};
  ExtendedPoint r_{};
  std::uint16_t next_ = 0;  // positions still to run (the chain goes from the top down)
  enum class Stage : std::uint8_t { recode, table, chain } stage_ = Stage::recode;
  bool done_ = false;
};

// Point decoding (decode_point, RFC 8032 §5.1.3) in steps: start() checks y's form and
// sets up the root's power, step() runs the power (FieldChain) by `squarings` and
// finishes with the root's fix-ups. State: the chain, 4 field elements and the point,
// ≈ 650 bytes.
class PointDecoder {
 public:
  // False when y is not canonical (≥ p): no step is needed to refuse it.
  bool start(std::span<const std::uint8_t, kFieldBytes> bytes) noexcept;
  // True once finished; then ok() says whether the bytes encode a curve point.
  bool step(unsigned squarings) noexcept;
  bool ok() const noexcept { return ok_; }
  const ExtendedPoint& point() const noexcept { return out_; }

 private:
  FieldChain chain_{};
  Fe y_{}, u_{}, v_{}, uv3_{};
  ExtendedPoint out_{};
  bool x_sign_ = false;
  bool ok_ = false;
};

}  // namespace pvg::crypto::detail
