#pragma once

#include "checks.hpp"
#include "pvg_fwdata.hpp"
#include "test_content.hpp"
#include "tick_counter.hpp"

namespace pvg::image_test {

// Instructions of each stage of the tick, measured by calling the core's stage
// functions one at a time on the engine's data, and of the libm calls on the paths
// the tick uses. Prints one line per stage; the sum is compared with the whole tick.
void print_breakdown(const fwdata::Scenario& sc, Engine& engine, const TickCounter& counter) noexcept;
void print_math_costs(const TickCounter& counter) noexcept;
// The core's exp (math/float_functions.hpp) runs the same instructions for every argument
// in [−103.97, 88.72), subnormal results included, log for every normal x and sincos for
// every angle: so a worst case needs only its arguments in range, not on a slow path.
// Prints and checks all three.
void check_exp_log_cost(const TickCounter& counter, Checks& checks) noexcept;

}  // namespace pvg::image_test
