// Trust test: signed images and anti-rollback on this board (issue 19 items 2–3). The
// board's ImageBoot under its key area and security counter (app::BoardTrust), in a RAM
// flash of its own: a signed image boots; an unsigned, foreign-signed, tampered (one byte,
// SHA-256 resealed on the board) or rolled-back image is refused with its reason; the
// cost of a boot with the signature check is printed in instructions under -icount.
//
// The images are the host's (`pvg pack`, `--sign` with two keys made by `pvg keygen` at
// build time), so the board's verifier judges OpenSSL's signatures. The key area is
// provisioned on the board from key A's public key (the one in image A's signature
// section: the factory's step, done here by the test).
//
// Argument (semihosting command line): none. Prints "N passed, N failed" and exits with
// the failed count.
#include <array>
#include <cstring>
#include <span>

#include "checks.hpp"
#include "pvg/app/image_boot.hpp"
#include "pvg/board/board.hpp"
#include "pvg/cortexm/console.hpp"
#include "pvg/cortexm/memory_flash.hpp"
#include "pvg/cortexm/runtime.hpp"
#include "pvg/crypto/sha256.hpp"
#include "pvg/image/encode.hpp"
#include "tick_counter.hpp"

extern "C" const std::uint8_t pvg_trust_unsigned[], pvg_trust_unsigned_end[];
extern "C" const std::uint8_t pvg_trust_signed_a[], pvg_trust_signed_a_end[];
extern "C" const std::uint8_t pvg_trust_signed_b[], pvg_trust_signed_b_end[];

namespace {

using namespace pvg;
#if defined(PVG_TRUST_FIXED) && PVG_TRUST_FIXED
using Scalar = fixed::Scalar;
#else
using Scalar = float;
#endif

std::span<const std::uint8_t> bytes(const std::uint8_t* begin, const std::uint8_t* end) noexcept {
  return {begin, static_cast<std::size_t>(end - begin)};
}

// 1 KiB sectors: slots 0–5 and 6–11 (6 KiB each: a signed image of the bundled guides with
// the fixed-point form is 3 924 B), the counter in 12 and 13, the key area at sector 14.
constexpr hal::FlashGeometry kGeometry{.sector_size_bytes = 1024, .sector_count = 15, .program_unit_bytes = 8};
constexpr image::SlotLayout kSlots{{0, 6}, 6};
constexpr std::uint32_t kCounterA = 12, kCounterB = 13, kKeyAreaAt = 14 * 1024;
alignas(8) std::array<std::uint8_t, 15 * 1024> g_ram;
cortexm::MemoryFlash g_flash(g_ram, kGeometry);

keys::TrustedKeys g_keys;
security::MonotonicCounter g_counter(g_flash, kCounterA, kCounterB);
app::ImageBoot<Scalar> g_boot(g_flash, kSlots, {&g_keys, &g_counter});
GuideEngine<Scalar> g_engine;
image::ImageIndex<> g_scratch;  // an update's index, as the app's session loads it
std::array<std::uint8_t, 6 * 1024> g_copy;

// A factory-fresh board with key A provisioned, the counter at `counter`, and `image`
// in slot 0 (installed without the board's trust, as a direct flash write could).
void fresh_board(std::span<const std::uint8_t> image, std::uint32_t counter) noexcept {
  g_ram.fill(0xFF);
  keys::TrustedKeys provision;
  provision.key_count = 1;
  const auto a = bytes(pvg_trust_signed_a, pvg_trust_signed_a_end);
  const std::size_t key_at = image::signed_bytes(a) + 12;  // the signature section's public key
  std::memcpy(provision.keys[0].data(), a.data() + key_at, 32);
  (void)keys::provision_key_area(g_flash, kKeyAreaAt, provision);
  (void)keys::read_key_area(g_flash, kKeyAreaAt, g_keys);
  (void)g_counter.mount();
  (void)g_counter.raise_to(counter);
  image::ImageSlots<> factory(g_flash, kSlots);
  (void)factory.boot(g_scratch);
  if (!factory.install(image).ok()) {
    // A tampered image never passes the factory's self-consistency check: written raw.
    for (std::uint32_t s = 0; s < kSlots.sector_count; ++s) (void)g_flash.erase_sector(s);
    std::array<std::uint8_t, 4096> padded;
    padded.fill(0xFF);
    std::memcpy(padded.data(), image.data(), image.size());
    (void)g_flash.program(0, std::span<const std::uint8_t>(padded.data(), (image.size() + 7) / 8 * 8));
    image::CommitRecord rec;
    rec.total_size = static_cast<std::uint32_t>(image.size());
    rec.sequence = 5;
    std::memcpy(rec.image_sha256.data(), image.data() + image.size() - 32, 32);
    std::array<std::uint8_t, image::kCommitRecordBytes> raw{};
    wire::encode(rec, std::span<std::uint8_t>(raw));
    (void)g_flash.program(kSlots.sector_count * 1024 - image::kCommitRecordBytes, raw);
  }
}

void sizes_line(cortexm::Console& out, std::size_t job, std::size_t verifier) noexcept {
  out.text("state: image::SealJob ").udec(static_cast<std::uint32_t>(job)).text(" B, of it Ed25519Verifier ")
      .udec(static_cast<std::uint32_t>(verifier)).text(" B").endl();
}

image::Reason slot0_reason() noexcept { return g_boot.last_boot().slots[0].image.reason; }

}  // namespace

int main() {
  using pvg::image_test::Checks;
  auto& out = cortexm::console();
  Checks checks(true);
  out.text("trust test on ").text(board::kName).text(" (").text(board::kCore).text(")").endl();
  image_test::TickCounter counter;
  counter.start();

  // A signed image on a board that trusts its key: boots, and its security version
  // becomes the counter (the first image of a fresh board is permanent).
  fresh_board(bytes(pvg_trust_signed_a, pvg_trust_signed_a_end), 0);
  std::uint32_t mark = counter.begin();
  const app::BootResult ok = g_boot.load(g_engine);
  const std::uint32_t boot_instructions = counter.instructions_since(mark);
  checks.check(g_keys.state == keys::KeyAreaState::provisioned && g_keys.require_signature(), "key A provisioned");
  checks.check(ok.ok && g_engine.guide_count() == 2, "the signed image boots: its guides are loaded");
  checks.check(g_boot.security_version() == 2 && g_counter.value() == 2, "the counter follows its security version");
  out.text("boot of a signed image (slot 0 judged twice, scanned then loaded: 2 signature checks): ").udec(boot_instructions)
      .text(" instructions").endl();

  // An update's commit of a signed image, verified in steps (image::SealJob, as the app's
  // update session runs it: one step per idle poll): image A programmed into slot 1, the
  // steps counted and the largest timed. Its sequence equals the running image's, so the
  // verdict is not_newer, which finish_seal gives only once the validator passed.
  {
    const auto img = bytes(pvg_trust_signed_a, pvg_trust_signed_a_end);
    image::UpdateArea area;
    const bool area_ok = g_boot.slots().update_area(static_cast<std::uint32_t>(img.size()), area).ok();
    std::memcpy(g_copy.data(), img.data(), img.size());
    (void)g_flash.program(area.base, std::span<const std::uint8_t>(g_copy.data(), (img.size() + 7) / 8 * 8));
    static image::SealJob<> job;  // the session's job: static storage, as on the board
    const bool started = area_ok && g_boot.slots().start_seal(area, static_cast<std::uint32_t>(img.size()), job, &g_scratch).ok();
    std::uint32_t steps = 0, largest = 0, largest_at = 0, total = 0;
    bool finished = false;
    while (started && !finished && steps < 1000) {
      mark = counter.begin();
      finished = job.step();
      const std::uint32_t n = counter.instructions_since(mark);
      total += n;
      if (n > largest) {
        largest = n;
        largest_at = steps;
      }
      ++steps;
    }
    std::array<std::uint8_t, image::kCommitRecordBytes> record{};
    std::uint32_t sequence = 0;
    const image::UpdateResult r = g_boot.slots().finish_seal(job, record, sequence);
    checks.check(finished && r.status == image::UpdateStatus::not_newer && sequence == 5,
                 "the stepped commit verify passes the signed image (then: not newer than the running one)");
    checks.check(g_scratch.guide_count == 2, "the stepped verify loads its model");
    checks.check(PVG_TRUST_STEP_BUDGET == 0 || largest <= PVG_TRUST_STEP_BUDGET, "the largest verify step is within its budget");
    out.text("commit verify in steps: ").udec(steps).text(" steps, ").udec(total).text(" instructions in all, largest step ")
        .udec(largest).text(" (step ").udec(largest_at).text("; budget ").udec(PVG_TRUST_STEP_BUDGET).text(")").endl();
    sizes_line(out, sizeof(image::SealJob<>), sizeof(crypto::Ed25519Verifier));
  }

  // Refusals, each with its reason.
  fresh_board(bytes(pvg_trust_unsigned, pvg_trust_unsigned_end), 0);
  checks.check(!g_boot.load(g_engine).ok && slot0_reason() == image::Reason::unsigned_image,
               "an unsigned image is refused: unsigned_image");
  fresh_board(bytes(pvg_trust_signed_b, pvg_trust_signed_b_end), 0);
  checks.check(!g_boot.load(g_engine).ok && slot0_reason() == image::Reason::unknown_signing_key,
               "an image signed by another key is refused: unknown_signing_key");
  const auto a = bytes(pvg_trust_signed_a, pvg_trust_signed_a_end);
  std::memcpy(g_copy.data(), a.data(), a.size());
  const std::span<std::uint8_t> tampered(g_copy.data(), a.size());
  tampered[1000] ^= 0x01;  // a params byte
  image::seal_image(tampered);
  fresh_board(tampered, 0);
  mark = counter.begin();
  const bool tampered_boots = g_boot.load(g_engine).ok;
  const std::uint32_t refuse_instructions = counter.instructions_since(mark);
  checks.check(!tampered_boots && slot0_reason() == image::Reason::bad_signature,
               "a tampered image (SHA-256 resealed) is refused: bad_signature");
  out.text("boot refusing a tampered image: ").udec(refuse_instructions).text(" instructions").endl();
  fresh_board(a, 3);
  checks.check(!g_boot.load(g_engine).ok && slot0_reason() == image::Reason::security_version_too_low,
               "an image below the security counter is refused: security_version_too_low");
  checks.check(g_counter.value() == 3, "the counter is never lowered");
  return checks.summary();
}
