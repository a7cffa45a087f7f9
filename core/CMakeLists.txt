# pvg_core: the portable firmware library. Eigen (fixed-size) and hal/ only.
configure_file(limits_config.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/pvg/limits_config.hpp @ONLY)

add_library(pvg_core STATIC
  src/engine_instance_fixed.cpp
  src/fixed_tables.cpp
  src/sha256.cpp
  src/can_protocol.cpp
)
# The floating-point engines; a Cortex-M3 (no FPU) library carries the fixed-point one only,
# so nothing on it needs soft-float (tools/check_soft_float.sh).
if(NOT PVG_ARM_CPU STREQUAL "cortex-m3")
  target_sources(pvg_core PRIVATE src/engine_instances.cpp src/image_instances.cpp src/app_instances.cpp)
endif()
add_library(pvg::core ALIAS pvg_core)
target_include_directories(pvg_core PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(pvg_core PUBLIC pvg::eigen pvg::hal PRIVATE pvg::warnings)
target_compile_features(pvg_core PUBLIC cxx_std_20)
# The hot code is small fixed-size Eigen: keep it at -O2 even in size-optimised builds.
target_compile_options(pvg_core PRIVATE $<$<CONFIG:MinSizeRel>:-O2>)
