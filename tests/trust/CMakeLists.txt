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
# The commands end to end (keygen, provision, pack/train --sign, inspect --keys), one test a case.
if(TARGET pvg)
  foreach(_case keygen_modes_and_no_overwrite mac_keygen_and_provision provision_written_once inspect_signed_against_the_board
                inspect_refuses_unsigned inspect_refuses_foreign_signed inspect_refuses_bad_signature
                inspect_refuses_rolled_back inspect_json_names_the_signer pack_security_version_needs_a_key
                pack_failed_sign_keeps_the_old_image unsigned_pack_is_format_2 train_signs
                sim_boots_signed_refuses_the_rest)
    add_test(NAME pvg_cli_trust_${_case}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pvg_cli_trust.sh $<TARGET_FILE:pvg> ${PROJECT_SOURCE_DIR}/host/data ${_case})
    set_tests_properties(pvg_cli_trust_${_case} PROPERTIES TIMEOUT 60 LABELS cli)
  endforeach()
endif()
