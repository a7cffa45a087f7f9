# The STM32G474 board's register-level logic on the host (targets/stm32g4): the FDCAN
# message RAM, filters and bit timing against RM0440, and the driver against a
# register-level model of the controller (fdcan_model.hpp says what it covers).
pvg_add_gtest(pvg_stm32g4_tests
  SOURCES fdcan_message_ram_test.cpp fdcan_bit_timing_test.cpp fdcan_port_test.cpp
  LIBS pvg::stm32g4_fdcan)
target_include_directories(pvg_stm32g4_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
