# Trust (issue 19 items 2-3): the board's key area, signed images through the validator
# (OpenSSL signs, core verifies), the app's boot and confirm under keys and the security
# counter with every power cut of a confirm's counter raise, and the commands end to end.
find_package(OpenSSL REQUIRED)
pvg_add_gtest(pvg_trust_tests SOURCES key_area_test.cpp signed_image_test.cpp
  LIBS pvg_image_test_support pvg::core pvg::target_host OpenSSL::Crypto)
target_include_directories(pvg_trust_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/image)
# The app under a key area and a security counter (AppRig: simulated drives in lockstep).
pvg_add_gtest(app_signed_boot_test HOT SOURCES signed_boot_test.cpp
  LIBS pvg::host_app_rig pvg::host_model pvg::host_robot pvg::host_image pvg::target_host OpenSSL::Crypto)
