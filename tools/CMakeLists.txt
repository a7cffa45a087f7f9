find_package(CLI11 REQUIRED)
# The multi-process subcommands (`pvg app`, `pvg drives`, `pvg upload` on SocketCAN) compiled once, for
# the CLI and for the statically linked copy the SocketCAN VM runs (tests/vm).
add_library(pvg_cli_can OBJECT pvg/cmd_app.cpp pvg/cmd_drives.cpp pvg/cmd_upload.cpp pvg/process.cpp pvg/cli_support.cpp)
target_include_directories(pvg_cli_can PUBLIC pvg)
target_link_libraries(pvg_cli_can PUBLIC CLI11::CLI11 pvg::host_drives pvg::host_eds pvg::host_common pvg::target_host
  PRIVATE pvg::warnings)
target_compile_definitions(pvg_cli_can PRIVATE PVG_VERSION="${PROJECT_VERSION}")

add_executable(pvg
  pvg/main.cpp
  pvg/bundled_data.cpp
  pvg/cmd_demo.cpp
  pvg/cmd_pack.cpp
  pvg/cmd_inspect.cpp
  pvg/cmd_busload.cpp
  pvg/cmd_dbc.cpp
  pvg/cmd_train.cpp
  pvg/cmd_demos.cpp
  pvg/cmd_sim.cpp
  pvg/cmd_experiment.cpp
  pvg/cmd_keys.cpp
  pvg/cmd_slots.cpp
  pvg/cmd_record.cpp
  pvg/cmd_teach.cpp
)
target_link_libraries(pvg PRIVATE pvg_cli_can CLI11::CLI11 pvg::host_demo pvg::host_image pvg::host_model pvg::host_drives
  pvg::host_train pvg::host_common pvg::warnings)
target_link_libraries(pvg PRIVATE pvg::host_sim pvg::stm32g4_logic pvg::target_host pvg::host_canlog_protocol)
# The source tree's path in one file only (bundled_data.hpp says why).
set_source_files_properties(pvg/bundled_data.cpp PROPERTIES COMPILE_DEFINITIONS PVG_DATA_DIR="${PROJECT_SOURCE_DIR}/host/data")

# pvg-fwdata: tick data (content, joint-state scripts, host-computed expected outputs)
# for the Cortex-M test images. Cross builds build it in a host sub-build. The content
# and scenario builders are a library, also used by the host tick-latency benchmark.
add_library(pvg_fwdata_scenarios STATIC
  fwdata/content.cpp
  fwdata/scenarios.cpp
  fwdata/run_on_host.cpp
)
target_include_directories(pvg_fwdata_scenarios PUBLIC fwdata)
target_link_libraries(pvg_fwdata_scenarios PUBLIC pvg::core pvg::host_robot
  PRIVATE pvg::host_model pvg::host_demo pvg::warnings)

add_executable(pvg-fwdata fwdata/main.cpp fwdata/emit_header.cpp fwdata/app_trace.cpp)
# Only the cross builds run it, and they take it from the release build (tools/test.sh):
# a sanitized build does not build it unless asked.
if(PVG_SANITIZE)
  set_target_properties(pvg-fwdata pvg_fwdata_scenarios PROPERTIES EXCLUDE_FROM_ALL ON)
endif()
target_link_libraries(pvg-fwdata PRIVATE pvg_fwdata_scenarios CLI11::CLI11 pvg::host_demo pvg::host_common pvg::warnings
  pvg::host_drives pvg::host_app_rig pvg::host_image pvg::target_host)
