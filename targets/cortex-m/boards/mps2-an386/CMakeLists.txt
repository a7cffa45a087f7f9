# Board mps2-an386: Cortex-M4 with single-precision FPU: runs the float core. QEMU: -M mps2-an386 -cpu cortex-m4.
add_library(pvg_board_mps2_an386 INTERFACE)
add_library(pvg::board ALIAS pvg_board_mps2_an386)
target_include_directories(pvg_board_mps2_an386 INTERFACE include)
target_link_libraries(pvg_board_mps2_an386 INTERFACE pvg::cortexm_runtime)
set(PVG_QEMU_MACHINE mps2-an386 PARENT_SCOPE)
set(PVG_QEMU_CPU cortex-m4 PARENT_SCOPE)
set(PVG_BOARD_HAS_FPU ON PARENT_SCOPE)
