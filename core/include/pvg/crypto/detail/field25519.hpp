// Arithmetic in GF(p), p = 2^255 − 19, for Ed25519 (core-internal).
//
// An element is ten unsigned limbs in radix 2^25.5: limb i holds bits
// [⌈25.5·i⌉, ⌈25.5·(i+1)⌉) of the value, 26 bits for even i and 25 for odd i. Every
// function returns its result carried, with every limb below 2^26 (the "loose" form:
// the value is below 2^256, congruent to the element, not necessarily < p). On that
// bound rest the product bounds in field25519.cpp: a limb product times 2·19 and summed
// ten times stays below 2^61, so one 64-bit accumulator per limb never overflows. Limbs
// stay non-negative: subtraction adds 4p first.
//
// 32-bit limbs and 32×32→64 multiplies because the boards are 32-bit Cortex-M parts
// (UMULL/UMLAL); a 64-bit host would prefer five 51-bit limbs, but one code path for
// host and board is worth more here than host speed.
//
// Timing: no function here branches on or indexes by a limb value, except fe_equal and
// fe_is_zero, whose byte comparison may stop at the first difference. Verification
// handles public data only; a signer would compare by mask there and make the point
// code's choices constant-time (edwards25519.hpp).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>

namespace pvg::crypto::detail {

inline constexpr std::size_t kFieldBytes = 32;
using FieldBytes = std::array<std::uint8_t, kFieldBytes>;

struct Fe {
  std::array<std::uint32_t, 10> limb{};
};

// Bit offset and width of limb i.
constexpr unsigned limb_offset(std::size_t i) noexcept { return static_cast<unsigned>(25 * i + (i + 1) / 2); }
constexpr unsigned limb_bits(std::size_t i) noexcept { return (i % 2 == 0) ? 26U : 25U; }

// One carry pass over wide limbs, the top carry folded back as 19·c (2^255 ≡ 19), then
// one more carry out of limb 0. In: any limbs with limb[9] < 2^61; out: every limb < 2^26.
template <typename Wide>
constexpr Fe carried(std::array<Wide, 10> h) noexcept {
  for (std::size_t i = 0; i < 9; ++i) {
    h[i + 1] += h[i] >> limb_bits(i);
    h[i] &= (Wide{1} << limb_bits(i)) - 1;
  }
  h[0] += Wide{19} * (h[9] >> 25);
  h[9] &= (Wide{1} << 25) - 1;
  h[1] += h[0] >> 26;
  h[0] &= (Wide{1} << 26) - 1;
  Fe out;
  for (std::size_t i = 0; i < 10; ++i) out.limb[i] = static_cast<std::uint32_t>(h[i]);
  return out;
}

// The low 255 bits of 32 little-endian bytes (bit 255, the sign of x in a point
// encoding, is ignored). Every limb lies within one aligned 4-byte window.
constexpr Fe fe_from_bytes(std::span<const std::uint8_t, kFieldBytes> b) noexcept {
  Fe f;
  for (std::size_t i = 0; i < 10; ++i) {
    const unsigned at = limb_offset(i);
    const std::size_t byte = at / 8;
    const std::uint32_t word = std::uint32_t{b[byte]} | (std::uint32_t{b[byte + 1]} << 8) |
                               (std::uint32_t{b[byte + 2]} << 16) | (std::uint32_t{b[byte + 3]} << 24);
    f.limb[i] = (word >> (at % 8)) & ((std::uint32_t{1} << limb_bits(i)) - 1);
  }
  return f;
}

constexpr Fe fe_from_bytes(const FieldBytes& b) noexcept { return fe_from_bytes(std::span<const std::uint8_t, kFieldBytes>(b)); }

constexpr Fe fe_small(std::uint32_t v) noexcept {
  Fe f;
  f.limb[0] = v;  // v < 2^26
  return f;
}

constexpr Fe fe_add(const Fe& f, const Fe& g) noexcept {
  std::array<std::uint32_t, 10> h{};
  for (std::size_t i = 0; i < 10; ++i) h[i] = f.limb[i] + g.limb[i];
  return carried(h);
}

// f − g as f + 4p − g: every limb of 4p (2^28 − 76, then 2^27 − 4 and 2^28 − 4
// alternating) exceeds any loose limb, so no limb goes negative.
constexpr Fe fe_sub(const Fe& f, const Fe& g) noexcept {
  std::array<std::uint32_t, 10> h{};
  for (std::size_t i = 0; i < 10; ++i) {
    const std::uint32_t four_p = (i == 0) ? (1U << 28) - 76U : (i % 2 == 0) ? (1U << 28) - 4U : (1U << 27) - 4U;
    h[i] = f.limb[i] + four_p - g.limb[i];
  }
  return carried(h);
}

constexpr Fe fe_neg(const Fe& f) noexcept { return fe_sub(Fe{}, f); }

// Uncarried sum and difference, for one place only: the first (left) operand of fe_mul
// or the operand of fe_sq, whose bounds allow limbs below 2^27 (sum) and 2^27.6
// (difference, f + 2p − g): a carry chain saved where a multiply follows at once.
struct LooseFe {
  std::array<std::uint32_t, 10> limb{};
};

constexpr LooseFe fe_add_loose(const Fe& f, const Fe& g) noexcept {
  LooseFe h;
  for (std::size_t i = 0; i < 10; ++i) h.limb[i] = f.limb[i] + g.limb[i];
  return h;
}

// 2p's limbs (2^27 − 38, then 2^26 − 2 and 2^27 − 2 alternating) exceed every limb of a
// carried element (odd limbs < 2^25 + 2^17), so nothing goes negative.
constexpr LooseFe fe_sub_loose(const Fe& f, const Fe& g) noexcept {
  LooseFe h;
  for (std::size_t i = 0; i < 10; ++i) {
    const std::uint32_t two_p = (i == 0) ? (1U << 27) - 38U : (i % 2 == 0) ? (1U << 27) - 2U : (1U << 26) - 2U;
    h.limb[i] = f.limb[i] + two_p - g.limb[i];
  }
  return h;
}


// With limbs at offsets ⌈25.5·i⌉, limb i times limb j lands at offset(i + j) exactly,
// except when i and j are both odd: then it is one bit higher, so it counts twice.
// Products that reach limb 10 or beyond wrap to limb (i + j − 10) times 19.
constexpr bool both_odd(std::size_t i, std::size_t j) noexcept { return (i & j & 1U) != 0; }

// Both products scan column by column (product scanning): one 64-bit accumulator is
// live at a time, so on a 32-bit core the sums stay in registers (UMLAL) instead of
// ten accumulators spilling to the stack around every multiply; the factors 2 and 19
// are folded into precomputed copies of one operand, so each product is a load and a
// multiply-accumulate.
template <typename Left>
constexpr Fe fe_multiply(const Left& f, const Fe& g) noexcept {
  // g's limbs are < 2^26: 2·g < 2^27, 19·g < 2^31, 38·g < 2^32. f's are < 2^26 (Fe) or
  // < 2^27.6 (LooseFe), so each of a column's ten terms is < 2^59.6 and a column sum
  // < 2^63: unsigned 64 bits hold it.
  std::array<std::uint32_t, 10> g2{}, g19{}, g38{};
  for (std::size_t j = 0; j < 10; ++j) {
    g2[j] = g.limb[j] * 2U;
    g19[j] = g.limb[j] * 19U;
    g38[j] = g.limb[j] * 38U;
  }
  std::array<std::uint64_t, 10> h{};
#pragma GCC unroll 10
  for (std::size_t k = 0; k < 10; ++k) {
    std::uint64_t column = 0;
#pragma GCC unroll 10
    for (std::size_t i = 0; i < 10; ++i) {
      const std::size_t j = (k + 10 - i) % 10;
      const bool wraps = i > k;
      const std::uint32_t factor = wraps ? (both_odd(i, j) ? g38[j] : g19[j]) : (both_odd(i, j) ? g2[j] : g.limb[j]);
      column += std::uint64_t{f.limb[i]} * factor;
    }
    h[k] = column;
  }
  return carried(h);
}

template <typename Operand>
constexpr Fe fe_square(const Operand& f) noexcept {
  // The products f_i·f_j for i < j appear twice: one product times 2. Factors: 2 (pair)
  // and 2 (both odd) on the left, 19 (wrap) on the right. With f < 2^27 (Fe, or a
  // LooseFe sum): 4·f < 2^29, 19·f < 2^31.3, a term < 2^60.3 and a column of at most
  // six terms < 2^63.
  std::array<std::uint32_t, 10> f2{}, f4{}, f19{};
  for (std::size_t i = 0; i < 10; ++i) {
    f2[i] = f.limb[i] * 2U;
    f4[i] = f.limb[i] * 4U;
    f19[i] = f.limb[i] * 19U;
  }
  std::array<std::uint64_t, 10> h{};
#pragma GCC unroll 10
  for (std::size_t k = 0; k < 10; ++k) {
    std::uint64_t column = 0;
#pragma GCC unroll 10
    for (std::size_t i = 0; i < 10; ++i) {
      const std::size_t j = (k + 10 - i) % 10;
      if (j < i) continue;  // each unordered pair once
      const unsigned left_factor = (i == j ? 1U : 2U) * (both_odd(i, j) ? 2U : 1U);
      const std::uint32_t left = left_factor == 1U ? f.limb[i] : left_factor == 2U ? f2[i] : f4[i];
      const std::uint32_t right = (i + j >= 10) ? f19[j] : f.limb[j];
      column += std::uint64_t{left} * right;
    }
    h[k] = column;
  }
  return carried(h);
}

// At run time one out-of-line copy of each unrolled product (field25519.cpp); at compile
// time (constant tables) the same code, evaluated by the compiler.
// Never inlined: one copy of each ~1 KiB unrolled product serves every caller.
[[gnu::noinline]] Fe fe_mul_out_of_line(const Fe& f, const Fe& g) noexcept;
[[gnu::noinline]] Fe fe_mul_out_of_line(const LooseFe& f, const Fe& g) noexcept;
[[gnu::noinline]] Fe fe_sq_out_of_line(const Fe& f) noexcept;
[[gnu::noinline]] Fe fe_sq_out_of_line(const LooseFe& f) noexcept;

constexpr Fe fe_mul(const Fe& f, const Fe& g) noexcept {
  if (std::is_constant_evaluated()) return fe_multiply(f, g);
  return fe_mul_out_of_line(f, g);
}
constexpr Fe fe_mul(const LooseFe& f, const Fe& g) noexcept {
  if (std::is_constant_evaluated()) return fe_multiply(f, g);
  return fe_mul_out_of_line(f, g);
}
constexpr Fe fe_sq(const Fe& f) noexcept {
  if (std::is_constant_evaluated()) return fe_square(f);
  return fe_sq_out_of_line(f);
}
// f from fe_add_loose only.
constexpr Fe fe_sq(const LooseFe& f) noexcept {
  if (std::is_constant_evaluated()) return fe_square(f);
  return fe_sq_out_of_line(f);
}
// f^(2^n), n ≥ 1.
Fe fe_sq_times(Fe f, unsigned n) noexcept;
// 1/f (f^(p−2)); 0 for f = 0.
Fe fe_invert(const Fe& f) noexcept;
// f^((p−5)/8) = f^(2^252 − 3), the power inside the square root of RFC 8032 §5.1.3.
Fe fe_pow_p58(const Fe& f) noexcept;

// The two fixed powers above, computed by one addition chain (254 or 251 squarings,
// 11 or 12 multiplies) that can stop between any two squarings and resume: how a
// verification spread over many short steps (Ed25519Verifier::step) takes its square
// root and its inversion. fe_invert and fe_pow_p58 run it to the end in one call.
// State: 8 field elements and 4 bytes of counters, 324 bytes.
enum class FieldPower : std::uint8_t { invert, pow_p58 };
class FieldChain {
 public:
  static constexpr unsigned kAllSquarings = 0xFFFFFFFFU;
  void start(const Fe& f, FieldPower power) noexcept;
  // At most `max_squarings` squarings (at least 1) and the multiplies between them; true
  // once result() holds the power.
  bool step(unsigned max_squarings) noexcept;
  bool done() const noexcept { return done_; }
  const Fe& result() const noexcept { return reg_[2]; }

 private:
  std::array<Fe, 7> reg_{};
  Fe acc_{};
  std::uint8_t link_ = 0;
  std::uint8_t squared_ = 0;
  FieldPower power_ = FieldPower::invert;
  bool done_ = false;
};
// The canonical encoding: the value reduced below p, 32 bytes little-endian, bit 255 0.
FieldBytes fe_to_bytes(const Fe& f) noexcept;

bool fe_equal(const Fe& f, const Fe& g) noexcept;
bool fe_is_zero(const Fe& f) noexcept;
// The "sign" of RFC 8032: the least significant bit of the canonical value.
bool fe_is_negative(const Fe& f) noexcept;

}  // namespace pvg::crypto::detail
