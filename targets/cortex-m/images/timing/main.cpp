// Timing image: instructions per GuideEngine<float>::tick (mps2-an386) or
// GuideEngine<fixed::Scalar>::tick (mps2-an385, built with PVG_CORE_FIXED) on this board, counted with
// SysTick under QEMU's -icount shift=6 (deterministic: the same image gives the same
// counts on every run). Arguments (semihosting command line):
//   SCENARIO TICKS BUDGET   time one scenario; fail if any tick exceeds BUDGET instructions
//   all TICKS               time every scenario, no budget (the table in docs/timing.md)
//   breakdown SCENARIO      instructions per stage of the tick as GuideEngine::tick runs
//                           them (either core); on the float core also the finer stages
//                           and libm costs by path
//   swap SCENARIO [BUDGET]  instructions of a hot swap of the scenario's guide set
//                           (GuideEngine::swap_guides, app/guide_swap.hpp) after 100 ticks:
//                           every cart kept, then every cart new (its nearest-phase search),
//                           and the tick after each; then the all-new swap in the app's
//                           steps (the largest step, the install, the tick after; BUDGET
//                           bounds the larger of the two)
//   census SCENARIO TICKS   (census image only) which path every sinf/cosf call takes;
//                           fails if a worst_* tick does not reduce 6 of 7 joints' angles
//                           by Cody-Waite, or any by Payne-Hanek; and checks that the
//                           core's exp and log cost the same for every argument in range
// A scenario's joint states are replayed cyclically; engine resets happen on the first
// pass only, so the carts keep running. Prints the distribution of each scenario, then
// "N passed, N failed" (budget and sanity checks) and exits with the failed count.
#include <array>
#include <cmath>
#include <cstring>

#if !PVG_CORE_FIXED
#include "breakdown.hpp"
#endif
#include "stages.hpp"
#include "census.hpp"
#include "pvg/app/guide_swap.hpp"
#include "checks.hpp"
#include "distribution.hpp"
#include "pvg/board/board.hpp"
#include "pvg/cortexm/console.hpp"
#include "pvg/cortexm/runtime.hpp"
#include "pvg/cortexm/semihosting.hpp"
#include "test_content.hpp"
#include "tick_counter.hpp"

namespace {

using namespace pvg;
using cortexm::console;
using image_test::Engine;

constexpr int kMaxTicks = 20000;
std::array<std::uint32_t, kMaxTicks> g_samples;
Engine g_engine;

struct Args {
  char scenario[48] = "";
  int ticks = 10000;
  std::uint32_t budget = 0;  // 0: none
  bool breakdown = false;
  bool census = false;
  bool swap = false;
  bool ok = false;
};

// Next space-separated word of `line` from `pos`, zero-terminated in place; nullptr at the end.
char* next_word(char* line, std::size_t& pos) noexcept {
  while (line[pos] == ' ') ++pos;
  if (line[pos] == '\0') return nullptr;
  char* word = line + pos;
  while (line[pos] != ' ' && line[pos] != '\0') ++pos;
  if (line[pos] == ' ') line[pos++] = '\0';
  return word;
}

std::uint32_t to_number(const char* s) noexcept {
  std::uint32_t v = 0;
  for (; *s >= '0' && *s <= '9'; ++s) v = v * 10 + static_cast<std::uint32_t>(*s - '0');
  return *s == '\0' ? v : 0;
}

Args parse(char* line) noexcept {
  Args a;
  std::size_t pos = 0;
  const char* name = next_word(line, pos);
  const char* ticks = next_word(line, pos);
  const char* budget = next_word(line, pos);
  if (name != nullptr && std::strcmp(name, "breakdown") == 0 && ticks != nullptr) {
    std::strncpy(a.scenario, ticks, sizeof a.scenario - 1);
    a.breakdown = true;
    a.ok = true;
    return a;
  }
  if (name != nullptr && std::strcmp(name, "swap") == 0 && ticks != nullptr) {
    std::strncpy(a.scenario, ticks, sizeof a.scenario - 1);
    a.budget = budget != nullptr ? to_number(budget) : 0;  // of the stepped swap's largest poll
    a.swap = true;
    a.ok = true;
    return a;
  }
  if (name != nullptr && std::strcmp(name, "census") == 0 && ticks != nullptr && budget != nullptr) {
    std::strncpy(a.scenario, ticks, sizeof a.scenario - 1);
    a.ticks = static_cast<int>(to_number(budget));
    a.census = true;
    a.ok = a.ticks > 0;
    return a;
  }
  if (name == nullptr || ticks == nullptr) return a;
  std::strncpy(a.scenario, name, sizeof a.scenario - 1);
  a.ticks = static_cast<int>(to_number(ticks));
  a.budget = budget != nullptr ? to_number(budget) : 0;
  const bool all = std::strcmp(name, "all") == 0;
  a.ok = a.ticks > 0 && a.ticks <= kMaxTicks && (all || a.budget > 0);
  return a;
}

#if defined(PVG_TIMING_CENSUS)
// Runs `ticks` ticks, counting newlib sinf/cosf calls by path per tick (there are none: the
// chain uses the core's sincos_f32); prints the mean per tick and checks it. exp, log and
// sincos have one path over their range (check_exp_log_cost), so only their arguments'
// range matters: docs/timing.md.
void run_census(const fwdata::Scenario& sc, int ticks, const image_test::TickCounter& counter,
                image_test::Checks& checks) noexcept {
  image_test::PathCensus total;
  for (int k = 0; k < ticks; ++k) {
    const fwdata::Input& in = sc.inputs[k % sc.step_count];
    image_test::prepare_step(g_engine, in, k < sc.step_count);
    const Engine::JointVector q = image_test::joint_positions(in);
    const Engine::JointVector qd = image_test::joint_velocities(in);
    image_test::census_start();
    g_engine.tick(q, qd);
    const image_test::PathCensus c = image_test::census_stop();
    total.trig_small += c.trig_small;
    total.trig_quick += c.trig_quick;
    total.trig_medium += c.trig_medium;
    total.trig_huge += c.trig_huge;
  }
  auto& c = console();
  const auto per_tick = [&](std::uint32_t n) -> cortexm::Console& {
    return c.udec(n / static_cast<std::uint32_t>(ticks)).text(".").udec(n * 10u / static_cast<std::uint32_t>(ticks) % 10u);
  };
  c.text("census ").text(sc.name).text(" ticks=").dec(ticks).text(", per tick:").endl();
  c.text("  sinf+cosf: |x|<=pi/4 ");
  per_tick(total.trig_small).text(", <3pi/4 ");
  per_tick(total.trig_quick).text(", Cody-Waite ");
  per_tick(total.trig_medium).text(", Payne-Hanek ");
  per_tick(total.trig_huge).endl();
  // The chain takes sin and cos from the core's sincos_f32 (one path for every angle; its
  // cost is checked below), so the tick calls newlib's sinf/cosf never, whatever the angles.
  checks.check(total.trig_small + total.trig_quick + total.trig_medium + total.trig_huge == 0,
               "no newlib sinf/cosf in the tick (the core's sincos_f32), so no Payne-Hanek");
  image_test::check_exp_log_cost(counter, checks);
}
#endif

// Runs `ticks` ticks of the scenario; fills g_samples[0..ticks) with instruction counts.
// Returns false if any output was not finite (the tick must compute, not bail out).
bool run(const fwdata::Scenario& sc, int ticks, const image_test::TickCounter& counter) noexcept {
  bool finite = true;
  for (int k = 0; k < ticks; ++k) {
    const fwdata::Input& in = sc.inputs[k % sc.step_count];
    image_test::prepare_step(g_engine, in, k < sc.step_count);
    const Engine::JointVector q = image_test::joint_positions(in);
    const Engine::JointVector qd = image_test::joint_velocities(in);
    asm volatile("" ::"r"(&q), "r"(&qd) : "memory");  // the inputs are ready before the mark
    const std::uint32_t mark = counter.begin();
    const Engine::Output& out = g_engine.tick(q, qd);
    g_samples[static_cast<std::size_t>(k)] = counter.instructions_since(mark);
    for (int j = 0; j < Engine::kMaxDof; ++j) finite = finite && math::is_finite(out.torque_nm(j));
  }
  return finite;
}

// The guide set a swap writes back (the scenario's own), as the app's swap reads it: the
// guides' records as an image holds them in its flash slot, and the board's index of them
// (image::ImageIndex); each guide loaded into the engine's form (image::load_engine_guide),
// as ImageBoot::load_guide and ControllerApp do: on the float board read back into one
// guide's float scratch model and compiled, on the fixed-point board (PVG_FIXED_FORM_ONLY)
// read from the image's fixed-point form, written here after the float records as
// `pvg pack --fixed-form` writes it (converted once by the loader, before the timing). The
// board reads its flash through hal::Flash (a memcpy behind a virtual call); here the
// records are in RAM, read through a SpanSource (a memcpy).
#if PVG_CORE_FIXED
constexpr std::size_t kSwapFixedBytes = Engine::kMaxGuides * image::fixed_guide_bytes(Engine::kMaxGaussians);
#else
constexpr std::size_t kSwapFixedBytes = 0;
#endif
std::array<std::uint8_t, Engine::kMaxGuides * image::guide_record_bytes(Engine::kMaxGaussians) + kSwapFixedBytes>
    g_swap_records;
image::ImageIndex<> g_swap_index;
GmrModel<float, Engine::kMaxGaussians> g_swap_source;  // one guide, while its records are written
#if PVG_CORE_FIXED
fixed::GuideModel<Engine::kMaxGaussians> g_swap_fixed;
#endif

void write_swap_records(const fwdata::Content& content) noexcept {
  std::uint32_t at = 0;
  g_swap_index.params = image_test::params_of(content.params);
  g_swap_index.guide_count = content.guide_count;
  for (int n = 0; n < content.guide_count; ++n) {
    image_test::model_of(content.guides[n], g_swap_source);
    image::GuideHead head;
    head.id = static_cast<std::uint16_t>(n + 1);
    head.gaussian_count = static_cast<std::uint8_t>(g_swap_source.count);
    g_swap_index.guides[static_cast<std::size_t>(n)] = {head.id, head.gaussian_count, at, 0};
    (void)wire::encode(head, std::span<std::uint8_t>(g_swap_records.data() + at, image::kGuideHeadBytes));
    at += static_cast<std::uint32_t>(image::kGuideHeadBytes);
    for (int e = 0; e < g_swap_source.count; ++e) {
      (void)wire::encode(image::gaussian_record(g_swap_source.components[static_cast<std::size_t>(e)]),
                         std::span<std::uint8_t>(g_swap_records.data() + at, image::kGaussianBytes));
      at += static_cast<std::uint32_t>(image::kGaussianBytes);
    }
  }
#if PVG_CORE_FIXED
  g_swap_index.fixed_form_offset = at;  // its guides only: the swap reads no more of it
  const double floor_m2 = static_cast<double>(g_swap_index.params.cov_floor_m2);
  for (int n = 0; n < content.guide_count; ++n) {
    image_test::model_of(content.guides[n], g_swap_source);
    if (fixed::to_fixed_model(convert_model<double>(g_swap_source), floor_m2, g_swap_fixed) != fixed::LoadError::ok) {
      return;  // the install then refuses the guide: the check fails
    }
    auto& index = g_swap_index.guides[static_cast<std::size_t>(n)];
    index.fixed_record_offset = at;
    const image::FixedGuideHead head{index.id, index.gaussian_count, static_cast<std::uint8_t>(g_swap_fixed.cov_scale)};
    (void)wire::encode(head, std::span<std::uint8_t>(g_swap_records.data() + at, image::kFixedGuideHeadBytes));
    at += static_cast<std::uint32_t>(image::kFixedGuideHeadBytes);
    for (int e = 0; e < g_swap_fixed.count; ++e) {
      (void)wire::encode(image::fixed_gaussian_record(g_swap_fixed.components[static_cast<std::size_t>(e)]),
                         std::span<std::uint8_t>(g_swap_records.data() + at, image::kFixedGaussianBytes));
      at += static_cast<std::uint32_t>(image::kFixedGaussianBytes);
    }
  }
#endif
}

// The swaps' model source (a lambda, so that the engine's loop calls it inline).
constexpr auto load_swap_model = [](int n, Engine::Model& out) noexcept {
  return image::load_engine_guide<Engine::Scalar, DefaultLimits>(image::SpanSource(g_swap_records), g_swap_index, n, out);
};

Engine::Model g_search_model;  // the app's SwapSearch holds the guide it searches

// The same all-new swap as the app runs it (app/guide_swap.hpp): over idle polls, one
// bounded step each — the hand's kinematics; per new guide its model read back and loaded
// (load_swap_model, as SwapSearch::step) and its nearest-phase search by
// kSwapEvaluationsPerPoll rail evaluations — then the install between two ticks
// (install_guides, every guide read back and loaded: no search in it).
// Prints the largest step and the install.
void run_stepped_swap(int guides, const Engine::JointVector& q, const Engine::JointVector& qd,
                      const image_test::TickCounter& counter, image_test::Checks& checks, std::uint32_t budget) noexcept {
  auto& c = console();
  std::array<Engine::Phase, Engine::kMaxGuides> phase{};
  std::uint32_t steps = 0, largest = 0;
  const auto timed = [&](auto&& step) noexcept {
    const std::uint32_t mark = counter.begin();
    step();
    const std::uint32_t n = counter.instructions_since(mark);
    largest = n > largest ? n : largest;
    ++steps;
  };
  Engine::Arm hand{};
  timed([&] { hand = g_engine.hand_at(q); });
  for (int n = 0; n < guides; ++n) {
    timed([&] { (void)load_swap_model(n, g_search_model); });
    Engine::PhaseSearch search;
    bool done = false;
    while (!done) timed([&] { done = g_engine.search_phase(search, g_search_model, hand, app::kSwapEvaluationsPerPoll); });
    phase[static_cast<std::size_t>(n)] = search.phase();
  }
  std::array<int, Engine::kMaxGuides> from{};
  from.fill(-1);
  asm volatile("" ::"r"(&phase), "r"(&from) : "memory");
  std::uint32_t mark = counter.begin();
  const Status s = g_engine.install_guides(guides, load_swap_model, from, phase);
  const std::uint32_t install = counter.instructions_since(mark);
  mark = counter.begin();
  g_engine.tick(q, qd);
  const std::uint32_t tick = counter.instructions_since(mark);
  checks.check(s == Status::ok && g_engine.guide_count() == guides, "stepped swap installs");
  if (budget != 0) {
    checks.check(largest <= budget && install <= budget, "the stepped swap's largest poll (a step or the install) within its budget");
  }
  c.text("swap stepped guides=").dec(guides).text(" steps=").udec(steps).text(" largest_step=").udec(largest)
      .text(" install=").udec(install).text(" tick_after=").udec(tick).text(" (").dec(app::kSwapEvaluationsPerPoll)
      .text(" rail evaluations a step)").endl();
}

// A hot swap of the scenario's guide set after 100 ticks, counted: every cart kept, then
// every cart new; each followed by one counted tick.
void run_swap(const fwdata::Scenario& sc, const image_test::TickCounter& counter, image_test::Checks& checks,
              std::uint32_t budget) noexcept {
  auto& c = console();
  const int guides = g_engine.guide_count();
  for (int k = 0; k < 100; ++k) {
    const fwdata::Input& in = sc.inputs[k % sc.step_count];
    image_test::prepare_step(g_engine, in, k < sc.step_count);
    g_engine.tick(image_test::joint_positions(in), image_test::joint_velocities(in));
  }
  write_swap_records(*sc.content);
  const fwdata::Input& in = sc.inputs[100 % sc.step_count];
  const Engine::JointVector q = image_test::joint_positions(in);
  const Engine::JointVector qd = image_test::joint_velocities(in);
  for (const bool keep : {true, false}) {
    std::array<int, Engine::kMaxGuides> from{};
    for (int n = 0; n < Engine::kMaxGuides; ++n) from[static_cast<std::size_t>(n)] = keep ? n : -1;
    asm volatile("" ::"r"(&q), "r"(&from) : "memory");
    std::uint32_t mark = counter.begin();
    const Status s = g_engine.swap_guides(guides, load_swap_model, from, q);
    const std::uint32_t swap = counter.instructions_since(mark);
    mark = counter.begin();
    g_engine.tick(q, qd);
    const std::uint32_t tick = counter.instructions_since(mark);
    checks.check(s == Status::ok && g_engine.guide_count() == guides, "swap");
    c.text("swap ").text(sc.name).text(keep ? " kept" : " new").text(" guides=").dec(guides).text(" swap=")
        .udec(swap).text(" tick_after=").udec(tick).endl();
  }
  run_stepped_swap(guides, q, qd, counter, checks, budget);
}

}  // namespace

int main() {
  char line[128];
  cortexm::semihost::command_line(line, sizeof line);
  const Args args = parse(line);
  auto& c = console();
  if (!args.ok) {
    c.text("usage: SCENARIO TICKS BUDGET | all TICKS | breakdown SCENARIO | swap SCENARIO (TICKS <= ").dec(kMaxTicks).text(")").endl();
    return 1;
  }
  image_test::TickCounter counter;
  counter.start();
  c.text("timing on ").text(board::kName).text(" (").text(board::kCore).text("), ").text(image_test::kEngineName)
      .text("::tick, limits ")
      .dec(Engine::kMaxGuides).text("x").dec(Engine::kMaxGaussians).text("x").dec(Engine::kMaxDof)
      .text("; markers cost ").udec(counter.marker_overhead_counts()).text(" SysTick counts (subtracted)").endl();

  image_test::Checks checks(true);
  bool found = false;
  for (const fwdata::Scenario* sc : fwdata::kScenarios) {
    const bool all = std::strcmp(args.scenario, "all") == 0;
    if (!all && std::strcmp(args.scenario, sc->name) != 0) continue;
    found = true;
    const Status s = image_test::configure_engine(g_engine, *sc->content);
    if (!checks.check(s == Status::ok, "configure")) continue;
    if (args.census) {
#if defined(PVG_TIMING_CENSUS)
      run_census(*sc, args.ticks, counter, checks);
#else
      checks.check(false, "census needs the census image (pvg_timing_census)");
#endif
      continue;
    }
    if (args.swap) {
      run_swap(*sc, counter, checks, args.budget);
      continue;
    }
    if (args.breakdown) {
      image_test::print_stages(*sc, g_engine, counter);
#if !PVG_CORE_FIXED
      image_test::print_breakdown(*sc, g_engine, counter);
      image_test::print_math_costs(counter);
#endif
      continue;
    }
    const bool finite = run(*sc, args.ticks, counter);
    checks.check(finite, "every tick's torques finite");
    const std::span<std::uint32_t> samples(g_samples.data(), static_cast<std::size_t>(args.ticks));
    const image_test::Distribution d = image_test::summarise(samples);
    c.text("timing ").text(sc->name).text(" ticks=").dec(args.ticks).text(" states=").dec(sc->step_count)
        .text(" min=").udec(d.min).text(" median=").udec(d.median).text(" mean=").udec(d.mean)
        .text(" p99=").udec(d.p99).text(" p99.99=").udec(d.p9999).text(" max=").udec(d.max).endl();
    c.text("  ").text(sc->summary).endl();
    image_test::print_histogram(samples, c);
    if (args.budget != 0) {
      c.text("  budget ").udec(args.budget).text(" instructions, worst tick ").udec(d.max).text(" (")
          .udec(100u * d.max / args.budget).text(" %)").endl();
      checks.check(d.max <= args.budget, "worst tick within the instruction budget");
    }
  }
  checks.check(found, "scenario exists");
  c.text("main stack used: ").udec(cortexm::main_stack_used_bytes()).text(" B of ")
      .udec(cortexm::main_stack_size_bytes()).text(" B").endl();
  checks.check(cortexm::main_stack_margin_kept(), "the main stack keeps its margin");
  return checks.summary();
}
