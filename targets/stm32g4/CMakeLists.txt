# The NUCLEO-G474RE board (STM32G474RE: Cortex-M4F at 170 MHz, FDCAN, dual-bank flash):
# the `stm32g474` preset's cross build (README.md here). Nothing runs under QEMU (it has no
# STM32G4 machine): the images are linked, size-checked and footprint-checked; the drivers'
# register logic is tested on the host against RM0440 (tests/stm32g4), and the tick's
# machine code is compared with the QEMU M4F board's (tools/compare-tick.sh).
enable_language(ASM)
find_program(PVG_ARM_SIZE arm-none-eabi-size REQUIRED)
set(PVG_FOOTPRINT_CHECK ${PROJECT_SOURCE_DIR}/tools/firmware-footprint.sh)

add_subdirectory(logic)

include(${PROJECT_SOURCE_DIR}/targets/cortex-m/runtime/runtime.cmake)
pvg_add_cortexm_runtime(pvg_stm32g4_runtime LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/board/src/stm32g474.ld
  SOURCES board/src/vectors.cpp board/src/peripherals.cpp board/src/clock_tree.cpp board/src/flash_ecc_nmi.cpp)
target_include_directories(pvg_stm32g4_runtime PUBLIC board/include)
target_link_libraries(pvg_stm32g4_runtime PUBLIC pvg::stm32g4_logic)
# The calibration image's CCM variant: the same memory map with the tick's hot code in CCM
# SRAM (board/src/ccm_hot_code.ld.in, placed before .text so that its sections are taken
# first). Silicon decides between it and the flash + ART placement (docs/timing.md).
set(_ld ${CMAKE_CURRENT_SOURCE_DIR}/board/src/stm32g474.ld)
set(_ccm_fragment ${CMAKE_CURRENT_SOURCE_DIR}/board/src/ccm_hot_code.ld.in)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_ld} ${_ccm_fragment})
file(READ ${_ld} _ld_text)
file(READ ${_ccm_fragment} _ccm_text)
string(FIND "${_ld_text}" "\n  .text :\n" _anchor)
if(_anchor EQUAL -1)
  message(FATAL_ERROR "stm32g474.ld has no '  .text :' line for the CCM variant to go before")
endif()
string(REPLACE "\n  .text :\n" "\n${_ccm_text}  .text :\n" _ld_ccm "${_ld_text}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/stm32g474_ccm.ld "${_ld_ccm}")
pvg_add_cortexm_runtime(pvg_stm32g4_runtime_ccm LINKER_SCRIPT ${CMAKE_CURRENT_BINARY_DIR}/stm32g474_ccm.ld
  SOURCES board/src/vectors.cpp board/src/peripherals.cpp board/src/clock_tree.cpp board/src/flash_ecc_nmi.cpp)
target_include_directories(pvg_stm32g4_runtime_ccm PUBLIC board/include)
target_link_libraries(pvg_stm32g4_runtime_ccm PUBLIC pvg::stm32g4_logic)

# The runtime defines hal::fatal (the shared hal_fatal.cpp); the core names this target.
add_library(pvg_board_fatal INTERFACE)

# pvg_add_g4_firmware(NAME SOURCES src... [LIBS lib...] [RUNTIME target]): an image for the part, its size
# printed and the footprint check run after linking (no heap, new, C++ runtime, printf,
# soft float or soft double), as for the QEMU boards.
function(pvg_add_g4_firmware name)
  cmake_parse_arguments(ARG "" "RUNTIME" "SOURCES;LIBS" ${ARGN})
  if(NOT ARG_RUNTIME)
    set(ARG_RUNTIME pvg_stm32g4_runtime)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  set_target_properties(${name} PROPERTIES SUFFIX ".elf")
  target_link_libraries(${name} PRIVATE ${ARG_RUNTIME} ${ARG_LIBS} pvg::warnings)
  target_compile_definitions(${name} PRIVATE PVG_VERSION="${PROJECT_VERSION}")
  target_link_options(${name} PRIVATE -Wl,-Map=$<TARGET_FILE_DIR:${name}>/${name}.map)
  add_custom_command(TARGET ${name} POST_BUILD
    COMMAND ${PVG_ARM_SIZE} -A $<TARGET_FILE:${name}>
    COMMAND ${PVG_FOOTPRINT_CHECK} $<TARGET_FILE:${name}>
    VERBATIM)
endfunction()

add_subdirectory(images)
