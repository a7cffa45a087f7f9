# pvg_add_cortexm_runtime(NAME LINKER_SCRIPT script SOURCES src...): a board's runtime
# library — the parts every Armv7-M part shares (startup, .data/.bss/stack set-up, fault
# report, console, assert hook, hal::fatal, SysTick clock) plus the board's own SOURCES
# (its vector table and board_io: where text goes and how an image ends) — and its link
# rules: the linker script, no start files, no nosys.specs (anything that needs malloc,
# _sbrk or _write fails the link), unused sections dropped. One library, so the shared
# parts find the board's board_io whatever the archive order.
set(PVG_CORTEXM_RUNTIME_DIR ${CMAKE_CURRENT_LIST_DIR})
function(pvg_add_cortexm_runtime name)
  cmake_parse_arguments(ARG "" "LINKER_SCRIPT" "SOURCES" ${ARGN})
  set(_dir ${PVG_CORTEXM_RUNTIME_DIR}/src)
  add_library(${name} STATIC
    ${_dir}/startup.S
    ${_dir}/runtime_init.cpp
    ${_dir}/fault.cpp
    ${_dir}/assert_hook.cpp
    ${_dir}/hal_fatal.cpp
    ${_dir}/console.cpp
    ${_dir}/systick_clock.cpp
    ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PVG_CORTEXM_RUNTIME_DIR}/include)
  target_compile_features(${name} PUBLIC cxx_std_20)
  target_link_libraries(${name} PUBLIC pvg::hal PRIVATE pvg::warnings)
  target_link_options(${name} INTERFACE
    -T${ARG_LINKER_SCRIPT}
    -nostartfiles
    -Wl,--gc-sections
    # Pull these from the archive whoever asks first: the vector table (nothing refers
    # to it) and our __assert_func (newlib's prints with fiprintf).
    -Wl,--undefined=pvg_vector_table
    -Wl,--undefined=__assert_func)
  set_property(TARGET ${name} APPEND PROPERTY INTERFACE_LINK_DEPENDS ${ARG_LINKER_SCRIPT})
endfunction()
