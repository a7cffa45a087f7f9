# pvg_core: the portable firmware library. Eigen (fixed-size) and hal/ only.
configure_file(limits_config.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/pvg/limits_config.hpp @ONLY)

# The scalars the library is compiled for: the board chooses (the Cortex-M toolchain
# file sets "float;fixed" for the M4F, "fixed" for the FPU-less M3, whose library must
# hold no floating-point engine: tools/check_soft_float.sh).
set(PVG_CORE_SCALARS "double;float;fixed" CACHE STRING "Core scalars to instantiate: double, float, fixed")
set(_scalar_sources double instances/engine_double.cpp float instances/float.cpp fixed instances/fixed.cpp)

add_library(pvg_core STATIC
  src/math/fixed_tables.cpp
  src/crypto/sha256.cpp
  src/crypto/sha512.cpp
  src/crypto/hmac_sha256.cpp
  src/crypto/field25519.cpp
  src/crypto/scalar25519.cpp
  src/crypto/edwards25519.cpp
  src/crypto/ed25519.cpp
  src/security/monotonic_counter.cpp
  src/keys/key_area.cpp
  src/can/isotp.cpp
  src/can/protocol_checks.cpp
  src/can/sdo_client.cpp
  src/instances/image.cpp
  src/app/app_status.cpp
  src/app/command_auth.cpp
  src/app/drive_bus.cpp
  src/app/drive_setup.cpp
  src/app/fault_reaction.cpp
  src/app/host_link_server.cpp
  src/app/update_session.cpp
)
foreach(_scalar IN LISTS PVG_CORE_SCALARS)
  list(FIND _scalar_sources ${_scalar} _at)
  if(_at LESS 0)
    message(FATAL_ERROR "PVG_CORE_SCALARS: unknown scalar '${_scalar}' (double, float or fixed)")
  endif()
  math(EXPR _at "${_at} + 1")
  list(GET _scalar_sources ${_at} _source)
  target_sources(pvg_core PRIVATE src/${_source})
endforeach()
add_library(pvg::core ALIAS pvg_core)
# Ed25519's base-point table is computed by the compiler (edwards25519.cpp): clang's default
# budget of 2^20 constexpr steps is too small for it (it needs about 2^22; GCC's is 2^33).
set_source_files_properties(src/crypto/edwards25519.cpp PROPERTIES
  COMPILE_OPTIONS "$<$<CXX_COMPILER_ID:Clang>:-fconstexpr-steps=16777216>")
target_include_directories(pvg_core PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${CMAKE_CURRENT_BINARY_DIR}/generated)
# hal::fatal, where a broken precondition ends (pvg/check.hpp): the board's target defines
# pvg_board_fatal. Checks are on in host debug builds and on the boards.
target_link_libraries(pvg_core PUBLIC pvg::eigen pvg::hal pvg_board_fatal PRIVATE pvg::warnings)
target_compile_definitions(pvg_core PUBLIC PVG_DCHECKS=$<OR:$<CONFIG:Debug>,$<BOOL:${CMAKE_CROSSCOMPILING}>>)
target_compile_features(pvg_core PUBLIC cxx_std_20)
# On the boards the engine and the app are compiled in the image that runs them (no extern
# template), so the tick is inlined into its one caller: on the M3 the worst tick is
# 137 581 instructions as a call into the library's instance and 133 901 inlined, the app's
# engine-tick polls 16 865 864 and 15 902 744 (docs/timing.md). The host keeps the extern
# templates, so no test file compiles the engine or the app again.
option(PVG_TICK_INLINE "Compile the engine and the app in the image that runs them, not the library's instance" ${CMAKE_CROSSCOMPILING})
target_compile_definitions(pvg_core PUBLIC PVG_TICK_INLINE=$<BOOL:${PVG_TICK_INLINE}>)
# An FPU-less board's build without the float-to-fixed loader (soft double): its
# fixed-point engine takes the model only from an image's fixed-point form, and its boot
# refuses an image without one (image/index.hpp, docs/image-format.md "Fixed-point form").
# On for the Cortex-M3 (the toolchain file); the host and the M4F keep the loader.
option(PVG_FIXED_FORM_ONLY "Fixed-point engines load only an image's fixed-point form (no soft-double loader)" OFF)
# (Defined only when on: the header's default is off, and the host's compile lines stay as they were.)
target_compile_definitions(pvg_core PUBLIC $<$<BOOL:${PVG_FIXED_FORM_ONLY}>:PVG_FIXED_FORM_ONLY=1>)
# A float board's build, whose engine never reads the fixed-point form: its validator checks
# where the form is, not its words (image/fixed_form_check.hpp). Off for the Cortex-M4F.
option(PVG_FIXED_FORM_CHECK "The image validator checks the fixed-point form's words" ON)
target_compile_definitions(pvg_core PUBLIC $<$<NOT:$<BOOL:${PVG_FIXED_FORM_CHECK}>>:PVG_FIXED_FORM_CHECK=0>)
# The hot code is small fixed-size Eigen: keep it at -O2 even in size-optimised builds.
target_compile_options(pvg_core PRIVATE $<$<CONFIG:MinSizeRel>:-O2>)
