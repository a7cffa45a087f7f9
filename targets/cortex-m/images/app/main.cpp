// The controller app test: the real ControllerApp, booted from the board's image flash
// (a packed image `pvg pack` made at build time, placed in slot 0), run against the
// CiA 402 drive feedback the host recorded (pvg-fwdata app): the feedback frames go in
// through the CAN frame queue at the times they reached the host's app; every frame the
// app sends and its state after every poll are checked against the host's.
//
// Tolerances. The fixed-point core (mps2-an385) computes in integers: the host and the
// board must agree bit for bit, every byte of every frame. The float core (mps2-an386)
// differs from the host's only by newlib's float libm against glibc's (a few ulp in
// expf/sinf/cosf): a command's torque may then round to the neighbouring ‰, so command
// torques are compared within kTorqueTolerancePermille and telemetry frames (forces,
// phases, weights rounded to their wire units) by identifier and length; all other
// frames (NMT, SYNC, SDO, controlwords, acks, events) byte for byte.
//
// The upload variant (pvg_app_upload_test, PVG_APP_UPLOAD): the recorded run also carries an
// uploader on the host link (0x6A0/0x6A1, ISO-TP) sending the image plus one new guide as the
// next sequence while the app runs; the app's update session writes it into slot 1 through
// the board's flash driver, validates it, the app hot swaps the new set in between two ticks
// and confirms it after the recorded number of healthy cycles. The replayed uploader frames
// are the host's: they match only if the board answered every request as the host's app did,
// which the frame comparison checks. It reports the instructions of the swap poll and of the
// largest poll while the update ran.
//
// With the argument `corrupt` the image test instead flips one bit of the packed image in
// slot 0 (bit rot in flash) before boot: the firmware's validator must refuse it, the app
// must latch boot_failed and send nothing.
//
// Clock: the app sees the recorded poll times (a replay clock), not SysTick, so that its
// deadlines fall exactly where the host's did; the board clock itself is checked by the
// bring-up image. SysTick counts the instructions of every poll instead (-icount shift=6,
// tick_counter.hpp), and every frame the app sends goes into one SHA-256: the printed
// digest and counts let two builds be compared (a refactor must keep both).
#include <cstdint>
#include <cstring>
#include <span>

#include "checks.hpp"
#include "pvg/app/controller_app.hpp"
#include "pvg/app/image_boot.hpp"
#if PVG_APP_UPLOAD
#include "pvg/app/update_session.hpp"
#endif
#include "pvg/board/board.hpp"
#include "pvg/can/pdo.hpp"
#include "pvg/cortexm/board_hal.hpp"
#include "pvg/cortexm/console.hpp"
#include "pvg/cortexm/runtime.hpp"
#include "pvg/cortexm/semihosting.hpp"
#include "pvg/crypto/sha256.hpp"
#include "pvg/fixed/engine.hpp"
#include "pvg_fwapp.hpp"
#include "tick_counter.hpp"

namespace {

using namespace pvg;
#if PVG_APP_FIXED
using Scalar = fixed::Scalar;
constexpr int kTorqueTolerancePermille = 0;
constexpr bool kExactFrames = true;
#else
using Scalar = float;
constexpr int kTorqueTolerancePermille = 2;
constexpr bool kExactFrames = false;
#endif
using App = app::ControllerApp<Scalar>;

// The replay clock: the time of the recorded poll.
class ReplayClock final : public hal::Clock {
 public:
  hal::Micros now_us() noexcept override { return t_us_; }
  void set(hal::Micros t) noexcept { t_us_ = t; }

 private:
  hal::Micros t_us_ = 0;
};

hal::CanFrame frame_of(const pvg_fwapp::Frame& f) noexcept {
  hal::CanFrame c;
  c.id = f.id;
  c.extended = (f.flags & 1u) != 0;
  c.fd = (f.flags & 2u) != 0;
  c.bit_rate_switch = (f.flags & 4u) != 0;
  c.length = f.length;
  for (std::uint8_t i = 0; i < f.length; ++i) c.data[i] = pvg_fwapp::kBytes[f.data_at + i];
  return c;
}

bool same_bytes(const hal::CanFrame& a, const hal::CanFrame& b) noexcept {
  if (a.id != b.id || a.extended != b.extended || a.fd != b.fd || a.bit_rate_switch != b.bit_rate_switch ||
      a.length != b.length) {
    return false;
  }
  for (std::uint8_t i = 0; i < a.length; ++i) {
    if (a.data[i] != b.data[i]) return false;
  }
  return true;
}

bool is_telemetry(std::uint32_t id) noexcept {
  return id == can::id::kHostStatus || id == can::id::kHostForce || id == can::id::kHostGuide;
}

struct Tally {
  std::uint32_t commands = 0, frames = 0, exact = 0, telemetry_differing = 0, state_mismatches = 0;
  int max_torque_diff = 0;
  std::uint32_t first_bad_step = 0xFFFFFFFFu;
  std::uint64_t poll_instructions = 0;
  std::uint32_t max_poll_instructions = 0;
  std::uint32_t max_poll_at = 0;       // its poll's index
  std::uint8_t max_poll_state = 0;     // the app's state before it
  std::uint64_t tick_poll_instructions = 0;  // polls that ran the engine on a cycle
  std::uint32_t tick_polls = 0, max_tick_poll_instructions = 0;
};

// Every sent frame as its header (id, flags, length) and payload.
void digest_frame(crypto::Sha256& h, const hal::CanFrame& f) noexcept {
  const std::uint8_t head[6] = {static_cast<std::uint8_t>(f.id), static_cast<std::uint8_t>(f.id >> 8),
                                static_cast<std::uint8_t>(f.id >> 16), static_cast<std::uint8_t>(f.id >> 24),
                                static_cast<std::uint8_t>((f.extended ? 1u : 0u) | (f.fd ? 2u : 0u) |
                                                          (f.bit_rate_switch ? 4u : 0u)),
                                f.length};
  h.update(head);
  h.update(std::span<const std::uint8_t>(f.data.data(), f.length));
}

// Compares one sent frame with the host's; false on a mismatch beyond the tolerance.
bool compare(const hal::CanFrame& got, const hal::CanFrame& want, Tally& t) noexcept {
  ++t.frames;
  if (same_bytes(got, want)) {
    ++t.exact;
    if (got.id == can::id::kCommandFd) ++t.commands;
    return true;
  }
  if (kExactFrames || got.id != want.id || got.length != want.length || got.fd != want.fd) return false;
  if (is_telemetry(got.id)) {
    ++t.telemetry_differing;
    return true;
  }
  if (got.id != can::id::kCommandFd) return false;
  ++t.commands;
  for (int n = 1; n <= pvg_fwapp::kDrives; ++n) {
    can::DriveCommand a, b;
    std::uint8_t ca = 0, cb = 0;
    if (can::decode_command(got, can::BusProfile::fd, static_cast<can::NodeId>(n), pvg_fwapp::kDrives, a, ca) !=
            can::PdoDecode::ok ||
        can::decode_command(want, can::BusProfile::fd, static_cast<can::NodeId>(n), pvg_fwapp::kDrives, b, cb) !=
            can::PdoDecode::ok) {
      return false;
    }
    if (a.controlword != b.controlword || ca != cb) return false;
    const int d = a.torque_permille > b.torque_permille ? a.torque_permille - b.torque_permille
                                                        : b.torque_permille - a.torque_permille;
    if (d > t.max_torque_diff) t.max_torque_diff = d;
    if (d > kTorqueTolerancePermille) return false;
  }
  return true;
}

App::Config app_config() noexcept {
  App::Config c;
  c.drives = pvg_fwapp::kDrives;
  c.profile = can::BusProfile::fd;
  c.rates = {pvg_fwapp::kNominalBps, pvg_fwapp::kDataBps};
  for (int j = 0; j < c.drives; ++j) {
    c.joints[static_cast<std::size_t>(j)].torque_limit_nm = math::cst<Scalar>(pvg_fwapp::kTorqueLimitNm[j]);
  }
  if constexpr (pvg_fwapp::kUpload) {  // as pvg-fwdata app --upload-guides set the host's app
    c.hot_swap = true;
    c.trial_confirm_cycles = pvg_fwapp::kConfirmCycles;
  }
  return c;
}

constexpr hal::FlashGeometry kGeometry = cortexm::kImageFlashGeometry;
static_assert(kGeometry.sector_size_bytes == pvg_fwapp::kSectorBytes && kGeometry.sector_count == pvg_fwapp::kSectors &&
                  kGeometry.program_unit_bytes == pvg_fwapp::kProgramUnit,
              "the host wrote the image flash with another geometry");

cortexm::MemoryFlash g_flash(cortexm::image_flash_region(), kGeometry);
cortexm::FrameQueuePort<64, 32> g_port;
ReplayClock g_clock;
cortexm::CmsdkWatchdog g_watchdog(board::kCoreClockHz);
cortexm::ConsoleLog g_log;
app::ImageBoot<Scalar> g_boot(g_flash, image::split_in_halves(kGeometry));
App g_app(app::AppHal{g_port, g_clock, g_watchdog, g_log},
          app_config(), g_boot);
#if PVG_APP_UPLOAD
app::UpdateConfig update_config() noexcept {
  app::UpdateConfig c;
  c.profile = can::BusProfile::fd;
  return c;
}
app::UpdateSession g_session(g_flash, g_boot, update_config());
#endif

// Where the update's polls went (the upload variant).
struct UpdateTally {
  std::uint32_t swap_step = 0xFFFFFFFFu, swap_poll_instructions = 0;
  std::uint32_t update_polls = 0, max_update_poll_instructions = 0;  // from the first upload frame to the confirm
  std::uint32_t max_update_tick_poll_instructions = 0;
  std::uint8_t max_update_poll_state = 0;  // the session's state (can::UpdateState) before the largest
};

}  // namespace

namespace {
// Bit rot in slot 0: one bit of the image's guide data flipped, as the flash could hold
// it (a direct store: programming can only clear bits, and rot is no programming).
int run_corrupted() noexcept {
  using pvg::image_test::Checks;
  Checks checks(true);
  std::span<std::uint8_t> region = cortexm::image_flash_region();
  constexpr std::size_t kByte = 700;  // inside the first guide's Gaussians (image ≈ 1.6 KB)
  region[kByte] = static_cast<std::uint8_t>(region[kByte] ^ 0x10u);
  std::uint32_t sent = 0;
  for (int k = 0; k < 100; ++k) {
    g_clock.set(static_cast<hal::Micros>(k) * 100);
    g_app.poll();
    hal::CanFrame f;
    while (g_port.take_sent(f)) ++sent;
  }
  const image::SlotState s0 = g_boot.last_boot().slots[0].state;
  cortexm::console().text("slot 0: ").text(image::to_string(s0)).text("; slot 1: ")
      .text(image::to_string(g_boot.last_boot().slots[1].state)).endl();
  checks.check(!g_boot.last_boot().ok(), "no slot boots");
  checks.check(s0 == image::SlotState::invalid_image || s0 == image::SlotState::commit_mismatch,
               "slot 0 refused: its image no longer matches its digest");
  checks.check(g_app.state() == app::AppState::fault && g_app.fault_cause() == app::FaultCause::boot_failed,
               "the app latched boot_failed");
  checks.check(!g_app.boot_result().ok && (g_app.boot_result().code & 0x8000u) != 0, "boot result names the slots");
  checks.check(sent == 0, "nothing sent on the bus");
  checks.check(!g_watchdog.started(), "the watchdog was never started (no cyclic operation)");
  return checks.summary();
}
}  // namespace

int main() {
  using pvg::image_test::Checks;
  auto& out = cortexm::console();
  char line[32] = "";
  cortexm::semihost::command_line(line, sizeof line);
  if (std::strcmp(line, "corrupt") == 0) return run_corrupted();
  Checks checks(false);
  out.text("app test on ").text(board::kName).text(" (").text(board::kCore).text(", ").text(pvg_fwapp::kScalar)
      .text(" core): ").udec(sizeof(pvg_fwapp::kSteps) / sizeof(pvg_fwapp::kSteps[0])).text(" recorded polls").endl();
  checks.check(g_flash.fits(), "the image-flash region holds the slot geometry");

#if PVG_APP_UPLOAD
  g_app.attach_update(g_session);
#endif
  Tally tally;
  UpdateTally update;
  bool update_seen = false, update_over = false;
  crypto::Sha256 sent_digest;
  image_test::TickCounter counter;
  counter.start();
  std::uint32_t bad_steps = 0, step_index = 0;
  bool reached_running = false;
  for (const pvg_fwapp::Step& s : pvg_fwapp::kSteps) {
    g_clock.set(s.t_us);
    for (std::uint32_t k = 0; k < s.rx_count; ++k) {
      const pvg_fwapp::Frame& rx = pvg_fwapp::kRx[s.rx_first + k];
      update_seen = update_seen || rx.id == can::id::kIsoTpHostToApp;
      g_port.inject(frame_of(rx));
    }
    const std::uint32_t cycles_before = g_app.last_cycle().index;
    const std::uint32_t swaps_before = g_app.swaps();
#if PVG_APP_UPLOAD
    const auto session_before = static_cast<std::uint8_t>(g_session.state());
#else
    const std::uint8_t session_before = 0;
#endif
    const auto state_before = static_cast<std::uint8_t>(g_app.state());
    const std::uint32_t mark = counter.begin();
    g_app.poll();
    const std::uint32_t poll_instructions = counter.instructions_since(mark);
    tally.poll_instructions += poll_instructions;
    if (poll_instructions > tally.max_poll_instructions) {
      tally.max_poll_instructions = poll_instructions;
      tally.max_poll_at = step_index;
      tally.max_poll_state = state_before;
    }
    const bool tick_poll = g_app.last_cycle().index != cycles_before && g_app.last_cycle().ticked;
    if (tick_poll) {
      ++tally.tick_polls;
      tally.tick_poll_instructions += poll_instructions;
      if (poll_instructions > tally.max_tick_poll_instructions) tally.max_tick_poll_instructions = poll_instructions;
    }
    if (g_app.swaps() != swaps_before) {
      update.swap_step = step_index;
      update.swap_poll_instructions = poll_instructions;
    }
    if (update_seen && !update_over) {
      ++update.update_polls;
      if (poll_instructions > update.max_update_poll_instructions) {
        update.max_update_poll_instructions = poll_instructions;
        update.max_update_poll_state = session_before;
      }
      if (tick_poll && poll_instructions > update.max_update_tick_poll_instructions) {
        update.max_update_tick_poll_instructions = poll_instructions;
      }
      update_over = g_app.swaps() != 0 && !g_app.on_trial();  // confirmed
    }
    bool ok = true;
    std::uint32_t sent = 0;
    hal::CanFrame f;
    while (g_port.take_sent(f)) {
      digest_frame(sent_digest, f);
      if (sent < s.tx_count) {
        ok = compare(f, frame_of(pvg_fwapp::kTx[s.tx_first + sent]), tally) && ok;
      } else {
        ok = false;  // more frames than the host sent
      }
      ++sent;
    }
    ok = ok && sent == s.tx_count;
    if (static_cast<std::uint8_t>(g_app.state()) != s.state) {
      ++tally.state_mismatches;
      ok = false;
    }
    reached_running = reached_running || g_app.state() == app::AppState::running;
    if (!ok) {
      if (bad_steps < 5) {
        out.text("poll ").udec(step_index).text(" at ").udec(s.t_us).text(" us: sent ").udec(sent).text(" frames (host ")
            .udec(s.tx_count).text("), state ").udec(static_cast<std::uint8_t>(g_app.state())).text(" (host ")
            .udec(s.state).text(")").endl();
      }
      ++bad_steps;
    }
    ++step_index;
  }
  g_watchdog.stop();

  checks.check(g_boot.last_boot().ok() && g_boot.last_boot().slot == 0, "booted the packed image from slot 0");
  checks.check(g_app.boot_result().ok, "the engine took the image's model");
  checks.check(g_app.engine().guide_count() >= 1, "the image's guides are loaded");
  checks.check(reached_running, "every drive reached Operation Enabled and the app ran");
  checks.check(bad_steps == 0, "every poll sent the host's frames and ended in the host's state");
  checks.check(tally.state_mismatches == 0, "the app's state after every poll is the host's");
  checks.check(tally.commands >= pvg_fwapp::kRunningCycles, "a command frame every cycle");
  checks.check(g_app.mode() == GuideMode::soft, "the host's mode change (soft) took effect");
  checks.check(g_app.state() == app::AppState::running, "still running at the end (no fault latched)");
  checks.check(g_watchdog.kicks() >= pvg_fwapp::kRunningCycles, "the watchdog was kicked every cycle");
  checks.check(g_port.rx_overruns() == 0, "no receive-queue overrun");
  checks.check(g_app.counter(app::Counter::overrun) == pvg_fwapp::kHostOverruns &&
                   g_app.counter(app::Counter::feedback_missing) == pvg_fwapp::kHostFeedbackMissing,
               "overrun and missing-feedback counts are the host's");
#if PVG_APP_UPLOAD
  checks.check(g_app.counter(app::Counter::overrun) == 0 && g_app.counter(app::Counter::feedback_missing) == 0,
               "no cycle overran and no feedback went missing while the update ran");
  checks.check(g_session.commits() == 1, "the upload was committed into slot 1");
  checks.check(g_app.swaps() == 1 && g_app.last_swap() == app::SwapCheck::ok, "the new guide set was hot swapped in");
  checks.check(update.swap_step == pvg_fwapp::kSwapStep, "at the host's poll");
  checks.check(g_app.engine().guide_count() == pvg_fwapp::kGuidesAfter, "the new set's guides are running");
  checks.check(!g_app.on_trial(), "the swapped-in image was confirmed");
  const image::SlotReport slot1 = g_boot.slots().inspect(1);
  checks.check(slot1.state == image::SlotState::valid && slot1.trial == image::TrialState::permanent &&
                   slot1.sequence == g_boot.slots().inspect(0).sequence + 1,
               "slot 1 holds the new image, confirmed, as the next sequence");
  out.text("update: ").udec(pvg_fwapp::kUploadBytes).text(" B uploaded from cycle ").udec(pvg_fwapp::kUploadAt)
      .text(", swapped in at cycle ").udec(pvg_fwapp::kSwapAt).text(" (").udec(static_cast<std::uint32_t>(g_app.engine().guide_count()))
      .text(" guides), confirmed at cycle ").udec(pvg_fwapp::kConfirmedAt).endl();
  out.text("update polls ").udec(update.update_polls).text(": largest ").udec(update.max_update_poll_instructions)
      .text(" instructions (session state ").udec(update.max_update_poll_state).text(" before it)")
      .text(", largest with a tick ").udec(update.max_update_tick_poll_instructions)
      .text("; swap poll ").udec(update.swap_poll_instructions).text(" instructions").endl();
#endif
  out.text("polls ").udec(step_index).text(", bad ").udec(bad_steps).text("; frames sent ").udec(tally.frames)
      .text(", byte-exact ").udec(tally.exact).text(", commands ").udec(tally.commands).text(", telemetry rounding ")
      .udec(tally.telemetry_differing).text(", max torque difference ").udec(static_cast<std::uint32_t>(tally.max_torque_diff))
      .text(" permille; watchdog kicks ").udec(g_watchdog.kicks()).text("; cycles ").udec(g_app.last_cycle().index)
      .endl();
  const crypto::Sha256Digest d = sent_digest.finish();
  char hex[2 * d.size() + 1] = {};
  for (std::size_t i = 0; i < d.size(); ++i) {
    hex[2 * i] = "0123456789abcdef"[d[i] >> 4];
    hex[2 * i + 1] = "0123456789abcdef"[d[i] & 0xFu];
  }
  out.text("sent frames SHA-256 ").text(hex).endl();
  out.text("poll instructions: total ").udec(static_cast<std::uint32_t>(tally.poll_instructions)).text(", largest poll ")
      .udec(tally.max_poll_instructions).text(" (poll ").udec(tally.max_poll_at).text(", app state ")
      .udec(tally.max_poll_state).text(" before it)").endl();
  out.text("engine-tick polls: ").udec(tally.tick_polls).text(", instructions total ")
      .udec(static_cast<std::uint32_t>(tally.tick_poll_instructions)).text(", largest ")
      .udec(tally.max_tick_poll_instructions).endl();
  out.text("main stack used: ").udec(cortexm::main_stack_used_bytes()).text(" B of ")
      .udec(cortexm::main_stack_size_bytes()).text(" B").endl();
  checks.check(cortexm::main_stack_margin_kept(), "the main stack keeps its margin (boot, updates, ticks)");
  return checks.summary();
}
