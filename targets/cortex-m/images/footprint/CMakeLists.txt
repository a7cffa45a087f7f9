# What the core costs a board: flash and RAM of the runtime + core + content (the float
# core on the M4F; the fixed-point core on the M3, whose loader needs soft double at boot).
if(PVG_BOARD_HAS_FPU)
  set(_soft "")
  set(_fixed 0)
else()
  set(_soft ALLOW_SOFT_FLOAT ALLOW_SOFT_DOUBLE)
  set(_fixed 1)
endif()
pvg_add_firmware(pvg_core_footprint SOURCES main.cpp ../common/test_content.cpp LIBS pvg::core pvg_fwdata ${_soft})
target_include_directories(pvg_core_footprint PRIVATE ../common)
target_compile_definitions(pvg_core_footprint PRIVATE PVG_CORE_FIXED=${_fixed})
pvg_add_qemu_test(core_footprint IMAGE pvg_core_footprint TIMEOUT 60)
