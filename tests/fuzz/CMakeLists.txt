# Fuzz targets: one entry point each, two builds:
#  - normal presets (g++): each target's seed corpus is replayed through its entry point
#    as a ctest, so the fuzz properties hold on every build;
#  - PVG_FUZZ=ON with clang (tools/fuzz.sh): libFuzzer binaries, ASan + UBSan.
# Seeds: the bundled data (host/data) and the small hand-written files in seeds/.
set(_support ${PROJECT_SOURCE_DIR}/tests/image/support/synthetic_image.cpp)
set(_seeds ${CMAKE_CURRENT_SOURCE_DIR}/seeds)
set(_data ${PROJECT_SOURCE_DIR}/host/data)

add_executable(pvg_image_fuzz_seeds make_seed_corpus.cpp ${_support})
target_include_directories(pvg_image_fuzz_seeds PRIVATE ${PROJECT_SOURCE_DIR}/tests/image)
target_link_libraries(pvg_image_fuzz_seeds PRIVATE pvg::core pvg::warnings)
# The two core targets' seeds, from core's encoders (make_can_seeds.cpp).
add_executable(pvg_core_fuzz_seeds make_can_seeds.cpp)
target_link_libraries(pvg_core_fuzz_seeds PRIVATE pvg::core pvg::hal pvg::warnings)
set(_can_seeds ${CMAKE_CURRENT_BINARY_DIR}/can_seeds)
set(_app_seeds ${CMAKE_CURRENT_BINARY_DIR}/app_seeds)
if(NOT PVG_FUZZ)
  set(_corpus ${CMAKE_CURRENT_BINARY_DIR}/seeds)
  add_test(NAME pvg_image_fuzz_seeds COMMAND pvg_image_fuzz_seeds ${_corpus})
  set_tests_properties(pvg_image_fuzz_seeds PROPERTIES FIXTURES_SETUP fuzz_seeds)
  add_test(NAME pvg_core_fuzz_seeds COMMAND pvg_core_fuzz_seeds ${_can_seeds} ${_app_seeds})
  set_tests_properties(pvg_core_fuzz_seeds PROPERTIES FIXTURES_SETUP core_fuzz_seeds)
endif()

# pvg_fuzz_target(NAME SOURCES src... LIBS lib... SEEDS dir-or-file... [FIXTURE name])
# PVG_FUZZ: the libFuzzer binary pvg_NAME_fuzz. Otherwise: pvg_NAME_fuzz_replay and the
# ctest of that name replaying SEEDS.
set(PVG_FUZZ_TARGETS "" CACHE INTERNAL "")
function(pvg_fuzz_target name)
  cmake_parse_arguments(ARG "" "FIXTURE" "SOURCES;LIBS;SEEDS" ${ARGN})
  if(PVG_FUZZ)
    set(exe pvg_${name}_fuzz)
    add_executable(${exe} ${ARG_SOURCES})
    target_compile_options(${exe} PRIVATE -fsanitize=fuzzer)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  else()
    set(exe pvg_${name}_fuzz_replay)
    add_executable(${exe} ${ARG_SOURCES} replay_main.cpp)
    add_test(NAME ${exe} COMMAND ${exe} ${ARG_SEEDS})
    if(ARG_FIXTURE)
      set_tests_properties(${exe} PROPERTIES FIXTURES_REQUIRED ${ARG_FIXTURE})
    endif()
  endif()
  target_link_libraries(${exe} PRIVATE ${ARG_LIBS} pvg::warnings)
  # The seed folders for tools/fuzz.sh: one line per target, "name dir dir ...".
  list(JOIN ARG_SEEDS " " seeds)
  file(APPEND ${CMAKE_BINARY_DIR}/fuzz_targets.txt "${name} ${seeds}\n")
endfunction()
file(REMOVE ${CMAKE_BINARY_DIR}/fuzz_targets.txt)

pvg_fuzz_target(image SOURCES image_validator_fuzz.cpp ${_support} LIBS pvg::core
  SEEDS ${CMAKE_CURRENT_BINARY_DIR}/seeds FIXTURE fuzz_seeds)
if(PVG_FUZZ)
  target_include_directories(pvg_image_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/tests/image)
else()
  target_include_directories(pvg_image_fuzz_replay PRIVATE ${PROJECT_SOURCE_DIR}/tests/image)
endif()

if(PVG_BUILD_HOST OR PVG_FUZZ_HOST)
  if(TARGET pvg::host_train)  # not in the sanitized preset (PVG_HOST_TOOLS=OFF)
    pvg_fuzz_target(csv SOURCES csv_reader_fuzz.cpp LIBS pvg::host_train
      SEEDS ${_data}/demos ${_seeds}/csv)
  endif()
  pvg_fuzz_target(guide_set SOURCES guide_set_fuzz.cpp LIBS pvg::host_model
    SEEDS ${_data}/guides ${_seeds}/guide_set)
  pvg_fuzz_target(params SOURCES params_json_fuzz.cpp LIBS pvg::host_image
    SEEDS ${_seeds}/params)
  find_path(PVG_CONSOLE_BRIDGE_INCLUDE_DIR console_bridge/console.h REQUIRED)
  find_library(PVG_CONSOLE_BRIDGE_LIBRARY console_bridge REQUIRED)
  pvg_fuzz_target(urdf SOURCES urdf_fuzz.cpp LIBS pvg::host_robot ${PVG_CONSOLE_BRIDGE_LIBRARY}
    SEEDS ${_data}/robots ${_seeds}/urdf)
  pvg_fuzz_target(canlog SOURCES canlog_fuzz.cpp LIBS pvg::host_canlog
    SEEDS ${_seeds}/canlog)
  pvg_fuzz_target(eds SOURCES eds_fuzz.cpp LIBS pvg::host_eds
    SEEDS ${_data}/drives ${_seeds}/eds)
endif()

# The core targets: public API of can/ and of ControllerApp only.
pvg_fuzz_target(can_decode SOURCES can_decode_fuzz.cpp LIBS pvg::core pvg::hal
  SEEDS ${_can_seeds} FIXTURE core_fuzz_seeds)
pvg_fuzz_target(isotp SOURCES isotp_fuzz.cpp LIBS pvg::core pvg::hal SEEDS ${_seeds}/isotp)
if(PVG_BUILD_HOST OR PVG_FUZZ_HOST)
  pvg_fuzz_target(app SOURCES app_fuzz.cpp
    LIBS pvg::core pvg::hal pvg::target_host pvg::host_drives pvg::host_robot pvg::host_model
    SEEDS ${_app_seeds} ${_seeds}/app FIXTURE core_fuzz_seeds)
  if(PVG_FUZZ)
    target_compile_definitions(pvg_app_fuzz PRIVATE PVG_DATA_DIR="${_data}")
  else()
    target_compile_definitions(pvg_app_fuzz_replay PRIVATE PVG_DATA_DIR="${_data}")
  endif()
endif()
