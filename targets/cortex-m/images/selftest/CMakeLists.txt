# The core against the host's expected outputs, every generated scenario: the float core
# on the M4F (tolerances), the fixed-point core on the M3 (bit for bit; soft float and
# soft double only in the boot-time loading of the content).
if(PVG_BOARD_HAS_FPU)
  set(_soft "")
  set(_fixed 0)
else()
  set(_soft ALLOW_SOFT_FLOAT ALLOW_SOFT_DOUBLE)
  set(_fixed 1)
endif()
pvg_add_firmware(pvg_selftest SOURCES main.cpp ../common/test_content.cpp LIBS pvg::core pvg_fwdata ${_soft})
target_include_directories(pvg_selftest PRIVATE ../common)
target_compile_definitions(pvg_selftest PRIVATE PVG_CORE_FIXED=${_fixed})
pvg_add_qemu_test(selftest IMAGE pvg_selftest TIMEOUT 300)
