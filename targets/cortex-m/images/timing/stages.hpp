#pragma once

#include "pvg_fwdata.hpp"
#include "test_content.hpp"
#include "tick_counter.hpp"

namespace pvg::image_test {

// Instructions of each stage of the tick as GuideEngine::tick runs them, for either core:
// the scalar's GuideNumerics steps (arm state, rail, cart step, likelihood, weights) and
// the resultant, called one at a time on the engine's data. The float core's finer
// breakdown is print_breakdown (breakdown.hpp); this one is what the fixed-point core has.
void print_stages(const fwdata::Scenario& sc, Engine& engine, const TickCounter& counter) noexcept;

}  // namespace pvg::image_test
