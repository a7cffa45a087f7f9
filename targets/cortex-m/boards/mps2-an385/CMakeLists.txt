# Board mps2-an385: Cortex-M3, no FPU: the board for the fixed-point core. QEMU: -M mps2-an385 -cpu cortex-m3.
add_library(pvg_board_mps2_an385 INTERFACE)
add_library(pvg::board ALIAS pvg_board_mps2_an385)
target_include_directories(pvg_board_mps2_an385 INTERFACE include)
target_link_libraries(pvg_board_mps2_an385 INTERFACE pvg::cortexm_runtime)
set(PVG_QEMU_MACHINE mps2-an385 PARENT_SCOPE)
set(PVG_QEMU_CPU cortex-m3 PARENT_SCOPE)
set(PVG_BOARD_HAS_FPU OFF PARENT_SCOPE)
