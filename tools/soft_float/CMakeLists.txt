# Tick-path probes for tools/check_soft_float.sh (Cortex-M3, no FPU). Each is an ELF whose
# only entry point calls one engine's tick(); with --gc-sections it holds exactly the
# code the tick reaches, so `arm-none-eabi-nm` on it lists what the tick path calls.
#   fixed: the library's fixed-point engine; must contain no __aeabi_f*/__aeabi_d* call
#   float: the float engine, a control that must contain them (the check can fail)
if(NOT PVG_ARM_CPU STREQUAL "cortex-m3")
  return()
endif()
foreach(scalar fixed float)
  add_executable(pvg_${scalar}_tick_probe ${scalar}_tick_probe.cpp)
  target_link_libraries(pvg_${scalar}_tick_probe PRIVATE pvg::core pvg::warnings)
  target_link_options(pvg_${scalar}_tick_probe PRIVATE
    -nostartfiles -Wl,--entry=pvg_${scalar}_tick_probe -Wl,--gc-sections)
  set_target_properties(pvg_${scalar}_tick_probe PROPERTIES SUFFIX ".elf")
endforeach()
