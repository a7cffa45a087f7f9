# What the float core costs a board: flash and RAM of the runtime + core + content.
if(PVG_BOARD_HAS_FPU)
  set(_soft_float "")
else()
  set(_soft_float ALLOW_SOFT_FLOAT)  # the float core in software float, until fixed point lands
endif()
pvg_add_firmware(pvg_core_footprint SOURCES main.cpp ../common/test_content.cpp LIBS pvg::core pvg_fwdata ${_soft_float})
target_include_directories(pvg_core_footprint PRIVATE ../common)
pvg_add_qemu_test(core_footprint IMAGE pvg_core_footprint TIMEOUT 60)
