# SocketCAN against a real Linux CAN stack: programs that run inside the test VM
# (tools/vm/, docs/socketcan-vm.md) — linked -static, or the CLI with the host's shared
# libraries (the `sim` group) — and the host-side checks of what they recorded. Neither
# can carry the sanitizers' runtime into the VM, so these are built and run in the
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

# The SocketCAN backend's own tests (tests/can/socketcan_test.cpp: they skip on a
# kernel without AF_CAN, and must not skip in the VM: result.sh fails a skipped case)
# and its receive filters.
add_executable(vm_socketcan_backend_test ../can/socketcan_test.cpp socketcan_filter_test.cpp)
target_link_libraries(vm_socketcan_backend_test PRIVATE pvg::target_host GTest::gtest GTest::gtest_main pvg::warnings)
pvg_vm_static(vm_socketcan_backend_test)

# Traffic for the candump recordings and cansend injection (traffic.hpp).
add_executable(vm_can_traffic can_traffic.cpp)
target_link_libraries(vm_can_traffic PRIVATE pvg::host_canlog pvg::warnings)
pvg_vm_static(vm_can_traffic)

# pvg's ISO-TP endpoint on a raw socket, against the kernel's can-isotp (isotp_peer.cpp).
add_executable(vm_isotp_peer isotp_peer.cpp)
set_target_properties(vm_isotp_peer PROPERTIES OUTPUT_NAME isotp_peer)
target_link_libraries(vm_isotp_peer PRIVATE pvg::target_host pvg::core pvg::warnings)
pvg_vm_static(vm_isotp_peer)

# Host side: checks the candump logs the guest sends back.
add_executable(vm_check_traffic_log check_traffic_log.cpp)
target_link_libraries(vm_check_traffic_log PRIVATE pvg::host_canlog pvg::warnings)
add_executable(vm_check_isotp_log check_isotp_log.cpp)
target_link_libraries(vm_check_isotp_log PRIVATE pvg::host_canlog pvg::core pvg::warnings)

pvg_add_vm_group(socketcan
  SCRIPT socketcan.vm.sh
  IFACES vcan0 vcan1
  GTESTS vm_raw_socketcan_test vm_socketcan_backend_test
  PROGRAMS vm_can_traffic vm_isotp_peer
  STEPS traffic.vocabulary traffic.inject traffic.cycle
        isotp.classic.to-kernel isotp.classic.to-kernel.padded-bs-stmin
        isotp.classic.from-kernel isotp.classic.from-kernel.bs-stmin
        isotp.fd.to-kernel isotp.fd.from-kernel isotp.fd.tx-dl-16 isotp.fd.from-kernel.tx-dl-16-bs
  TIMEOUT 120)
pvg_add_vm_check(socketcan candump.vocabulary FILES vocabulary.log
  COMMAND $<TARGET_FILE:vm_check_traffic_log> vocabulary)
pvg_add_vm_check(socketcan candump.cycle FILES cycle.log
  COMMAND $<TARGET_FILE:vm_check_traffic_log> cycle)
pvg_add_vm_check(socketcan candump.isotp-timing FILES isotp-timing.log
  COMMAND $<TARGET_FILE:vm_check_isotp_log>)

# ---- The whole system over vcan0 (system.vm.sh): `pvg app` and `pvg drives` as
# separate processes, the CLI's own objects (tools/ pvg_cli_can), linked -static.
find_package(CLI11 REQUIRED)
add_executable(vm_pvg pvg_can_main.cpp)
set_target_properties(vm_pvg PROPERTIES OUTPUT_NAME pvg)
target_link_libraries(vm_pvg PRIVATE pvg_cli_can pvg::warnings)
pvg_vm_static(vm_pvg)

add_executable(vm_check_system_log check_system_log.cpp)
target_link_libraries(vm_check_system_log PRIVATE pvg::host_canlog_protocol pvg::host_common pvg::warnings)

# The image both processes load, packed from the bundled guides and robot by the host
# CLI; and the frames the guest injects. ctest does not build: these are built with
# the tests (ALL).
set(vm_image ${CMAKE_CURRENT_BINARY_DIR}/system.pvgimg)
set(vm_inject ${CMAKE_CURRENT_BINARY_DIR}/inject.txt)
add_custom_command(OUTPUT ${vm_image}
  COMMAND pvg pack --guides ${PROJECT_SOURCE_DIR}/host/data/guides/two_guides.json -o ${vm_image}
          --sequence 1 --created 1700000000 --tick-rate 1000 --mode hard
  DEPENDS pvg ${PROJECT_SOURCE_DIR}/host/data/guides/two_guides.json ${PROJECT_SOURCE_DIR}/host/data/robots/panda_like.urdf
  COMMENT "Packing the VM system test's image" VERBATIM)
add_custom_command(OUTPUT ${vm_inject} COMMAND vm_check_system_log frames ${vm_inject}
  DEPENDS vm_check_system_log COMMENT "Frames the VM system test injects" VERBATIM)
add_custom_target(vm_system_data ALL DEPENDS ${vm_image} ${vm_inject})

# The guest runs 5 000 ticks of 1 ms: 5 s of guest time plus the boot. A cycle costs the
# guest about 225 000 instructions (app, drives, candump and the kernel's CAN stack):
# at the default 4 ns per instruction that is 90 % of the period, so this group's guest
# runs at 2 ns per instruction (500 MIPS): about 45 % busy. The host cost is the same.
pvg_add_vm_group(system
  ICOUNT_SHIFT 1
  SCRIPT system.vm.sh
  IFACES vcan0
  PROGRAMS vm_pvg
  DATA ${vm_image} ${vm_inject} ${PROJECT_SOURCE_DIR}/host/data/drives/pvg_fd_drive.eds
  STEPS system.run system.standard
  TIMEOUT 210)
pvg_add_vm_check(system candump.system FILES system.log
  COMMAND $<TARGET_FILE:vm_check_system_log> check)
pvg_add_vm_check(system candump.standard FILES system-standard.log
  COMMAND $<TARGET_FILE:vm_check_system_log> check-standard)

# ---- The image upload over vcan0 (upload.vm.sh): `pvg upload` to a running `pvg app`
# (with `pvg drives`), a newer image committed and an older one refused. 3 000 ticks.
set(vm_upload_image ${CMAKE_CURRENT_BINARY_DIR}/upload.pvgimg)
add_custom_command(OUTPUT ${vm_upload_image}
  COMMAND pvg pack --guides ${PROJECT_SOURCE_DIR}/host/data/guides/two_guides.json -o ${vm_upload_image}
          --sequence 2 --created 1700000000 --tick-rate 1000 --mode soft
  DEPENDS pvg ${PROJECT_SOURCE_DIR}/host/data/guides/two_guides.json ${PROJECT_SOURCE_DIR}/host/data/robots/panda_like.urdf
  COMMENT "Packing the VM upload test's newer image" VERBATIM)
# A MAC key and a key area holding it (authenticated commands: upload.authenticated).
set(vm_mac_key ${CMAKE_CURRENT_BINARY_DIR}/upload.mac)
set(vm_key_area ${CMAKE_CURRENT_BINARY_DIR}/upload.keys)
add_custom_command(OUTPUT ${vm_mac_key} ${vm_key_area}
  COMMAND ${CMAKE_COMMAND} -E rm -f ${vm_mac_key} ${vm_key_area}
  COMMAND pvg keygen --mac -o ${vm_mac_key}
  COMMAND pvg provision -o ${vm_key_area} --mac-key ${vm_mac_key}
  DEPENDS pvg
  COMMENT "Making the VM upload test's MAC key and key area" VERBATIM)
add_custom_target(vm_upload_data ALL DEPENDS ${vm_upload_image} ${vm_mac_key} ${vm_key_area})
pvg_add_vm_group(upload
  ICOUNT_SHIFT 1
  SCRIPT upload.vm.sh
  IFACES vcan0
  PROGRAMS vm_pvg
  DATA ${vm_image} ${vm_upload_image} ${vm_mac_key} ${vm_key_area}
  STEPS upload.run upload.authenticated
  TIMEOUT 210)

# ---- The paper's setup over vcan0 (sim.vm.sh): `pvg sim --can` (MuJoCo arm, drives,
# person) and `pvg app --can` as separate processes — the CLI users run, linked
# against Debian's shared MuJoCo and urdfdom, which go into the VM with it. A plant
# step of the arm and person costs the guest about as much as the app's cycle, so the
# guest runs at 1 ns per instruction.
pvg_add_vm_group(sim
  ICOUNT_SHIFT 0
  SCRIPT sim.vm.sh
  IFACES vcan0
  DYNAMIC_PROGRAMS pvg
  DATA ${vm_image} ${PROJECT_SOURCE_DIR}/host/data/robots/panda_like.urdf ${vm_mac_key} ${vm_key_area}
  STEPS sim.run sim.authenticated
  TIMEOUT 240)
pvg_add_vm_check(sim episodes FILES sim.out
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_sim_output.sh)

# ---- Teaching a guide on the robot (teach.vm.sh): the sim, the app with only guide 1 in
# soft mode and `pvg teach` as three processes; three escapes recorded, trained, uploaded
# and hot swapped in while the loop runs, then used (issue 18 item 6, Fig. 9).
set(vm_teach_guides ${CMAKE_CURRENT_BINARY_DIR}/teach_guides.json)
set(vm_teach_image ${CMAKE_CURRENT_BINARY_DIR}/teach.pvgimg)
add_custom_command(OUTPUT ${vm_teach_guides}
  COMMAND /usr/bin/python3 -c "import json,sys; d=json.load(open(sys.argv[1])); d['guides']=d['guides'][:1]; json.dump(d,open(sys.argv[2],'w'))"
          ${PROJECT_SOURCE_DIR}/host/data/guides/two_guides.json ${vm_teach_guides}
  DEPENDS ${PROJECT_SOURCE_DIR}/host/data/guides/two_guides.json
  COMMENT "Guide 1 alone, for the VM teach test" VERBATIM)
add_custom_command(OUTPUT ${vm_teach_image}
  COMMAND pvg pack --guides ${vm_teach_guides} -o ${vm_teach_image} --sequence 1 --created 1700000000 --mode soft
  DEPENDS pvg ${vm_teach_guides} ${PROJECT_SOURCE_DIR}/host/data/robots/panda_like.urdf
  COMMENT "Packing the VM teach test's image" VERBATIM)
add_custom_target(vm_teach_data ALL DEPENDS ${vm_teach_guides} ${vm_teach_image})
pvg_add_vm_group(teach
  ICOUNT_SHIFT 0
  SCRIPT teach.vm.sh
  IFACES vcan0
  DYNAMIC_PROGRAMS pvg
  DATA ${vm_teach_image} ${vm_teach_guides} ${PROJECT_SOURCE_DIR}/host/data/robots/panda_like.urdf
  STEPS teach.run
  TIMEOUT 400)
pvg_add_vm_check(teach report FILES teach.out app.out
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_teach_output.sh)
