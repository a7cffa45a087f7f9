# Flash for the host target: a simulated NOR device with power-cut injection (tests)
# and a file-backed flash that keeps its contents between runs.
target_sources(pvg_target_host PRIVATE
  src/nor_cells.cpp
  src/simulated_nor_flash.cpp
  src/file_flash.cpp
)
target_include_directories(pvg_target_host PUBLIC include)
