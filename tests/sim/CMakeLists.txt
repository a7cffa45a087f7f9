pvg_add_gtest(sim_world_test SOURCES sim_world_test.cpp LIBS pvg::host_sim pvg::host_robot pvg::host_model pvg::host_demo)
target_include_directories(sim_world_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../support)
pvg_add_gtest(sim_parts_test SOURCES sim_parts_test.cpp LIBS pvg::host_sim pvg::host_canlog pvg::host_demo)
pvg_add_gtest(sim_episode_test SOURCES sim_episode_test.cpp LIBS pvg::host_sim pvg::host_canlog pvg::host_image pvg::host_model
  pvg::host_train)
# Eigen at -O0 under ASan makes whole episodes slow; -O1 keeps the checks.
target_compile_options(sim_episode_test PRIVATE $<$<CONFIG:Debug>:-O1>)
