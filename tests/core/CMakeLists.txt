set(PVG_TEST_SUPPORT ${CMAKE_CURRENT_SOURCE_DIR}/../support)

pvg_add_gtest(core_gmr_test SOURCES gmr_test.cpp LIBS pvg::core pvg::host_model)
target_include_directories(core_gmr_test PRIVATE ${PVG_TEST_SUPPORT})

pvg_add_gtest(core_engine_test SOURCES engine_test.cpp LIBS pvg::core pvg::host_model pvg::host_robot pvg::host_demo)
target_include_directories(core_engine_test PRIVATE ${PVG_TEST_SUPPORT})

pvg_add_gtest(core_no_allocation_test SOURCES no_allocation_test.cpp LIBS pvg::core pvg::host_model pvg::host_robot pvg::host_demo
              pvg_test_allocation_counter)
target_include_directories(core_no_allocation_test PRIVATE ${PVG_TEST_SUPPORT})

pvg_add_gtest(core_check_test SOURCES check_test.cpp LIBS pvg::core)
pvg_add_gtest(core_angle_test SOURCES angle_test.cpp LIBS pvg::core)
pvg_add_gtest(core_float_functions_test SOURCES float_functions_test.cpp LIBS pvg::core)
