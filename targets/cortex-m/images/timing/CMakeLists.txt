# Instructions per tick under -icount shift=6 (deterministic), per scenario.
if(PVG_BOARD_HAS_FPU)
  set(_soft_float "")
else()
  set(_soft_float ALLOW_SOFT_FLOAT)  # the float core in software float, until fixed point lands
endif()
pvg_add_firmware(pvg_timing SOURCES main.cpp tick_counter.cpp breakdown.cpp ../common/test_content.cpp
  LIBS pvg::core pvg_fwdata ${_soft_float})
target_include_directories(pvg_timing PRIVATE ../common)

# The asserted budgets: no tick of the scenario may exceed this many instructions.
# Deterministic under -icount, so a failure is a real regression (or a deliberate
# change: re-measure with `qemu-run.sh ... -a "all 10000"` and update docs/timing.md).
# Defaults per board: about 4 % above the counts measured when they were set.
if(PVG_BOARD STREQUAL "mps2-an386")
  set(_worst_default 34000)          # worst_soft measured 32811 (GuideEngine<float>, VFP)
  set(_absurd_default 61000)         # worst_soft_absurd_angles measured 58533
  set(_ticks 10000)
else()
  set(_worst_default 640000)         # worst_soft measured 615579 (float in software)
  set(_absurd_default 1050000)
  # Every worst-case tick is fixed by its inputs (phases are set before each tick), so one
  # pass over the 1000 distinct states has the same maximum as ten; software float is slow.
  set(_ticks 1000)
endif()
set(PVG_TICK_BUDGET_INSTRUCTIONS ${_worst_default} CACHE STRING
  "Most instructions one tick may take with every limit full and joint angles within the arm's range")
set(PVG_TICK_BUDGET_ABSURD_ANGLES_INSTRUCTIONS ${_absurd_default} CACHE STRING
  "Most instructions one tick may take with joint angles of ~1000 turns (sinf/cosf's slowest path)")

foreach(_scenario worst_soft worst_hard typical_worst_case typical_bundled)
  pvg_add_qemu_test(timing.${_scenario} IMAGE pvg_timing ICOUNT 6
    ARGS "${_scenario} ${_ticks} ${PVG_TICK_BUDGET_INSTRUCTIONS}" TIMEOUT 300 LABELS timing)
endforeach()
pvg_add_qemu_test(timing.worst_soft_absurd_angles IMAGE pvg_timing ICOUNT 6
  ARGS "worst_soft_absurd_angles ${_ticks} ${PVG_TICK_BUDGET_ABSURD_ANGLES_INSTRUCTIONS}" TIMEOUT 300 LABELS timing)
