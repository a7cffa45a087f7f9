# The controller app on the host target with simulated drives.
# HOT (tests/CMakeLists.txt): 10 000 closed-loop ticks in the test file itself.
pvg_add_gtest(app_test HOT SOURCES app_test.cpp LIBS pvg::host_app_rig pvg::host_model pvg::host_robot)
pvg_add_gtest(app_standard_profile_test HOT SOURCES standard_profile_test.cpp
  LIBS pvg::host_app_rig pvg::host_model pvg::host_robot pvg::host_eds pvg_test_support)
pvg_add_gtest(app_joint_limits_test HOT SOURCES joint_limits_test.cpp LIBS pvg::host_app_rig pvg::host_model pvg::host_robot)
pvg_add_gtest(app_faults_test HOT SOURCES app_faults_test.cpp LIBS pvg::host_app_rig pvg::host_model pvg::host_robot)
pvg_add_gtest(app_foreign_senders_test HOT SOURCES foreign_senders_test.cpp LIBS pvg::host_app_rig pvg::host_model pvg::host_robot)
pvg_add_gtest(app_image_boot_test HOT SOURCES app_image_boot_test.cpp
  LIBS pvg::host_app_rig pvg::host_model pvg::host_robot pvg::host_image pvg::target_host)
# Trial boot, confirm and fallback: every reason the app refuses an update ends on the old image.
pvg_add_gtest(app_trial_boot_test HOT SOURCES trial_boot_test.cpp
  LIBS pvg::host_app_rig pvg::host_model pvg::host_robot pvg::host_image pvg::target_host)
pvg_add_gtest(app_image_rules_test SOURCES image_rules_test.cpp LIBS pvg::core)
pvg_add_gtest(app_scalar_io_test SOURCES scalar_io_test.cpp LIBS pvg::core)
# The app's parts on their own (no bus, drives or clock): pvg::core and a scripted port.
pvg_add_gtest(app_parts_test SOURCES parts/drive_bus_test.cpp parts/host_link_server_test.cpp
  parts/fault_reaction_test.cpp parts/torque_output_test.cpp parts/command_stage_test.cpp
  LIBS pvg::core pvg::target_host)
# The image upload over the bus: good upload + trial boot, busy, abort, timeout, corrupted
# segment, the validator's refusal, a signed image's commit verified in idle-poll steps
# (tampered, aborted, power cut mid-verify; OpenSSL signs), and the control cycle's misses
# during an upload (FD and classic; the measured numbers are printed). The session alone: a power cut after
# every flash operation of an upload, and no allocation in its poll.
find_package(OpenSSL REQUIRED)
pvg_add_gtest(app_update_test HOT SOURCES update_test.cpp
  LIBS pvg::host_app_rig pvg::host_model pvg::host_robot pvg::host_image pvg::target_host OpenSSL::Crypto)
pvg_add_gtest(app_update_power_cut_test SOURCES update_power_cut_test.cpp
  LIBS pvg::host_drives pvg::host_image pvg::target_host pvg_test_allocation_counter)
# Hot swap of a committed image's guides between two ticks (app/guide_swap.hpp): phases kept,
# torque continuous, trial confirm and revert, refusals, six new guides searched over idle
# polls, a new upload cancelling the search, and no allocation over 2·10⁴ ticks.
pvg_add_gtest(app_hot_swap_test HOT SOURCES hot_swap_test.cpp
  LIBS pvg::host_app_rig pvg::host_model pvg::host_robot pvg::host_image pvg::target_host pvg_test_allocation_counter)
# Authenticated host commands (app/command_auth.hpp): unauthenticated, replayed, stale and
# wrongly-MACed commands and upload requests refused, counted, never acted on.
pvg_add_gtest(app_command_auth_test HOT SOURCES command_auth_test.cpp
  LIBS pvg::host_app_rig pvg::host_model pvg::host_robot pvg::host_image pvg::target_host)
# Teaching telemetry: the tool frames at their rate equal to the engine's x_r, ẋ_r; the
# escape event in soft mode after its hold, once; neither when off.
pvg_add_gtest(app_teach_telemetry_test HOT SOURCES teach_telemetry_test.cpp LIBS pvg::host_app_rig pvg::host_model pvg::host_robot)
