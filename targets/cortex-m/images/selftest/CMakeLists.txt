# The float core against the host's expected outputs, every generated scenario.
if(PVG_BOARD_HAS_FPU)
  set(_soft_float "")
else()
  # Until the fixed-point core lands, this board runs the float core in software float.
  set(_soft_float ALLOW_SOFT_FLOAT)
endif()
pvg_add_firmware(pvg_selftest SOURCES main.cpp ../common/test_content.cpp LIBS pvg::core pvg_fwdata ${_soft_float})
target_include_directories(pvg_selftest PRIVATE ../common)
pvg_add_qemu_test(selftest IMAGE pvg_selftest TIMEOUT 300)
target_compile_definitions(pvg_selftest PRIVATE PVG_CORE_FIXED=0)
