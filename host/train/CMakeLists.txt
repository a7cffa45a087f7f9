# Training from demonstrations: CSV input, DTW, clustering, EM + BIC, report, and the
# synthetic cupboard demonstrations (docs/training.md).
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
add_library(pvg_host_train STATIC
  src/csv_reader.cpp
  src/resample.cpp
  src/trim.cpp
  src/demo_recorder.cpp
  src/dtw.cpp
  src/distance_matrix.cpp
  src/clustering.cpp
  src/gmm_em.cpp
  src/model_selection.cpp
  src/trainer.cpp
  src/report.cpp
  src/criterion_plot.cpp
  src/cupboard_synth.cpp
  src/parallel.cpp
  src/progress.cpp
)
add_library(pvg::host_train ALIAS pvg_host_train)
target_include_directories(pvg_host_train PUBLIC include)
target_link_libraries(pvg_host_train
  PUBLIC pvg::core pvg::host_model pvg::host_common Threads::Threads
  PRIVATE nlohmann_json::nlohmann_json pvg::warnings)
# The EM and DTW loops are most of the test suite's time; in the sanitised debug build
# they are compiled with -O1 (which AddressSanitizer recommends anyway) so the suite stays
# quick without losing any checks.
target_compile_options(pvg_host_train PRIVATE $<$<CONFIG:Debug>:-O1>)
