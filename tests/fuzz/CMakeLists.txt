# Fuzzing the firmware image validator. One entry point, two builds:
#  - normal presets (g++): the seed corpus is generated and replayed through the entry
#    point as a ctest, so the fuzz properties hold on every build;
#  - PVG_FUZZ=ON with clang (tools/fuzz.sh): the libFuzzer binary, ASan + UBSan.
set(_support ${PROJECT_SOURCE_DIR}/tests/image/support/synthetic_image.cpp)

add_executable(pvg_image_fuzz_seeds make_seed_corpus.cpp ${_support})
target_include_directories(pvg_image_fuzz_seeds PRIVATE ${PROJECT_SOURCE_DIR}/tests/image)
target_link_libraries(pvg_image_fuzz_seeds PRIVATE pvg::core pvg::warnings)

if(PVG_FUZZ)
  add_executable(pvg_image_fuzz image_validator_fuzz.cpp ${_support})
  target_compile_options(pvg_image_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_options(pvg_image_fuzz PRIVATE -fsanitize=fuzzer)
  target_include_directories(pvg_image_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/tests/image)
  target_link_libraries(pvg_image_fuzz PRIVATE pvg::core pvg::warnings)
else()
  add_executable(pvg_image_fuzz_replay image_validator_fuzz.cpp replay_main.cpp ${_support})
  target_include_directories(pvg_image_fuzz_replay PRIVATE ${PROJECT_SOURCE_DIR}/tests/image)
  target_link_libraries(pvg_image_fuzz_replay PRIVATE pvg::core pvg::warnings)
  set(_corpus ${CMAKE_CURRENT_BINARY_DIR}/seeds)
  add_test(NAME pvg_image_fuzz_seeds COMMAND pvg_image_fuzz_seeds ${_corpus})
  set_tests_properties(pvg_image_fuzz_seeds PROPERTIES FIXTURES_SETUP fuzz_seeds)
  add_test(NAME pvg_image_fuzz_replay COMMAND pvg_image_fuzz_replay ${_corpus})
  set_tests_properties(pvg_image_fuzz_replay PROPERTIES FIXTURES_REQUIRED fuzz_seeds)
endif()
