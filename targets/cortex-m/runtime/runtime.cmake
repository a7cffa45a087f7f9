# pvg_add_cortexm_runtime(NAME LINKER_SCRIPT script SOURCES src...): a board's runtime
# library — the parts every Armv7-M part shares (startup, .data/.bss/stack set-up, fault
# report, console, assert hook, hal::fatal, SysTick clock) plus the board's own SOURCES
# (its vector table and board_io: where text goes and how an image ends) — and its link
# rules: the linker script, no start files, no nosys.specs (anything that needs malloc,
# _sbrk or _write fails the link), unused sections dropped. One library, so the shared
# parts find the board's board_io whatever the archive order.
set(PVG_CORTEXM_RUNTIME_DIR ${CMAKE_CURRENT_LIST_DIR})
# The head room every main stack keeps above its worst chain [B] (docs/timing.md, "Stacks").
set(PVG_MAIN_STACK_MARGIN_BYTES 1024 CACHE INTERNAL "main-stack head room above the worst chain [B]")
find_program(PVG_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)  # Debian's (HOST-DEPS-NOTES.md)

# pvg_main_stack(IMAGE BYTES): links IMAGE with a main stack of BYTES (empty: the linker
# script's 16 KiB) and, after the link, fails the build unless tools/stack-usage.py's worst
# chain for it (from the .ci call graphs, interrupts included) leaves the margin free.
function(pvg_main_stack name bytes)
  if(bytes STREQUAL "")
    set(bytes 16384)
  else()
    target_link_options(${name} PRIVATE -Wl,--defsym=PVG_MAIN_STACK_BYTES=${bytes})
  endif()
  math(EXPR _budget "${bytes} - ${PVG_MAIN_STACK_MARGIN_BYTES}")
  add_custom_command(TARGET ${name} POST_BUILD
    COMMAND ${PVG_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/stack-usage.py --budget ${_budget}
            $<TARGET_FILE:${name}> ${CMAKE_BINARY_DIR}
    VERBATIM)
endfunction()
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
  target_compile_definitions(${name} PUBLIC PVG_MAIN_STACK_MARGIN_BYTES=${PVG_MAIN_STACK_MARGIN_BYTES})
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
