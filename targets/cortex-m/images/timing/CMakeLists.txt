# Instructions per tick under -icount shift=6 (deterministic), per scenario. The M4F
# board times the float core, the M3 board the fixed-point core (PVG_CORE_FIXED; its
# loader converts the content in double once, before the timed ticks).
if(PVG_BOARD_HAS_FPU)
  set(_soft_float "")
  set(_fixed 0)
  set(_breakdown breakdown.cpp)
else()
  set(_soft_float ALLOW_SOFT_FLOAT ALLOW_SOFT_DOUBLE)  # load-time conversion of the float content; tick: tools/check_soft_float.sh
  set(_fixed 1)
  set(_breakdown "")
endif()
# Main stack: tools/stack-usage.py's worst chain (M4F 5 176 B, the swap's guide read back
# into a 1.2 KB scratch model on the stack, as the app's install poll does; M3 8 680 B: the
# fixed-point load, and the same read back) + the 1 KiB margin, in whole KiB with ≥ 512 B
# to spare.
if(PVG_BOARD_HAS_FPU)
  set(_stack 7168)
else()
  set(_stack 10240)
endif()
pvg_add_firmware(pvg_timing SOURCES main.cpp tick_counter.cpp stages.cpp ${_breakdown} ../common/test_content.cpp
  LIBS pvg::core pvg_fwdata ${_soft_float} MAIN_STACK_BYTES ${_stack})
target_include_directories(pvg_timing PRIVATE ../common)
target_compile_definitions(pvg_timing PRIVATE PVG_CORE_FIXED=${_fixed})

if(PVG_BOARD_HAS_FPU)
# The same image with every sinf/cosf call from the core routed through census.cpp, to show
# which paths the scenarios drive (not used for counting: the wrappers cost instructions),
# and the core's exp checked for one cost over its range.
pvg_add_firmware(pvg_timing_census SOURCES main.cpp tick_counter.cpp stages.cpp breakdown.cpp census.cpp
  ../common/test_content.cpp LIBS pvg::core pvg_fwdata ${_soft_float} MAIN_STACK_BYTES ${_stack})
target_include_directories(pvg_timing_census PRIVATE ../common)
target_compile_definitions(pvg_timing_census PRIVATE PVG_TIMING_CENSUS PVG_CORE_FIXED=0)
target_link_options(pvg_timing_census PRIVATE
  -Wl,--wrap=sinf -Wl,--wrap=cosf)
foreach(_scenario worst_soft worst_hard worst_soft_absurd_angles)
  pvg_add_qemu_test(timing.paths.${_scenario} IMAGE pvg_timing_census ICOUNT 6 ARGS "census ${_scenario} 1000"
    TIMEOUT 300 LABELS timing)
endforeach()
endif()

# The asserted budgets: no tick of the scenario may exceed this many instructions.
# Deterministic under -icount, so a failure is a real regression (or a deliberate
# change: re-measure with `qemu-run.sh ... -a "all 10000"` and update docs/timing.md).
# Defaults per board: about 4 % above the counts measured when they were set.
if(PVG_BOARD STREQUAL "mps2-an386")
  set(_worst_default 24900)          # worst_soft measured 23949 (GuideEngine<float>, VFP, -O3 -ffp-contract=off, issue 20's cycle work; 22940 with FMA contraction)
  set(_absurd_default 25000)         # worst_soft_absurd_angles measured 24054 (23053 with FMA contraction; 53 319 before math/angle.hpp)
  set(_ticks 10000)
else()
  set(_worst_default 64000)          # worst_hard measured 61539 (GuideEngine<fixed::Scalar>, -O3; 134368 before issue 20's cuts)
  set(_absurd_default 64000)         # worst_soft_absurd_angles measured 61236 (angles as turns: no extra cost)
  set(_ticks 10000)
endif()
# Not cached, so a new default here takes effect in existing build trees; -D overrides.
# Every limit full and joint angles within the arm's range:
if(NOT DEFINED PVG_TICK_BUDGET_INSTRUCTIONS)
  set(PVG_TICK_BUDGET_INSTRUCTIONS ${_worst_default})
endif()
# The same with joint angles of ~1000 turns (sinf/cosf's slowest path):
if(NOT DEFINED PVG_TICK_BUDGET_ABSURD_ANGLES_INSTRUCTIONS)
  set(PVG_TICK_BUDGET_ABSURD_ANGLES_INSTRUCTIONS ${_absurd_default})
endif()
# The Cortex-M4F's upper cycle estimates (timing.cycles.*): issue 20's goal itself, 20 % of
# a 1 ms tick at 168 MHz, for any finite input.
if(NOT DEFINED PVG_TICK_CYCLE_BUDGET)
  set(PVG_TICK_CYCLE_BUDGET 33600)                   # worst_soft measured 33 356 (43 706 before issue 20's cycle work)
endif()
if(NOT DEFINED PVG_TICK_CYCLE_BUDGET_ABSURD_ANGLES)
  set(PVG_TICK_CYCLE_BUDGET_ABSURD_ANGLES 33600)     # measured 33 517
endif()

foreach(_scenario worst_soft worst_hard typical_worst_case typical_bundled)
  pvg_add_qemu_test(timing.${_scenario} IMAGE pvg_timing ICOUNT 6
    ARGS "${_scenario} ${_ticks} ${PVG_TICK_BUDGET_INSTRUCTIONS}" TIMEOUT 300 LABELS timing)
endforeach()
pvg_add_qemu_test(timing.worst_soft_absurd_angles IMAGE pvg_timing ICOUNT 6
  ARGS "worst_soft_absurd_angles ${_ticks} ${PVG_TICK_BUDGET_ABSURD_ANGLES_INSTRUCTIONS}" TIMEOUT 300 LABELS timing)

# The instructions of a hot swap of the worst case's guide set (every cart kept, every cart
# new) and of the tick after it, printed; then the all-new swap as the app runs it, in
# idle-poll steps, whose largest poll (a search step or the install) is held to a budget
# about 5 % above the measured on the M4F (docs/can-protocol.md, "Hot swap"; none on the
# fixed-point M3, not measured there yet).
if(PVG_BOARD_HAS_FPU)
  # The install reads every guide back from the image's records (38 615 on 30266e1+; 18 585
  # when the engine's guides were copied from a second model in RAM).
  set(PVG_SWAP_STEP_BUDGET 40600 CACHE STRING "budget of the stepped swap's largest poll [instructions]")
else()
  set(PVG_SWAP_STEP_BUDGET 0 CACHE STRING "budget of the stepped swap's largest poll [instructions] (0: none)")
endif()
pvg_add_qemu_test(timing.swap IMAGE pvg_timing ICOUNT 6 ARGS "swap worst_soft ${PVG_SWAP_STEP_BUDGET}" TIMEOUT 120
  LABELS timing)

# Two independent counts must agree: the image's SysTick count and the insn_mix plugin's
# exact count (QEMU TCG plugin), on the worst case.
if(PVG_QEMU_INSN_MIX)
  add_test(NAME timing.counts_agree
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/../../tick-mix.sh -c ${PVG_QEMU_INSN_MIX} $<TARGET_FILE:pvg_timing>
            ${PVG_QEMU_MACHINE} ${PVG_QEMU_CPU} worst_soft 50)
  set_tests_properties(timing.counts_agree PROPERTIES TIMEOUT 300 LABELS "qemu;${PVG_BOARD};timing")
  # The Cortex-M4F's cycles by the upper estimate (docs/timing.md, "Cycles at 168 MHz"):
  # the TRM's timings applied to the exact instruction mix, so a deterministic count too.
  if(PVG_BOARD_HAS_FPU)
    foreach(_pair "worst_soft;${PVG_TICK_CYCLE_BUDGET}" "worst_soft_absurd_angles;${PVG_TICK_CYCLE_BUDGET_ABSURD_ANGLES}")
      list(GET _pair 0 _scenario)
      list(GET _pair 1 _budget)
      add_test(NAME timing.cycles.${_scenario}
        COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/../../tick-mix.sh -u ${_budget} ${PVG_QEMU_INSN_MIX}
                $<TARGET_FILE:pvg_timing> ${PVG_QEMU_MACHINE} ${PVG_QEMU_CPU} ${_scenario} 50)
      set_tests_properties(timing.cycles.${_scenario} PROPERTIES TIMEOUT 300 LABELS "qemu;${PVG_BOARD};timing")
    endforeach()
  endif()
endif()
