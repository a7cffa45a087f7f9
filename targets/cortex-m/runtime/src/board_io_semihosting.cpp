// The QEMU boards' board_io: text and the exit status over semihosting.
#include "pvg/cortexm/board_io.hpp"
#include "pvg/cortexm/semihosting.hpp"

namespace pvg::cortexm {

void board_write(const char* text) noexcept { semihost::write(text); }

void board_exit(int status) noexcept { semihost::exit(status); }

}  // namespace pvg::cortexm
