# Cortex-M boards under QEMU (cross builds only). PVG_ARM_CPU (toolchain file) picks
# the board: cortex-m4f → mps2-an386 (float core), cortex-m3 → mps2-an385 (the
# fixed-point core's board). Images built here are registered with ctest, run by QEMU.
enable_language(ASM)

if(PVG_ARM_CPU STREQUAL "cortex-m4f")
  set(PVG_BOARD mps2-an386)
elseif(PVG_ARM_CPU STREQUAL "cortex-m3")
  set(PVG_BOARD mps2-an385)
else()
  message(FATAL_ERROR "targets/cortex-m: no board for PVG_ARM_CPU='${PVG_ARM_CPU}'")
endif()
message(STATUS "pvg: Cortex-M board ${PVG_BOARD}")

find_program(PVG_QEMU_SYSTEM_ARM qemu-system-arm REQUIRED)
find_program(PVG_ARM_SIZE arm-none-eabi-size REQUIRED)
set(PVG_QEMU_RUN ${CMAKE_CURRENT_SOURCE_DIR}/qemu-run.sh)
set(PVG_FOOTPRINT_CHECK ${PROJECT_SOURCE_DIR}/tools/firmware-footprint.sh)

add_subdirectory(runtime)
add_subdirectory(hal)
add_subdirectory(boards/${PVG_BOARD})

# pvg_add_firmware(NAME SOURCES src... [LIBS lib...] [ALLOW_SOFT_FLOAT] [ALLOW_SOFT_DOUBLE]):
# a firmware image NAME.elf for this board. After linking, its size is printed and the
# footprint check runs: the build fails if the image holds heap, new, C++ runtime,
# printf, soft double (unless ALLOW_SOFT_DOUBLE: the fixed-point loader at boot) or soft
# float (unless ALLOW_SOFT_FLOAT). MAIN_STACK_BYTES sizes its main stack (default 16 KiB),
# checked after the link by tools/stack-usage.py (pvg_main_stack, runtime.cmake). The ctest footprint.NAME runs the same check and also
# lists the 20 largest symbols by RAM and by flash (ctest -V shows them).
function(pvg_add_firmware name)
  cmake_parse_arguments(ARG "ALLOW_SOFT_FLOAT;ALLOW_SOFT_DOUBLE" "MAIN_STACK_BYTES" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  set_target_properties(${name} PROPERTIES SUFFIX ".elf")
  target_link_libraries(${name} PRIVATE pvg::board ${ARG_LIBS} pvg::warnings)
  target_link_options(${name} PRIVATE -Wl,-Map=$<TARGET_FILE_DIR:${name}>/${name}.map)
  pvg_main_stack(${name} "${ARG_MAIN_STACK_BYTES}")
  set(_flags "")
  if(ARG_ALLOW_SOFT_FLOAT)
    list(APPEND _flags --allow-soft-float)
  endif()
  if(ARG_ALLOW_SOFT_DOUBLE)
    list(APPEND _flags --allow-soft-double)
  endif()
  add_custom_command(TARGET ${name} POST_BUILD
    COMMAND ${PVG_FOOTPRINT_CHECK} ${_flags} $<TARGET_FILE:${name}>
    VERBATIM)
  add_test(NAME footprint.${name} COMMAND ${PVG_FOOTPRINT_CHECK} ${_flags} --top 20 $<TARGET_FILE:${name}>)
endfunction()

# pvg_add_qemu_test(NAME IMAGE target [ICOUNT shift] [ARGS text] [EXPECT_STATUS n]
#                   [EXPECT_OUTPUT regex...] [TIMEOUT s] [LABELS ...]): runs IMAGE on this
# board's QEMU machine. Without EXPECT_STATUS the image's exit status decides.
function(pvg_add_qemu_test name)
  cmake_parse_arguments(ARG "" "IMAGE;ICOUNT;ARGS;EXPECT_STATUS;TIMEOUT" "EXPECT_OUTPUT;LABELS" ${ARGN})
  set(_cmd ${PVG_QEMU_RUN} -M ${PVG_QEMU_MACHINE} -c ${PVG_QEMU_CPU})
  if(DEFINED ARG_ICOUNT)
    list(APPEND _cmd -i ${ARG_ICOUNT})
  endif()
  if(DEFINED ARG_ARGS)
    list(APPEND _cmd -a ${ARG_ARGS})
  endif()
  if(NOT DEFINED ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  list(APPEND _cmd -t ${ARG_TIMEOUT})
  if(DEFINED ARG_EXPECT_STATUS)
    list(APPEND _cmd -e ${ARG_EXPECT_STATUS})
    foreach(r IN LISTS ARG_EXPECT_OUTPUT)
      list(APPEND _cmd -r ${r})
    endforeach()
  endif()
  add_test(NAME ${name} COMMAND ${_cmd} $<TARGET_FILE:${ARG_IMAGE}>)
  set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "qemu;${PVG_BOARD};${ARG_LABELS}")
endfunction()

# The insn_mix QEMU plugin is a host shared library: built with the host's C compiler.
find_program(PVG_HOST_CC NAMES cc gcc)
if(PVG_HOST_CC)
  set(PVG_QEMU_INSN_MIX ${CMAKE_BINARY_DIR}/qemu-plugins/libpvg_qemu_insn_mix.so)
  add_custom_command(OUTPUT ${PVG_QEMU_INSN_MIX}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/qemu-plugins
    COMMAND ${PVG_HOST_CC} -shared -fPIC -O2 -Wall -Wextra -Werror -fvisibility=hidden
            -o ${PVG_QEMU_INSN_MIX} ${CMAKE_CURRENT_SOURCE_DIR}/qemu-insn-mix/insn_mix.c
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/qemu-insn-mix/insn_mix.c
    COMMENT "insn_mix QEMU plugin (host)"
    VERBATIM)
  add_custom_target(pvg_qemu_insn_mix ALL DEPENDS ${PVG_QEMU_INSN_MIX})
endif()

add_subdirectory(images)
