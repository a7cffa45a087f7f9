// Footprint image: the runtime and the core (float on the M4F, fixed point on the M3) and
// nothing else — the bundled content (compiled in), one configure and ticks on a fixed joint
// state. Its arm-none-eabi-size is what the core costs a board in flash and RAM; it
// also reports the engine's static size, its RAM per guide, Gaussian and joint
// (ram_table.hpp) and the stack high-water mark of a tick.
#include "checks.hpp"
#include "pvg/board/board.hpp"
#include "pvg/cortexm/console.hpp"
#include "pvg/cortexm/runtime.hpp"
#include "ram_table.hpp"
#include "test_content.hpp"

namespace {
pvg::image_test::Engine g_engine;
}

int main() {
  using namespace pvg;
  auto& c = cortexm::console();
  image_test::Checks checks(true);
  checks.check(image_test::configure_engine(g_engine, fwdata::k_content_bundled) == Status::ok, "configure");
  const std::size_t stack_configure = cortexm::main_stack_used_bytes();
  cortexm::main_stack_repaint();
  const image_test::Engine::JointVector q = image_test::Engine::JointVector::Constant(math::cst<image_test::Engine::Scalar>(0.3));
  const image_test::Engine::JointVector qd = image_test::Engine::JointVector::Zero();
  bool finite = true;
  for (int k = 0; k < 100; ++k) finite = finite && math::is_finite(g_engine.tick(q, qd).torque_nm(0));
  checks.check(finite, "ticks give finite torques");
  c.text("footprint on ").text(board::kName).text(": sizeof(").text(image_test::kEngineName).text(") = ").udec(sizeof(image_test::Engine))
      .text(" B (limits ").dec(image_test::Engine::kMaxGuides).text("x").dec(image_test::Engine::kMaxGaussians)
      .text("x").dec(image_test::Engine::kMaxDof).text("), bundled content ").udec(sizeof(fwdata::k_content_bundled))
      .text(" B").endl();
  c.text("main stack high-water: ").udec(stack_configure).text(" B up to configure, ")
      .udec(cortexm::main_stack_used_bytes()).text(" B for main + tick").endl();
  image_test::print_ram_table(c);
  return checks.summary();
}
