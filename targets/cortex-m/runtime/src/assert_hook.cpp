// assert() — and with it Eigen's eigen_assert, which expands to assert() — ends in
// newlib's __assert_func, which prints with fiprintf (heap, syscalls). Defining it here
// keeps newlib's out of the link and sends failed assertions to the fault hook.
#include "pvg/cortexm/console.hpp"
#include "pvg/cortexm/runtime.hpp"

extern "C" [[noreturn]] void __assert_func(const char* file, int line, const char* function,
                                           const char* expression) {
  pvg::cortexm::console().flush();
  pvg::cortexm::console().text("assertion failed in ").text(function != nullptr ? function : "?").endl();
  pvg::cortexm::fatal(expression, file, line);
}
