#pragma once

namespace pvg::image_test {

// Triggers the named fault (undefined, bus, divzero, stack-overflow, assert, eigen-assert);
// returns a failure status only if the name is unknown or the fault did not happen.
int trigger_fault(const char* kind) noexcept;

}  // namespace pvg::image_test
