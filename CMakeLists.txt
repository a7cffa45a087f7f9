cmake_minimum_required(VERSION 3.25)
project(pvg VERSION 0.1.0 LANGUAGES CXX C)

# ---- Compile-time limits of the core (capacity lives in the type, not the heap) ----
set(PVG_MAX_GUIDES 8 CACHE STRING "Most guides the core holds at once")
set(PVG_MAX_GAUSSIANS 16 CACHE STRING "Most Gaussians per guide")
set(PVG_MAX_DOF 7 CACHE STRING "Most revolute joints in the robot chain")

# Host parts (tools, simulation, tests) are built unless cross-compiling for a board.
if(CMAKE_CROSSCOMPILING)
  set(_pvg_host_default OFF)
else()
  set(_pvg_host_default ON)
endif()
option(PVG_BUILD_HOST "Build host tools, simulation and tests" ${_pvg_host_default})
option(PVG_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# The host-only programs: training, the MuJoCo simulation, the pvg CLI and pvg-fwdata.
# The sanitized preset leaves them out and builds what runs on or next to the board (core,
# HAL, the host target, simulated drives, image writer, logs); docs/architecture.md says
# which tests then run in the release build only, and why that is safe.
option(PVG_HOST_TOOLS "Build training, the MuJoCo simulation, the pvg CLI and pvg-fwdata" ON)
# Benchmarks print numbers and are run by hand; the sanitised build leaves them out.
option(PVG_PYTHON "Build the Python module `import pvg` (with the host tools; pybind11)" ON)
option(PVG_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(PVG_FUZZ "Build the libFuzzer targets (clang; see tools/fuzz.sh)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# ccache when present (tools/setup.sh installs it): a rebuild of unchanged sources costs a
# cache lookup, in this clone or another one (paths hashed relative to the source tree, the
# build folder not hashed). The sloppiness lets it cache the tests' precompiled header.
find_program(PVG_CCACHE ccache)
if(PVG_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(_pvg_launcher ${CMAKE_COMMAND} -E env
      CCACHE_BASEDIR=${PROJECT_SOURCE_DIR} CCACHE_NOHASHDIR=1
      CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime ${PVG_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${_pvg_launcher})
  set(CMAKE_C_COMPILER_LAUNCHER ${_pvg_launcher})
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/tools/cmake)
include(PvgWarnings)
include(PvgEigen)

if(PVG_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# Tests exist in both kinds of build: host tests, and QEMU runs of the Cortex-M images.
enable_testing()

add_subdirectory(hal)
add_subdirectory(core)
add_subdirectory(targets)
if(CMAKE_CROSSCOMPILING)
  add_subdirectory(tools/soft_float)  # tick-path probes for the soft-float check
endif()

if(PVG_BUILD_HOST)
  add_subdirectory(host)
  if(PVG_HOST_TOOLS)
    add_subdirectory(tools)
  endif()
  add_subdirectory(tests)
elseif(PVG_FUZZ)
  # The fuzz build (tools/fuzz.sh): the core and the host libraries that parse input, no
  # tools, simulation or other tests.
  foreach(_lib common model robot image train canlog drives eds)
    add_subdirectory(host/${_lib})
  endforeach()
  set(PVG_FUZZ_HOST ON)
  add_subdirectory(tests/fuzz)
endif()
