pvg_add_gtest(sim_world_test SOURCES sim_world_test.cpp LIBS pvg_test_sim_support pvg::host_sim pvg::host_robot pvg::host_model pvg::host_demo)
pvg_add_gtest(sim_parts_test SOURCES sim_parts_test.cpp LIBS pvg_test_sim_support pvg::host_sim pvg::host_canlog pvg::host_demo)
pvg_add_gtest(sim_episode_test HOT SOURCES sim_episode_test.cpp LIBS pvg::host_sim pvg::host_canlog pvg::host_image pvg::host_model
  pvg::host_train)

# `pvg sim --can` on an interface that cannot be had fails at once and names it: on a
# kernel without AF_CAN (this machine) as on one without such an interface. (The
# multi-process run itself is the SocketCAN VM's `sim` group, tests/vm.)
set(_sim_img ${CMAKE_CURRENT_BINARY_DIR}/sim_cli.img)
add_test(NAME pvg_cli_sim_can_names_a_missing_interface
  COMMAND sh -c "\"$1\" pack --guides \"$2\" -o \"$3\" >/dev/null || exit 2; \
out=$(\"$1\" sim --can pvgnocan9 --image \"$3\" --app-timeout 1 2>&1); rc=$?; echo \"$out\"; \
[ $rc -ne 0 ] && echo \"$out\" | grep -q 'pvgnocan9'"
  sh $<TARGET_FILE:pvg> ${PROJECT_SOURCE_DIR}/host/data/guides/two_guides.json ${_sim_img})
set_tests_properties(pvg_cli_sim_can_names_a_missing_interface PROPERTIES TIMEOUT 60)

# An image that names its drives' encoders (pvg pack --encoder: 4096 counts × 100:1 on
# six joints, SI units on the seventh): the app converts with them, and pvg sim's
# simulated drives stand for those drives, so a hard-mode episode completes without a
# fault (with the drives' own 2^20 counts the angles would be 2.56 times too large).
set(_enc_img ${CMAKE_CURRENT_BINARY_DIR}/sim_encoder.img)
add_test(NAME pvg_cli_sim_image_encoders
  COMMAND sh -c "\"$1\" pack --guides \"$2\" -o \"$3\" --encoder 4096,gear=100/1 --encoder 7=4096,gear=101/2,si >/dev/null || exit 2; \
\"$1\" sim --image \"$3\" --mode hard --episodes 1"
  sh $<TARGET_FILE:pvg> ${PROJECT_SOURCE_DIR}/host/data/guides/two_guides.json ${_enc_img})
set_tests_properties(pvg_cli_sim_image_encoders PROPERTIES
  PASS_REGULAR_EXPRESSION "summary: 1 episodes, completed 1, .*collisions 0"
  FAIL_REGULAR_EXPRESSION "fault")
pvg_add_gtest(lockstep_session_test HOT SOURCES lockstep_session_test.cpp LIBS pvg::host_sim pvg::host_image pvg::host_model
  pvg::host_train)
