# CAN protocol, bus model, simulated drives and SocketCAN backend tests.
pvg_add_gtest(can_protocol_test SOURCES protocol_test.cpp bit_timing_test.cpp LIBS pvg::core)
pvg_add_gtest(can_sim_bus_test SOURCES sim_bus_test.cpp LIBS pvg::target_host)
pvg_add_gtest(can_drive_test SOURCES drive_test.cpp LIBS pvg::host_drives)
pvg_add_gtest(can_sdo_transfer_test SOURCES sdo_transfer_test.cpp LIBS pvg::host_drives pvg_test_allocation_counter)
pvg_add_gtest(can_isotp_test SOURCES isotp_test.cpp LIBS pvg::core pvg_test_allocation_counter)
pvg_add_gtest(can_socketcan_test SOURCES socketcan_test.cpp LIBS pvg::target_host)
pvg_add_gtest(can_dbc_test SOURCES dbc_test.cpp LIBS pvg::host_drives pvg::host_common)

# `pvg busload`: the default FD configuration passes, classic CAN at 1 kHz is refused.
if(TARGET pvg)  # the CLI exists in the release build only (PVG_HOST_TOOLS)
  add_test(NAME pvg_busload_fd_7_joints_1khz_ok COMMAND pvg busload)
  add_test(NAME pvg_busload_classic_1khz_refused
           COMMAND ${PROJECT_SOURCE_DIR}/tests/support/expect_exit.sh 2 "^pvg busload: refused: worst-case bus load above 70 %$"
                   $<TARGET_FILE:pvg> busload --bus classic)
endif()
