# The STM32G4 FDCAN driver's logic (header-only): registers, message RAM, bit timing and
# the hal::Can port over a register bus. Built for the board and for the host tests.
add_library(pvg_stm32g4_fdcan INTERFACE)
add_library(pvg::stm32g4_fdcan ALIAS pvg_stm32g4_fdcan)
target_include_directories(pvg_stm32g4_fdcan INTERFACE include)
target_link_libraries(pvg_stm32g4_fdcan INTERFACE pvg::hal)
