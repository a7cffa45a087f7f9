# pvg_cortexm_runtime: the QEMU boards' runtime (runtime.cmake: the shared parts, plus
# the MPS2 vector table, semihosting as board_io, and mps2.ld). A real part builds its
# own with the same function (targets/stm32g4).
include(runtime.cmake)
pvg_add_cortexm_runtime(pvg_cortexm_runtime LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/src/mps2.ld
  SOURCES src/vectors.cpp src/semihosting.cpp src/board_io_semihosting.cpp)
add_library(pvg::cortexm_runtime ALIAS pvg_cortexm_runtime)
# The runtime defines hal::fatal (src/hal_fatal.cpp) and every image links it; the core
# library names this target for it (pvg/check.hpp).
add_library(pvg_board_fatal INTERFACE)
