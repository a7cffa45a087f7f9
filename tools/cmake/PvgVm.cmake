# Tests that run inside a small QEMU VM booting Debian's kernel, for a real Linux CAN
# stack (docs/socketcan-vm.md). One VM boot per group; every step of the group is its
# own ctest test, read back from the boot's record by tools/vm/result.sh.
#
#   pvg_vm_static(target)            link a program -static so it runs in the VM as is
#   pvg_add_vm_group(NAME
#       SCRIPT file                  busybox sh script sourced in the guest after the
#                                    GTESTS ran (tools/vm/guest-lib.sh helpers)
#       [IFACES vcan0 ...]           vcan interfaces to create (MTU 72, up)
#       [GTESTS target ...]          static GoogleTest programs: every case is a step
#                                    and a ctest test vm.NAME.Suite.Case
#       [PROGRAMS target ...]        other static programs, in /pvg/bin for the script
#       [DYNAMIC_PROGRAMS target ...] programs that need shared libraries (MuJoCo): in
#                                    /pvg/bin, with the host's copies of what they load
#       [DATA file ...]              files the script needs, in /pvg/data (build them
#                                    with a target of their own: ctest does not build)
#       [STEPS name ...]             the script's pvg_step names: ctest tests vm.NAME.step
#       [TIMEOUT seconds]            the whole boot (default 120)
#       [ICOUNT_SHIFT n])            guest clock: 2^n ns per instruction (default 2)
#   pvg_add_vm_check(GROUP TEST FILES name ... COMMAND cmd args ...)
#                                    a host-side check, ctest test vm.GROUP.TEST: runs
#                                    cmd args FILE... on the files the guest sent back
#
# Every VM test has the label "vm". A missing QEMU or kernel skips them (exit 77) on a
# developer's machine and fails them in CI (see tools/vm/required.sh).

set(PVG_VM_TOOLS ${PROJECT_SOURCE_DIR}/tools/vm)

function(pvg_vm_static target)
  target_link_options(${target} PRIVATE -static)
endfunction()

function(_pvg_vm_prepare_test)
  if(TEST vm.prepare)
    return()
  endif()
  # Downloads and builds the kernel and base initramfs on first use (about 20 s plus
  # the 70 MB download), then only checks the cache.
  add_test(NAME vm.prepare COMMAND bash ${PVG_VM_TOOLS}/run-group.sh --prepare-only)
  set_tests_properties(vm.prepare PROPERTIES FIXTURES_SETUP pvg_vm_prepared LABELS vm
                       SKIP_RETURN_CODE 77 TIMEOUT 900)
endfunction()

function(pvg_add_vm_group name)
  cmake_parse_arguments(ARG "" "SCRIPT;TIMEOUT;ICOUNT_SHIFT" "IFACES;GTESTS;PROGRAMS;DYNAMIC_PROGRAMS;DATA;STEPS" ${ARGN})
  if(NOT ARG_SCRIPT)
    message(FATAL_ERROR "pvg_add_vm_group(${name}): SCRIPT is required")
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  if("${ARG_ICOUNT_SHIFT}" STREQUAL "")  # (NOT would take a shift of 0 for none)
    set(ARG_ICOUNT_SHIFT 2)
  endif()
  get_filename_component(script ${ARG_SCRIPT} ABSOLUTE)
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/vm-${name})
  set_property(GLOBAL PROPERTY PVG_VM_DIR_${name} ${dir})
  _pvg_vm_prepare_test()

  set(args --name ${name} --out ${dir} --script ${script} --timeout ${ARG_TIMEOUT} --icount-shift ${ARG_ICOUNT_SHIFT})
  foreach(iface IN LISTS ARG_IFACES)
    list(APPEND args --iface ${iface})
  endforeach()
  foreach(target IN LISTS ARG_GTESTS)
    list(APPEND args --gtest $<TARGET_FILE:${target}>)
  endforeach()
  foreach(target IN LISTS ARG_PROGRAMS)
    list(APPEND args --program $<TARGET_FILE:${target}>)
  endforeach()
  foreach(target IN LISTS ARG_DYNAMIC_PROGRAMS)
    list(APPEND args --dynamic-program $<TARGET_FILE:${target}>)
  endforeach()
  foreach(file IN LISTS ARG_DATA)
    list(APPEND args --data ${file})
  endforeach()
  math(EXPR boot_timeout "${ARG_TIMEOUT} + 30")
  add_test(NAME vm.${name}.boot COMMAND bash ${PVG_VM_TOOLS}/run-group.sh ${args})
  set_tests_properties(vm.${name}.boot PROPERTIES FIXTURES_SETUP pvg_vm_${name} FIXTURES_REQUIRED pvg_vm_prepared
                       LABELS vm SKIP_RETURN_CODE 77 TIMEOUT ${boot_timeout})

  set(result bash ${PVG_VM_TOOLS}/result.sh ${dir})
  foreach(target IN LISTS ARG_GTESTS)
    # The result reader stands in for the program: ctest asks it for each case's verdict,
    # and it lists the cases by running the static program on the host.
    set_property(TARGET ${target} PROPERTY CROSSCOMPILING_EMULATOR ${result} gtest)
    gtest_discover_tests(${target} TEST_PREFIX vm.${name}. DISCOVERY_TIMEOUT 60
                         PROPERTIES FIXTURES_REQUIRED pvg_vm_${name} LABELS vm SKIP_RETURN_CODE 77 TIMEOUT 30)
  endforeach()
  foreach(step IN LISTS ARG_STEPS)
    add_test(NAME vm.${name}.${step} COMMAND ${result} step ${step})
    set_tests_properties(vm.${name}.${step} PROPERTIES FIXTURES_REQUIRED pvg_vm_${name} LABELS vm
                         SKIP_RETURN_CODE 77 TIMEOUT 30)
  endforeach()
endfunction()

function(pvg_add_vm_check group test)
  cmake_parse_arguments(ARG "" "" "FILES;COMMAND" ${ARGN})
  get_property(dir GLOBAL PROPERTY PVG_VM_DIR_${group})
  if(NOT dir)
    message(FATAL_ERROR "pvg_add_vm_check(${group} ${test}): no VM group ${group} (add it first)")
  endif()
  set(file_args)
  set(file_paths)
  foreach(f IN LISTS ARG_FILES)
    list(APPEND file_args --file ${f})
    list(APPEND file_paths ${dir}/files/${f})
  endforeach()
  add_test(NAME vm.${group}.${test}
           COMMAND bash ${PVG_VM_TOOLS}/result.sh ${dir} check ${file_args} -- ${ARG_COMMAND} ${file_paths})
  set_tests_properties(vm.${group}.${test} PROPERTIES FIXTURES_REQUIRED pvg_vm_${group} LABELS vm
                       SKIP_RETURN_CODE 77 TIMEOUT 60)
endfunction()
