# The STM32G474 board's register-level logic on the host (targets/stm32g4): the FDCAN
# message RAM, filters and bit timing against RM0440, and the driver against a
# register-level model of the controller (fdcan_model.hpp says what it covers); the
# bank-2 flash driver against a model of the flash interface, and the A/B slots on it
# through a power cut after every operation with the part's ECC semantics.
pvg_add_gtest(pvg_stm32g4_tests
  SOURCES fdcan_message_ram_test.cpp fdcan_bit_timing_test.cpp fdcan_port_test.cpp g4_flash_test.cpp
  LIBS pvg::stm32g4_logic pvg_image_test_support pvg::core)
target_include_directories(pvg_stm32g4_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

if(TARGET pvg)  # the CLI exists in the release build only
  add_test(NAME stm32g4.flash_tools COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/flash_tools_test.sh $<TARGET_FILE:pvg>
    ${PROJECT_SOURCE_DIR})
  set_tests_properties(stm32g4.flash_tools PROPERTIES LABELS cli)
endif()
