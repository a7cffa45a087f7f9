// What the Cortex-M runtime offers the images built on it: the fault hook every
// software check ends in, and the main stack's high-water mark.
#pragma once

#include <cstddef>

namespace pvg::cortexm {

// Reports "FATAL: <what> at <file>:<line>" over semihosting and exits with
// semihost::kExitFault. assert() and Eigen's eigen_assert end here (see assert_hook.cpp).
[[noreturn]] void fatal(const char* what, const char* file, int line) noexcept;

// Bytes of the main stack used so far: the stack is painted at reset and this finds
// the deepest word that no longer holds the paint.
std::size_t main_stack_used_bytes() noexcept;
// Paints the unused part of the main stack again, so that the next
// main_stack_used_bytes() reports the depth reached from here on.
void main_stack_repaint() noexcept;
std::size_t main_stack_size_bytes() noexcept;

// The head room a main stack keeps above its deepest chain [B] (runtime.cmake sets it):
// an image's stack is sized as tools/stack-usage.py's worst chain plus this, the build
// checks that, and the QEMU app and timing tests fail when the painted high-water mark
// eats into it (docs/timing.md, "Stacks").
inline constexpr std::size_t kMainStackMarginBytes = PVG_MAIN_STACK_MARGIN_BYTES;

// True while the painted high-water mark leaves kMainStackMarginBytes of the main stack
// unused.
bool main_stack_margin_kept() noexcept;

}  // namespace pvg::cortexm
