# Training tests (ctest) and benchmarks (built, run by hand: see bench_train.cpp).
find_package(nlohmann_json 3 REQUIRED)
pvg_add_gtest(train_tests
  SOURCES
    csv_reader_test.cpp
    dtw_test.cpp
    trim_test.cpp
    demo_recorder_test.cpp
    clustering_test.cpp
    gmm_em_test.cpp
    trainer_test.cpp
    cupboard_synth_test.cpp
  LIBS pvg::host_train pvg::host_image pvg::host_robot pvg::host_demo pvg::host_sim nlohmann_json::nlohmann_json)
# The CLI tests run the real `pvg` binary.
# (Only in the files that use it: an absolute path in a compile line makes it miss ccache in another clone.)
set_source_files_properties(csv_reader_test.cpp trainer_test.cpp
  PROPERTIES COMPILE_DEFINITIONS PVG_CLI="$<TARGET_FILE:pvg>")
add_dependencies(train_tests pvg)

if(PVG_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(bench_train bench_train.cpp)
  target_link_libraries(bench_train PRIVATE pvg::host_train benchmark::benchmark pvg::warnings)
  target_compile_definitions(bench_train PRIVATE PVG_DATA_DIR="${PROJECT_SOURCE_DIR}/host/data")
endif()

# EM against scikit-learn on the bundled demonstrations (tests/train/peer_sklearn.py):
# Debian's /usr/bin/python3 with python3-sklearn; exit 77 (no scikit-learn) is a skip.
# A comparison of optima, not of memory safety: the optimised build runs it (the
# sanitised pvg would only make it slower).
if(NOT PVG_SANITIZE)
  add_test(NAME train_peer_sklearn
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/peer_sklearn.py check $<TARGET_FILE:pvg>
            ${PROJECT_SOURCE_DIR}/host/data/demos)
  set_tests_properties(train_peer_sklearn PROPERTIES SKIP_RETURN_CODE 77)
endif()

# The README's `pvg demo` table is what `pvg demo` prints (so the README cannot drift).
add_test(NAME readme_pvg_demo_sample
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/readme_sample_test.sh $<TARGET_FILE:pvg> ${PROJECT_SOURCE_DIR}/README.md)

# `pvg record` on a lockstep simulation's candump (tests/cli/pvg_record.sh): three escapes of
# guide 1 give three demonstrations `pvg train` takes; a log without tool telemetry, and
# motions without an escape, are refused with their reason. ~1 s each.
foreach(_case IN ITEMS three_escapes_three_demonstrations no_tool_telemetry_is_named motion_without_escape_is_not_recorded)
  add_test(NAME pvg_cli_record_${_case}
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli/pvg_record.sh $<TARGET_FILE:pvg> ${PROJECT_SOURCE_DIR}/host/data ${_case})
  set_tests_properties(pvg_cli_record_${_case} PROPERTIES TIMEOUT 60 LABELS cli)
endforeach()

# `pvg teach` with a signed running image (tests/cli/pvg_teach.sh): without its key, or with
# another, it refuses before the bus; with its key the repacked bytes match. ~0.3 s each.
foreach(_case IN ITEMS signed_image_needs_its_key another_key_is_refused its_key_passes_the_repack_check)
  add_test(NAME pvg_cli_teach_${_case}
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli/pvg_teach.sh $<TARGET_FILE:pvg> ${PROJECT_SOURCE_DIR}/host/data ${_case})
  set_tests_properties(pvg_cli_teach_${_case} PROPERTIES TIMEOUT 60 LABELS cli)
endforeach()

