# The STM32G474 drivers' register logic (header-only), over a register bus: the FDCAN
# (registers, message RAM, bit timing, the hal::Can port) and the bank-2 flash (the
# hal::Flash driver). Built into the board's images and into the host tests, where a
# register-level model stands in for the part (tests/stm32g4).
add_library(pvg_stm32g4_logic INTERFACE)
add_library(pvg::stm32g4_logic ALIAS pvg_stm32g4_logic)
target_include_directories(pvg_stm32g4_logic INTERFACE include)
target_link_libraries(pvg_stm32g4_logic INTERFACE pvg::hal)
