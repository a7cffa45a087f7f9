#include "pvg/crypto/detail/edwards25519.hpp"

#include "pvg/crypto/detail/scalar25519.hpp"

namespace pvg::crypto::detail {
namespace {

// Curve constants as canonical little-endian encodings (RFC 8032 §5.1): d = −121665/121666,
// 2d, √−1 = 2^((p−1)/4), and the base point B = (x, 4/5) with x even, with T = x·y.
constexpr FieldBytes kD = {0xa3, 0x78, 0x59, 0x13, 0xca, 0x4d, 0xeb, 0x75, 0xab, 0xd8, 0x41, 0x41, 0x4d, 0x0a, 0x70, 0x00,
                           0x98, 0xe8, 0x79, 0x77, 0x79, 0x40, 0xc7, 0x8c, 0x73, 0xfe, 0x6f, 0x2b, 0xee, 0x6c, 0x03, 0x52};
constexpr FieldBytes kD2 = {0x59, 0xf1, 0xb2, 0x26, 0x94, 0x9b, 0xd6, 0xeb, 0x56, 0xb1, 0x83, 0x82, 0x9a, 0x14, 0xe0, 0x00,
                            0x30, 0xd1, 0xf3, 0xee, 0xf2, 0x80, 0x8e, 0x19, 0xe7, 0xfc, 0xdf, 0x56, 0xdc, 0xd9, 0x06, 0x24};
constexpr FieldBytes kSqrtMinusOne = {0xb0, 0xa0, 0x0e, 0x4a, 0x27, 0x1b, 0xee, 0xc4, 0x78, 0xe4, 0x2f,
                                      0xad, 0x06, 0x18, 0x43, 0x2f, 0xa7, 0xd7, 0xfb, 0x3d, 0x99, 0x00,
                                      0x4d, 0x2b, 0x0b, 0xdf, 0xc1, 0x4f, 0x80, 0x24, 0x83, 0x2b};
constexpr FieldBytes kBaseX = {0x1a, 0xd5, 0x25, 0x8f, 0x60, 0x2d, 0x56, 0xc9, 0xb2, 0xa7, 0x25, 0x95, 0x60, 0xc7, 0x2c, 0x69,
                               0x5c, 0xdc, 0xd6, 0xfd, 0x31, 0xe2, 0xa4, 0xc0, 0xfe, 0x53, 0x6e, 0xcd, 0xd3, 0x36, 0x69, 0x21};
constexpr FieldBytes kBaseY = {0x58, 0x66, 0x66, 0x66, 0x66, 0x66, 0x66, 0x66, 0x66, 0x66, 0x66, 0x66, 0x66, 0x66, 0x66, 0x66,
                               0x66, 0x66, 0x66, 0x66, 0x66, 0x66, 0x66, 0x66, 0x66, 0x66, 0x66, 0x66, 0x66, 0x66, 0x66, 0x66};
constexpr FieldBytes kBaseT = {0xa3, 0xdd, 0xb7, 0xa5, 0xb3, 0x8a, 0xde, 0x6d, 0xf5, 0x52, 0x51, 0x77, 0x80, 0x9f, 0xf0, 0x20,
                               0x7d, 0xe3, 0xab, 0x64, 0x8e, 0x4e, 0xea, 0x66, 0x65, 0x76, 0x8b, 0xd7, 0x0f, 0x5f, 0x87, 0x67};

constexpr Fe kFeD = fe_from_bytes(kD);
constexpr Fe kFeD2 = fe_from_bytes(kD2);
constexpr Fe kFeSqrtMinusOne = fe_from_bytes(kSqrtMinusOne);
constexpr Fe kOne = fe_small(1);

struct CompletedPoint {
  Fe e, f, g, h;
};

constexpr ExtendedPoint to_extended(const CompletedPoint& c) noexcept {
  return {fe_mul(c.e, c.f), fe_mul(c.g, c.h), fe_mul(c.f, c.g), fe_mul(c.e, c.h)};
}

// X, Y, Z only (3 multiplies); t is left stale, so only a doubling may read the result.
constexpr ExtendedPoint to_projective(const CompletedPoint& c) noexcept {
  return {fe_mul(c.e, c.f), fe_mul(c.g, c.h), fe_mul(c.f, c.g), Fe{}};
}

constexpr CachedPoint to_cached(const ExtendedPoint& p) noexcept {
  return {fe_add(p.y, p.x), fe_sub(p.y, p.x), fe_add(p.z, p.z), fe_mul(p.t, kFeD2)};
}

// 2P from X, Y, Z (dbl-2008-hwcd, a = −1), with F and H negated, which negates all
// four output coordinates (the same point): E = (X+Y)² − X² − Y² = 2XY, G = Y² − X²,
// F' = 2Z² − G, H' = X² + Y².
constexpr CompletedPoint doubled(const ExtendedPoint& p) noexcept {
  const Fe xx = fe_sq(p.x);
  const Fe yy = fe_sq(p.y);
  const Fe zz = fe_sq(p.z);
  const Fe zz2 = fe_add(zz, zz);
  const Fe h = fe_add(xx, yy);
  const Fe e = fe_sub(fe_sq(fe_add_loose(p.x, p.y)), h);
  const Fe g = fe_sub(yy, xx);
  const Fe f = fe_sub(zz2, g);
  return {e, f, g, h};
}

// P + Q (add-2008-hwcd-3, a = −1, k = 2d), or P − Q with `subtract`: −Q swaps Y + X with
// Y − X and negates T.
constexpr CompletedPoint added(const ExtendedPoint& p, const CachedPoint& q, bool subtract) noexcept {
  const Fe a = fe_mul(fe_sub_loose(p.y, p.x), subtract ? q.y_plus_x : q.y_minus_x);
  const Fe b = fe_mul(fe_add_loose(p.y, p.x), subtract ? q.y_minus_x : q.y_plus_x);
  const Fe c = fe_mul(p.t, q.t2d);
  const Fe d = fe_mul(p.z, q.z2);
  return {fe_sub(b, a), subtract ? fe_add(d, c) : fe_sub(d, c), subtract ? fe_sub(d, c) : fe_add(d, c), fe_add(b, a)};
}

// Signed-window widths. A's table is built per verification, so its width trades the
// table's additions against the multiplication's: width 5 (8 entries) gives ~42
// additions; width 6 would save ~6 of them and spend 8 more on its 16 entries. B's
// table is built by the compiler: width 8, 64 entries (10 KiB of flash), ~28 additions
// instead of ~42 and no run-time table at all.
constexpr unsigned kWindowA = 5;
constexpr unsigned kWindowBase = 8;

template <std::size_t N>
using Table = std::array<CachedPoint, N>;

// P, 3P, 5P, …, (2N − 1)P.
template <std::size_t N>
constexpr Table<N> odd_multiples(const ExtendedPoint& p) noexcept {
  Table<N> t{};
  t[0] = to_cached(p);
  const CachedPoint p2 = to_cached(to_extended(doubled(p)));
  ExtendedPoint acc = p;
  for (std::size_t i = 1; i < N; ++i) {
    acc = to_extended(added(acc, p2, false));
    t[i] = to_cached(acc);
  }
  return t;
}

constexpr ExtendedPoint kBase = {fe_from_bytes(kBaseX), fe_from_bytes(kBaseY), kOne, fe_from_bytes(kBaseT)};
constexpr Table<(1U << (kWindowBase - 2))> kBaseTable = odd_multiples<(1U << (kWindowBase - 2))>(kBase);

// Adds digit·P from a table of odd multiples (digit odd, |digit| < 2N).
template <std::size_t N>
CompletedPoint add_digit(const ExtendedPoint& p, const Table<N>& table, int digit) noexcept {
  const bool negative = digit < 0;
  const auto index = static_cast<std::size_t>((negative ? -digit : digit) / 2);
  return added(p, table[index], negative);
}

}  // namespace

bool PointDecoder::start(std::span<const std::uint8_t, kFieldBytes> bytes) noexcept {
  ok_ = false;
  x_sign_ = (bytes[31] >> 7) != 0;
  FieldBytes y_bytes{};
  for (std::size_t i = 0; i < kFieldBytes; ++i) y_bytes[i] = bytes[i];
  y_bytes[31] &= 0x7F;
  y_ = fe_from_bytes(y_bytes);
  if (fe_to_bytes(y_) != y_bytes) return false;  // y ≥ p: not canonical

  // x² = u/v with u = y² − 1, v = d·y² + 1 (never 0: d is not a square). The candidate
  // root x = u·v³·(u·v⁷)^((p−5)/8) (§5.1.3 step 3), then fixed up by √−1 or refused.
  const Fe yy = fe_sq(y_);
  u_ = fe_sub(yy, kOne);
  v_ = fe_add(fe_mul(yy, kFeD), kOne);
  const Fe v3 = fe_mul(fe_sq(v_), v_);
  const Fe v7 = fe_mul(fe_sq(v3), v_);
  uv3_ = fe_mul(u_, v3);
  chain_.start(fe_mul(u_, v7), FieldPower::pow_p58);
  return true;
}

bool PointDecoder::step(unsigned squarings) noexcept {
  if (!chain_.step(squarings)) return false;
  Fe x = fe_mul(uv3_, chain_.result());
  const Fe vxx = fe_mul(v_, fe_sq(x));
  ok_ = false;
  if (!fe_equal(vxx, u_)) {
    if (!fe_equal(vxx, fe_neg(u_))) return true;  // u/v is not a square: not on the curve
    x = fe_mul(x, kFeSqrtMinusOne);
  }
  if (fe_is_zero(x) && x_sign_) return true;  // −0 is not an encoding
  if (fe_is_negative(x) != x_sign_) x = fe_neg(x);
  out_ = {x, y_, kOne, fe_mul(x, y_)};
  ok_ = true;
  return true;
}

bool decode_point(std::span<const std::uint8_t, kFieldBytes> bytes, ExtendedPoint& out) noexcept {
  PointDecoder decoder;
  if (!decoder.start(bytes)) return false;
  while (!decoder.step(FieldChain::kAllSquarings)) {
  }
  if (decoder.ok()) out = decoder.point();
  return decoder.ok();
}

FieldBytes encode_point(const ExtendedPoint& p) noexcept { return encode_point(p, fe_invert(p.z)); }

FieldBytes encode_point(const ExtendedPoint& p, const Fe& z_inverse) noexcept {
  const Fe x = fe_mul(p.x, z_inverse);
  FieldBytes bytes = fe_to_bytes(fe_mul(p.y, z_inverse));
  bytes[31] = static_cast<std::uint8_t>(bytes[31] | (fe_is_negative(x) ? 0x80U : 0U));
  return bytes;
}

void DoubleScalarMul::start(const ScalarBytes& s, const ScalarBytes& k, const ExtendedPoint& a) noexcept {
  s_ = s;
  k_ = k;
  a_ = a;
  r_ = {Fe{}, kOne, kOne, Fe{}};  // the identity (0, 1)
  next_ = 0;
  stage_ = Stage::recode;
  done_ = false;
}

bool DoubleScalarMul::step(unsigned digits) noexcept {
  static_assert(kTableEntries == (1U << (kWindowA - 2)));
  if (done_) return true;
  if (stage_ == Stage::recode) {
    s_digits_ = scalar_wnaf(s_, kWindowBase);
    k_digits_ = scalar_wnaf(k_, kWindowA);
    std::size_t top = s_digits_.size();
    while (top > 0 && s_digits_[top - 1] == 0 && k_digits_[top - 1] == 0) --top;
    next_ = static_cast<std::uint16_t>(top);
    stage_ = Stage::table;
    return false;
  }
  if (stage_ == Stage::table) {
    a_table_ = odd_multiples<kTableEntries>(a_);
    stage_ = Stage::chain;
    done_ = next_ == 0;
    return done_;
  }
  for (unsigned n = 0; n < digits && next_ > 0; ++n) {
    const std::size_t i = --next_;
    CompletedPoint c = doubled(r_);
    if (s_digits_[i] != 0) {
      r_ = to_extended(c);
      c = add_digit(r_, kBaseTable, s_digits_[i]);
    }
    if (k_digits_[i] != 0) {  // −[k]A: the digit with its sign flipped
      r_ = to_extended(c);
      c = add_digit(r_, a_table_, -k_digits_[i]);
    }
    r_ = to_projective(c);
  }
  done_ = next_ == 0;
  return done_;
}

ExtendedPoint double_scalar_mul_base(const ScalarBytes& s, const ScalarBytes& k, const ExtendedPoint& a) noexcept {
  DoubleScalarMul mul;
  mul.start(s, k, a);
  while (!mul.step(DoubleScalarMul::kAllDigits)) {
  }
  return mul.result();
}

}  // namespace pvg::crypto::detail
