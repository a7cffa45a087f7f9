# The NUCLEO-G474RE's images: the controller firmware, and the silicon calibration image
# (the timing scenarios of the QEMU M4F board, timed with DWT CYCCNT).
# Main stack (CCM): tools/stack-usage.py's worst chain, 13 384 B with the stepped commit's
# validator (the slot check holds it and its Ed25519 verifier on the stack; the analysis
# charges the indirect calls of the swap's install poll, whose guide read back holds a 1.2 KB
# scratch model, with the boot path), + the 1 KiB margin, in whole KiB with >= 512 B to spare.
pvg_add_g4_firmware(pvg_g474_app SOURCES app_main.cpp LIBS pvg::core MAIN_STACK_BYTES 15360)

# The tick data (pvg-fwdata) the QEMU boards' timing image uses: the same content and
# scenarios, with fewer distinct joint states and checked steps so that it fits the part's
# 256 KiB bank (the QEMU boards have 4 MiB; the worst states are among the first ones).
set(PVG_FWDATA_EXTRA_ARGS --segment-ticks 10 --scenario-ticks 200 --checked 10)
include(${PROJECT_SOURCE_DIR}/targets/cortex-m/images/fwdata.cmake)
set(_common ${PROJECT_SOURCE_DIR}/targets/cortex-m/images/common)
pvg_add_g4_firmware(pvg_g474_calibration SOURCES calibration_main.cpp ${_common}/test_content.cpp
  LIBS pvg::core pvg_fwdata)
target_include_directories(pvg_g474_calibration PRIVATE ${_common})
target_compile_definitions(pvg_g474_calibration PRIVATE PVG_CORE_FIXED=0)
# The same, with the tick's hot code in CCM SRAM (stm32g474_ccm.ld): the placement question.
pvg_add_g4_firmware(pvg_g474_calibration_ccm SOURCES calibration_main.cpp ${_common}/test_content.cpp
  LIBS pvg::core pvg_fwdata RUNTIME pvg_stm32g4_runtime_ccm)
target_include_directories(pvg_g474_calibration_ccm PRIVATE ${_common})
target_compile_definitions(pvg_g474_calibration_ccm PRIVATE PVG_CORE_FIXED=0 PVG_HOT_CODE_IN_CCM=1)

