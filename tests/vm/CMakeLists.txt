# SocketCAN against a real Linux CAN stack: programs linked -static that run inside the
# test VM (tools/vm/, docs/socketcan-vm.md), and the host-side checks of what they
# recorded. Static linking rules out the sanitizers, so these are built and run in the
# non-sanitized presets (host-release) only.
if(PVG_SANITIZE)
  message(STATUS "VM tests: not in sanitized builds (their programs are linked -static); see host-release")
  return()
endif()
include(PvgVm)

# The kernel's raw CAN socket API, as a backend relies on it.
add_executable(vm_raw_socketcan_test raw_socketcan_test.cpp)
target_link_libraries(vm_raw_socketcan_test PRIVATE GTest::gtest GTest::gtest_main pvg::warnings)
pvg_vm_static(vm_raw_socketcan_test)

# Traffic for the candump recordings and cansend injection (traffic.hpp).
add_executable(vm_can_traffic can_traffic.cpp)
target_link_libraries(vm_can_traffic PRIVATE pvg::host_canlog pvg::warnings)
pvg_vm_static(vm_can_traffic)

# Host side: checks the candump logs the guest sends back.
add_executable(vm_check_traffic_log check_traffic_log.cpp)
target_link_libraries(vm_check_traffic_log PRIVATE pvg::host_canlog pvg::warnings)

pvg_add_vm_group(socketcan
  SCRIPT socketcan.vm.sh
  IFACES vcan0 vcan1
  GTESTS vm_raw_socketcan_test
  PROGRAMS vm_can_traffic
  STEPS traffic.vocabulary traffic.inject traffic.cycle
  TIMEOUT 120)
pvg_add_vm_check(socketcan candump.vocabulary FILES vocabulary.log
  COMMAND $<TARGET_FILE:vm_check_traffic_log> vocabulary)
pvg_add_vm_check(socketcan candump.cycle FILES cycle.log
  COMMAND $<TARGET_FILE:vm_check_traffic_log> cycle)
