# Host tick-latency and GMR benchmarks: print numbers, not registered with ctest (see the
# header of tick_latency_bench.cpp). Meaningful in host-release.
# Behind PVG_BUILD_BENCHMARKS like the other benchmarks (off in the sanitised preset).
if(PVG_BUILD_BENCHMARKS)
  add_executable(pvg_tick_latency_bench tick_latency_bench.cpp naive_controller.cpp fixed_controller.cpp)
  target_link_libraries(pvg_tick_latency_bench PRIVATE pvg_fwdata_scenarios pvg::host_robot pvg::warnings)
  target_compile_definitions(pvg_tick_latency_bench PRIVATE PVG_DATA_DIR="${PROJECT_SOURCE_DIR}/host/data")
  # One GMR evaluation per scalar (Google Benchmark).
  find_package(benchmark REQUIRED)
  add_executable(pvg_gmr_bench gmr_bench.cpp)
  target_link_libraries(pvg_gmr_bench PRIVATE pvg_fwdata_scenarios pvg::host_robot benchmark::benchmark pvg::warnings)
  target_compile_definitions(pvg_gmr_bench PRIVATE PVG_DATA_DIR="${PROJECT_SOURCE_DIR}/host/data")
endif()
