// Crypto image: the cost of one Ed25519 verification of a 4 KiB image on this board, in
// instructions under QEMU's -icount shift=6 (SysTick, as the tick timing image counts:
// timing/tick_counter.hpp), and that the verifier works here: the signature verifies, and
// with one bit flipped in the signature, the message or the key it is refused. Linking
// it also runs the footprint check on the verifier (no heap, new, C++ runtime, printf,
// soft float or double).
//
// Arguments (semihosting command line): SCENARIO COUNT BUDGET
//   verify_4k   ed25519_verify of the 4 KiB message (key decoding, SHA-512, [S]B − [k]A)
//   sha512_4k   the SHA-512 of the 4 KiB message alone
//   parts       one of each step of a verification, and the field operations (no budget)
//   secoc       authenticated commands (app/command_auth.hpp): one host command's check
//               accepted, one refused (bad MAC: the most work, two HMACs), and one update
//               data request of 960 image bytes accepted (no budget)
// COUNT regions are timed (the same work each time: the counts must agree), BUDGET
// instructions (0: none) bounds the largest. Prints "N passed, N failed" and exits with
// the failed count. The same arguments work with tick-mix.sh (the insn_mix plugin's
// instruction mix and Cortex-M4 cycle range), whose markers are the counter's.
#include <array>
#include <cstring>

#include "checks.hpp"
#include "pvg/board/board.hpp"
#include "pvg/cortexm/console.hpp"
#include "pvg/cortexm/runtime.hpp"
#include "pvg/cortexm/semihosting.hpp"
#include "pvg/crypto/detail/edwards25519.hpp"
#include "pvg/crypto/detail/scalar25519.hpp"
#include "pvg/crypto/ed25519.hpp"
#include "pvg/crypto/sha512.hpp"
#include "pvg/app/command_auth.hpp"
#include "tick_counter.hpp"

namespace {

using namespace pvg;

constexpr std::size_t kMessageBytes = 4096;
std::array<std::uint8_t, kMessageBytes> g_message;

// Signed on the host by OpenSSL (EVP_PKEY_ED25519) with the secret seed
// a0 a1 … bf (32 bytes), over g_message as filled by fill_message().
constexpr std::array<std::uint8_t, 32> kPublicKey = {
    0x4f, 0xd0, 0x99, 0xcc, 0xd4, 0x7d, 0x78, 0x93, 0xdf, 0xe9, 0xec, 0x24, 0x41, 0x4e, 0xcb, 0x0d,
    0x9b, 0x54, 0x20, 0x23, 0x2a, 0xad, 0x30, 0xd9, 0x1c, 0x46, 0x5b, 0xe3, 0x3c, 0xbe, 0x65, 0xc4};
constexpr std::array<std::uint8_t, 64> kSignature = {
    0x18, 0xbc, 0x4b, 0xc3, 0x7a, 0xad, 0x43, 0x57, 0xe5, 0x18, 0xc4, 0x52, 0x2d, 0x41, 0xc8, 0x17,
    0xb4, 0x97, 0xa8, 0xe3, 0x3e, 0x32, 0x44, 0xc9, 0x14, 0x52, 0xb1, 0xc5, 0xb8, 0x1b, 0xb6, 0xf5,
    0x76, 0x5a, 0x8a, 0x98, 0xa5, 0x2a, 0x54, 0xa1, 0x59, 0xba, 0x78, 0xfc, 0x93, 0xe7, 0xa3, 0xfb,
    0x79, 0xf3, 0x02, 0x99, 0x4d, 0x24, 0xab, 0xb3, 0x52, 0xf0, 0x8e, 0x41, 0x16, 0xa3, 0x70, 0x09};

void fill_message() noexcept {
  for (std::size_t i = 0; i < kMessageBytes; ++i) g_message[i] = static_cast<std::uint8_t>((i * 31U + 17U) & 0xFFU);
}

struct Args {
  char scenario[24] = "verify_4k";
  std::uint32_t count = 3;
  std::uint32_t budget = 0;
};

std::uint32_t to_number(const char* s) noexcept {
  std::uint32_t v = 0;
  for (; *s >= '0' && *s <= '9'; ++s) v = v * 10 + static_cast<std::uint32_t>(*s - '0');
  return v;
}

Args parse(char* line) noexcept {
  Args a;
  char* words[3] = {nullptr, nullptr, nullptr};
  std::size_t n = 0;
  for (char* p = line; *p != '\0' && n < 3;) {
    while (*p == ' ') ++p;
    if (*p == '\0') break;
    words[n++] = p;
    while (*p != ' ' && *p != '\0') ++p;
    if (*p == ' ') *p++ = '\0';
  }
  if (words[0] != nullptr) std::strncpy(a.scenario, words[0], sizeof a.scenario - 1);
  if (words[1] != nullptr) a.count = to_number(words[1]);
  if (words[2] != nullptr) a.budget = to_number(words[2]);
  return a;
}

crypto::Ed25519Status verify(std::span<const std::uint8_t> key, std::span<const std::uint8_t> message,
                             std::span<const std::uint8_t> signature) noexcept {
  return crypto::ed25519_verify(key, message, signature);
}

// Instructions of each step of a verification, and of the field operations, one
// region each (where the cost goes: docs/timing.md).
bool time_parts(const image_test::TickCounter& counter) noexcept {
  using namespace crypto::detail;
  auto& c = cortexm::console();
  auto report = [&](const char* what, std::uint32_t instructions) {
    c.text("crypto part ").text(what).text(": ").udec(instructions).text(" instructions").endl();
  };
  ExtendedPoint a;
  std::uint32_t begin = counter.begin();
  const bool decoded = decode_point(std::span<const std::uint8_t, 32>(kPublicKey), a);
  report("decode_point (public key)", counter.instructions_since(begin));
  begin = counter.begin();
  crypto::Sha512 hash;
  hash.update(std::span<const std::uint8_t>(kSignature).first(32));
  hash.update(kPublicKey);
  hash.update(g_message);
  const crypto::Sha512Digest wide = hash.finish();
  report("sha512 of R, A and the message (4 160 B)", counter.instructions_since(begin));
  begin = counter.begin();
  const Scalar k = scalar_reduce(wide);
  report("scalar_reduce (64 B hash mod L)", counter.instructions_since(begin));
  Scalar s{};
  for (std::size_t i = 0; i < 32; ++i) s[i] = kSignature[32 + i];
  begin = counter.begin();
  const ExtendedPoint r = double_scalar_mul_base(s, k, a);
  report("double_scalar_mul_base", counter.instructions_since(begin));
  begin = counter.begin();
  const FieldBytes encoded = encode_point(r);
  report("encode_point", counter.instructions_since(begin));
  Fe x = a.x, y = a.y;
  begin = counter.begin();
  x = fe_mul(x, y);
  report("fe_mul", counter.instructions_since(begin));
  begin = counter.begin();
  y = fe_sq(y);
  report("fe_sq", counter.instructions_since(begin));
  begin = counter.begin();
  x = fe_add(x, y);
  report("fe_add", counter.instructions_since(begin));
  begin = counter.begin();
  y = fe_sub(x, y);
  report("fe_sub", counter.instructions_since(begin));
  begin = counter.begin();
  const FieldBytes bytes = fe_to_bytes(y);
  report("fe_to_bytes", counter.instructions_since(begin));
  begin = counter.begin();
  crypto::Sha512 h;
  h.update(std::span<const std::uint8_t>(g_message).first(crypto::kSha512BlockBytes));
  report("sha512 one block (update)", counter.instructions_since(begin));
  // The parts are those of the real verification: its R comes out (kSignature's first half).
  bool r_matches = true;
  for (std::size_t i = 0; i < 32; ++i) r_matches = r_matches && encoded[i] == kSignature[i];
  c.text("crypto parts: field result byte ").udec(bytes[0]).endl();  // keeps the timed results live
  return decoded && r_matches;
}

// The checks of app/command_auth.hpp on this board, one region each.
bool time_secoc(const image_test::TickCounter& counter) noexcept {
  auto& c = cortexm::console();
  const keys::MacKey key = {0x10, 0x32, 0x54, 0x76, 0x98, 0xba, 0xdc, 0xfe, 0x01, 0x23, 0x45, 0x67, 0x89, 0xab, 0xcd, 0xef,
                            0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77, 0x88, 0x99, 0xaa, 0xbb, 0xcc, 0xdd, 0xee, 0xff, 0x00};
  app::CommandAuth auth(key, 7);
  const std::uint32_t fv = (7u << 16) + 1;
  can::SecuredHostCommandBody body{can::HostCommandKind::enable, 0, {}};
  const std::array<std::uint8_t, 2> authentic{static_cast<std::uint8_t>(body.kind), body.argument};
  body.mac = app::secoc_mac(key, can::id::kHostCommand, authentic, fv);
  std::uint32_t begin = counter.begin();
  const can::SecOcVerdict accepted = auth.check_host_command(static_cast<std::uint8_t>(fv), body);
  const std::uint32_t ok_count = counter.instructions_since(begin);
  body.mac[0] ^= 1;
  begin = counter.begin();
  const can::SecOcVerdict refused = auth.check_host_command(static_cast<std::uint8_t>(fv + 1), body);
  const std::uint32_t bad_count = counter.instructions_since(begin);
  // A data request: header, 960 image bytes, trailer (as pvg upload --mac-key sends it).
  static std::array<std::uint8_t, can::kUpdateDataHeaderBytes + can::kUpdateMaxSecuredDataBytes + can::kSecuredTrailerBytes>
      request{};
  const std::size_t data_bytes = can::encode_update_data(0, std::span<const std::uint8_t>(g_message).first(960), request);
  request[0] = static_cast<std::uint8_t>(request[0] | can::kSecuredKind);
  can::SecuredTrailer t{fv, app::secoc_mac(key, can::id::kIsoTpHostToApp,
                                           std::span<const std::uint8_t>(request).first(data_bytes), fv)};
  (void)wire::encode(t, std::span<std::uint8_t>(request).subspan(data_bytes));
  std::span<const std::uint8_t> inner;
  begin = counter.begin();
  const can::SecOcVerdict data = auth.check_update_request(request, inner);
  const std::uint32_t data_count = counter.instructions_since(begin);
  c.text("secoc host command accepted: ").udec(ok_count).text(" instructions").endl();
  c.text("secoc host command refused (bad MAC, two HMACs): ").udec(bad_count).text(" instructions").endl();
  c.text("secoc update data request (960 image bytes) accepted: ").udec(data_count).text(" instructions").endl();
  return accepted == can::SecOcVerdict::ok && refused == can::SecOcVerdict::bad_mac && data == can::SecOcVerdict::ok &&
         inner.size() == data_bytes;
}

}  // namespace

int main() {
  auto& c = cortexm::console();
  image_test::Checks checks(false);
  char line[96] = "";
  cortexm::semihost::command_line(line, sizeof line);
  const Args args = parse(line);
  const bool sha_only = std::strcmp(args.scenario, "sha512_4k") == 0;
  if (std::strcmp(args.scenario, "parts") == 0) {
    fill_message();
    image_test::TickCounter counter;
    counter.start();
    checks.check(time_parts(counter), "the parts compute the signature's R");
    return checks.summary();
  }
  if (std::strcmp(args.scenario, "secoc") == 0) {
    fill_message();
    image_test::TickCounter counter;
    counter.start();
    checks.check(time_secoc(counter), "an authentic command and request verify, a wrong MAC is refused");
    return checks.summary();
  }
  if (!sha_only && std::strcmp(args.scenario, "verify_4k") != 0) {
    checks.check(false, "scenario is verify_4k or sha512_4k");
    return checks.summary();
  }
  fill_message();

  image_test::TickCounter counter;
  counter.start();
  std::uint32_t min = ~0u, max = 0;
  bool all_ok = true;
  cortexm::main_stack_repaint();
  for (std::uint32_t i = 0; i < args.count; ++i) {
    std::uint32_t instructions = 0;
    if (sha_only) {
      const std::uint32_t begin = counter.begin();
      const crypto::Sha512Digest digest = crypto::sha512(g_message);
      instructions = counter.instructions_since(begin);
      all_ok = all_ok && digest[0] != digest[1] + 0x100;  // keep the digest live
    } else {
      const std::uint32_t begin = counter.begin();
      const crypto::Ed25519Status status = verify(kPublicKey, g_message, kSignature);
      instructions = counter.instructions_since(begin);
      all_ok = all_ok && status == crypto::Ed25519Status::ok;
    }
    if (instructions < min) min = instructions;
    if (instructions > max) max = instructions;
  }
  const std::size_t stack = cortexm::main_stack_used_bytes();
  c.text("crypto ").text(args.scenario).text(" on ").text(board::kName).text(": ").udec(args.count)
      .text(" runs, ").udec(kMessageBytes).text(" B message, instructions min=").udec(min).text(" max=").udec(max)
      .endl();
  c.text("main stack high-water: ").udec(stack).text(" B").endl();
  checks.check(all_ok, sha_only ? "sha512 ran" : "the 4 KiB signature verifies");
  // The same work every run; SysTick's 1.6 counts per instruction round to ±1.
  checks.check(args.count == 0 || max - min <= 1, "every run counts the same instructions (deterministic)");
  if (args.budget != 0) checks.check(max <= args.budget, "within the instruction budget");

  if (!sha_only) {
    // One bit flipped in each part is refused, with the reason the part implies.
    std::array<std::uint8_t, 64> bad_sig = kSignature;
    bad_sig[5] ^= 0x10;
    checks.check(verify(kPublicKey, g_message, bad_sig) == crypto::Ed25519Status::bad_signature, "flipped R bit refused");
    g_message[1000] ^= 0x01;
    checks.check(verify(kPublicKey, g_message, kSignature) == crypto::Ed25519Status::bad_signature,
                 "flipped message bit refused");
    g_message[1000] ^= 0x01;
    std::array<std::uint8_t, 32> bad_key = kPublicKey;
    bad_key[7] ^= 0x04;
    checks.check(verify(bad_key, g_message, kSignature) != crypto::Ed25519Status::ok, "flipped key bit refused");
    std::array<std::uint8_t, 64> big_s = kSignature;
    big_s[63] |= 0xF0;
    checks.check(verify(kPublicKey, g_message, big_s) == crypto::Ed25519Status::non_canonical_s, "S >= L refused");
  }
  return checks.summary();
}
