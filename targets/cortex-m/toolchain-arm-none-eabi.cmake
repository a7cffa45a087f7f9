# Toolchain for Cortex-M parts with Debian's arm-none-eabi GCC and newlib.
# PVG_ARM_CPU picks the core: cortex-m4f (single-precision FPU) or cortex-m3 (no FPU).
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(PVG_ARM_CPU "cortex-m4f" CACHE STRING "Cortex-M core: cortex-m4f or cortex-m3")
set_property(CACHE PVG_ARM_CPU PROPERTY STRINGS cortex-m4f cortex-m3)
# The core scalars the board's library instantiates (core/CMakeLists.txt).
if(PVG_ARM_CPU STREQUAL "cortex-m4f")
  # -ffp-contract=off: a * b + c stays VMUL + VADD (1 + 1 cycles) instead of one VFMA (3 on
  # the Cortex-M4, TRM table 7-1): the worst tick runs 17 % more instructions but ~10 % fewer
  # cycles by the estimate, and rounds each step as the host's float does (docs/timing.md).
  set(_pvg_arch "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -ffp-contract=off")
  set(PVG_CORE_SCALARS "float;fixed" CACHE STRING "Core scalars to instantiate")
  # The float board never reads an image's fixed-point form: the validator checks only where it is.
  set(PVG_FIXED_FORM_CHECK OFF CACHE BOOL "The image validator checks the fixed-point form's words")
elseif(PVG_ARM_CPU STREQUAL "cortex-m3")
  set(_pvg_arch "-mcpu=cortex-m3 -mthumb -mfloat-abi=soft")
  set(PVG_CORE_SCALARS "fixed" CACHE STRING "Core scalars to instantiate")
  # No soft-double loader on the board: images carry the fixed-point form (pvg pack --fixed-form).
  set(PVG_FIXED_FORM_ONLY ON CACHE BOOL "Fixed-point engines load only an image's fixed-point form")
else()
  message(FATAL_ERROR "PVG_ARM_CPU must be cortex-m4f or cortex-m3, not '${PVG_ARM_CPU}'")
endif()

# No exceptions, no RTTI, no thread-safe statics (no OS): the core's rules, enforced by flags.
# -fstack-usage -fcallgraph-info=su: every object's frame sizes and call graph (.su, .ci
# beside it), from which tools/stack-usage.py computes the worst call chain per image.
set(_pvg_stack_info "-fstack-usage -fcallgraph-info=su")
set(CMAKE_C_FLAGS_INIT "${_pvg_arch} -ffunction-sections -fdata-sections ${_pvg_stack_info}")
set(CMAKE_CXX_FLAGS_INIT
  "${_pvg_arch} -ffunction-sections -fdata-sections -fno-exceptions -fno-rtti -fno-threadsafe-statics ${_pvg_stack_info}")
set(CMAKE_ASM_FLAGS_INIT "${_pvg_arch}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "-Wl,--gc-sections")
# Release keeps CMake's -O3: on the worst-case tick it runs 9 % fewer instructions than
# -O2 for 6.5 KiB more flash, and -Os runs 3.4x as many (docs/timing.md compares them).

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
