#include "pvg/crypto/detail/field25519.hpp"

namespace pvg::crypto::detail {
Fe fe_mul_out_of_line(const Fe& f, const Fe& g) noexcept { return fe_multiply(f, g); }
Fe fe_mul_out_of_line(const LooseFe& f, const Fe& g) noexcept { return fe_multiply(f, g); }
Fe fe_sq_out_of_line(const Fe& f) noexcept { return fe_square(f); }
Fe fe_sq_out_of_line(const LooseFe& f) noexcept { return fe_square(f); }

Fe fe_sq_times(Fe f, unsigned n) noexcept {
  for (unsigned k = 0; k < n; ++k) f = fe_sq(f);
  return f;
}

namespace {

// The addition chain of both exponentiations, as data so that FieldChain can stop
// between any two squarings. It builds f^(2^k − 1) for k = 5, 10, 20, 40, 50, 100, 200,
// 250 (each from two smaller ones: f^(2^(a+b) − 1) = (f^(2^a − 1))^(2^b) · f^(2^b − 1)),
// then the exponent's tail. Registers are reused once their value is dead (7 of them).
struct ChainLink {
  std::uint8_t dst;      // register written: reg[src]^(2^squarings) · reg[factor]
  std::uint8_t src;
  std::uint8_t squarings;
  std::uint8_t factor;   // kNoFactor: no multiply
};
constexpr std::uint8_t kNoFactor = 0xFF;
// Registers: 0 f, 1 f², 2 f⁹, 3 f¹¹, 4 e5, 5 e10, 6 e20; later 1 e40, 2 e50, 4 e100,
// 6 e200, 1 e250, 2 the result.
constexpr std::array<ChainLink, 11> kPow250 = {{
    {1, 0, 1, kNoFactor},  // f²
    {2, 1, 2, 0},          // f⁸ · f = f⁹
    {3, 2, 0, 1},          // f⁹ · f² = f¹¹
    {4, 3, 1, 2},          // f²² · f⁹ = f^(2^5 − 1)
    {5, 4, 5, 4},          // f^(2^10 − 1)
    {6, 5, 10, 5},         // f^(2^20 − 1)
    {1, 6, 20, 6},         // f^(2^40 − 1)
    {2, 1, 10, 5},         // f^(2^50 − 1)
    {4, 2, 50, 2},         // f^(2^100 − 1)
    {6, 4, 100, 4},        // f^(2^200 − 1)
    {1, 6, 50, 2},         // f^(2^250 − 1)
}};
// p − 2 = 2^255 − 21 = (2^250 − 1)·2^5 + 11; 2^252 − 3 = (2^250 − 1)·2^2 + 1.
constexpr ChainLink kInvertTail = {2, 1, 5, 3};
constexpr ChainLink kPowP58Tail = {2, 1, 2, 0};
constexpr std::size_t kChainLinks = kPow250.size() + 1;

}  // namespace

void FieldChain::start(const Fe& f, FieldPower power) noexcept {
  reg_[0] = f;
  power_ = power;
  link_ = 0;
  squared_ = 0;
  done_ = false;
}

bool FieldChain::step(unsigned max_squarings) noexcept {
  unsigned budget = max_squarings == 0 ? 1U : max_squarings;
  while (!done_) {
    const ChainLink l = link_ < kPow250.size() ? kPow250[link_] : power_ == FieldPower::invert ? kInvertTail : kPowP58Tail;
    if (squared_ == 0) acc_ = reg_[l.src];
    for (; squared_ < l.squarings; ++squared_) {
      if (budget == 0) return false;
      acc_ = fe_sq(acc_);
      --budget;
    }
    reg_[l.dst] = l.factor == kNoFactor ? acc_ : fe_mul(acc_, reg_[l.factor]);
    squared_ = 0;
    if (++link_ == kChainLinks) done_ = true;
  }
  return true;
}

Fe fe_invert(const Fe& f) noexcept {
  FieldChain chain;
  chain.start(f, FieldPower::invert);
  while (!chain.step(FieldChain::kAllSquarings)) {
  }
  return chain.result();
}

Fe fe_pow_p58(const Fe& f) noexcept {
  FieldChain chain;
  chain.start(f, FieldPower::pow_p58);
  while (!chain.step(FieldChain::kAllSquarings)) {
  }
  return chain.result();
}

FieldBytes fe_to_bytes(const Fe& f) noexcept {
  // Three passes of full carries, each folding limb 9's excess back as 19·c. A loose
  // input (< 2^256) has a few units above 2^255 after the first pass, at most one
  // after the second (and then a value just above 2^255, which the fold makes tiny),
  // none after the third: what is left is below 2^255, every limb within its width.
  std::array<std::uint32_t, 10> h = f.limb;
  for (int pass = 0; pass < 3; ++pass) {
    for (std::size_t i = 0; i < 9; ++i) {
      h[i + 1] += h[i] >> limb_bits(i);
      h[i] &= (1U << limb_bits(i)) - 1;
    }
    const std::uint32_t top = h[9] >> 25;
    h[9] &= (1U << 25) - 1;
    h[0] += 19U * top;
  }

  FieldBytes v{};
  std::uint64_t acc = 0;
  unsigned acc_bits = 0;
  std::size_t out = 0;
  for (std::size_t i = 0; i < 10; ++i) {
    acc |= std::uint64_t{h[i]} << acc_bits;
    acc_bits += limb_bits(i);
    while (acc_bits >= 8 && out < kFieldBytes) {
      v[out++] = static_cast<std::uint8_t>(acc);
      acc >>= 8;
      acc_bits -= 8;
    }
  }
  if (out < kFieldBytes) v[out] = static_cast<std::uint8_t>(acc);

  // v < 2^255 < 2p: subtract p once if v ≥ p, i.e. if v + 19 reaches 2^255; then
  // v − p = v + 19 − 2^255. Selected by mask, without a branch.
  FieldBytes w{};
  std::uint32_t carry = 19;
  for (std::size_t i = 0; i < kFieldBytes; ++i) {
    carry += v[i];
    w[i] = static_cast<std::uint8_t>(carry);
    carry >>= 8;
  }
  const std::uint8_t take_w = static_cast<std::uint8_t>(0U - static_cast<std::uint32_t>(w[31] >> 7));
  w[31] &= 0x7F;
  for (std::size_t i = 0; i < kFieldBytes; ++i) {
    v[i] = static_cast<std::uint8_t>((w[i] & take_w) | (v[i] & static_cast<std::uint8_t>(~take_w)));
  }
  return v;
}

bool fe_equal(const Fe& f, const Fe& g) noexcept { return fe_to_bytes(f) == fe_to_bytes(g); }

bool fe_is_zero(const Fe& f) noexcept { return fe_to_bytes(f) == FieldBytes{}; }

bool fe_is_negative(const Fe& f) noexcept { return (fe_to_bytes(f)[0] & 1U) != 0; }

}  // namespace pvg::crypto::detail
