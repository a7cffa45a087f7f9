find_package(GTest REQUIRED)
include(GoogleTest)

add_subdirectory(support)  # the shared fixtures, compiled once

# pvg_add_gtest(NAME SOURCES src... [LIBS lib...]): one GoogleTest executable, its
# tests registered with ctest one by one, with the shared fixtures (tests/support).
function(pvg_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} pvg_test_support GTest::gtest GTest::gtest_main pvg::warnings)
  target_compile_definitions(${name} PRIVATE PVG_DATA_DIR="${PROJECT_SOURCE_DIR}/host/data")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

add_subdirectory(core)
add_subdirectory(host)
add_subdirectory(sim)
add_subdirectory(image)
add_subdirectory(fuzz)
add_subdirectory(can)
add_subdirectory(app)
add_subdirectory(canlog)
add_subdirectory(vm)
add_subdirectory(train)
add_subdirectory(fixed)
add_subdirectory(timing)
add_subdirectory(layers)
