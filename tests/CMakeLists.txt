find_package(GTest REQUIRED)
include(GoogleTest)

add_subdirectory(support)  # the shared fixtures, compiled once

# GoogleTest's header costs ~2 s of compiler time per test file: every gtest program
# reuses one precompiled header (not Eigen: a test may configure it before including it).
add_library(pvg_test_pch OBJECT support/pch.cpp)
target_link_libraries(pvg_test_pch PRIVATE GTest::gtest)
target_compile_options(pvg_test_pch PRIVATE $<IF:$<CONFIG:Debug>,-O0,-O1>)  # as the tests that use it (below)
target_precompile_headers(pvg_test_pch PRIVATE <gtest/gtest.h> <cmath> <cstdio> <string> <vector> <algorithm> <random>)

# pvg_add_gtest(NAME SOURCES src... [LIBS lib...] [HOT]): one GoogleTest executable, its
# tests registered with ctest one by one, with the shared fixtures (tests/support).
# The test files compile at low optimisation (-O0 under the sanitizers, -O1 in release)
# with the shared precompiled header: the code under test (core, host libraries) keeps
# its build's level, and a test file, mostly GoogleTest macros and set-up, compiles ~40 %
# faster. HOT: the test file itself runs long loops (closed-loop ticks, episodes), so it
# keeps the build's level (and compiles without the header, which must match it).
function(pvg_add_gtest name)
  cmake_parse_arguments(ARG "HOT" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} pvg_test_support GTest::gtest GTest::gtest_main pvg::warnings)
  if(NOT ARG_HOT)
    target_precompile_headers(${name} REUSE_FROM pvg_test_pch)
    target_compile_options(${name} PRIVATE $<IF:$<CONFIG:Debug>,-O0,-O1>)
  endif()
  # With the header precompiled, GCC 12 inlines std::string's move into test code and
  # then warns about a memcpy it cannot reach (GCC bugs 105329, 105651); tests only.
  target_compile_options(${name} PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-array-bounds -Wno-stringop-overflow>)
  # The bundled data's path comes from pvg::test::data_dir() (support/data_dir.hpp), not a
  # macro here: an absolute path in every test's command line made each clone miss ccache.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

add_subdirectory(core)
add_subdirectory(host)
add_subdirectory(image)
add_subdirectory(crypto)
add_subdirectory(security)
add_subdirectory(trust)
add_subdirectory(fuzz)
add_subdirectory(can)
add_subdirectory(app)
add_subdirectory(canlog)
add_subdirectory(eds)
add_subdirectory(fixed)
add_subdirectory(layers)
add_subdirectory(stm32g4)  # the STM32G474 board's FDCAN logic against RM0440
if(PVG_HOST_TOOLS)  # the host-only programs' tests and the tools' benchmarks
  add_subdirectory(sim)
  add_subdirectory(train)
  add_subdirectory(timing)
  add_subdirectory(vm)
  if(PVG_PYTHON)
    add_subdirectory(python)  # `import pvg`
  endif()
endif()
