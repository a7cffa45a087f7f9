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

}  // namespace pvg::cortexm
