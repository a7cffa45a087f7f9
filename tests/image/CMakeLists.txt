# Flash image tests: SHA-256, format, validator, A/B slots over simulated NOR flash,
# host writer and inspector, and the pvg pack / inspect commands.
find_package(OpenSSL REQUIRED)

# Valid images built in code (core only); also used by the fuzz seed generator.
add_library(pvg_image_test_support STATIC support/synthetic_image.cpp)
target_include_directories(pvg_image_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pvg_image_test_support PUBLIC pvg::core PRIVATE pvg::warnings)

pvg_add_gtest(pvg_sha256_tests SOURCES sha256_test.cpp LIBS pvg::core OpenSSL::Crypto)

pvg_add_gtest(pvg_image_format_tests
  SOURCES image_format_test.cpp image_corruption_test.cpp image_reasons_test.cpp image_index_test.cpp fixed_form_test.cpp
  LIBS pvg_image_test_support pvg::core)
set_source_files_properties(image_format_test.cpp PROPERTIES COMPILE_DEFINITIONS PVG_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs")

pvg_add_gtest(pvg_image_slot_tests
  SOURCES flash_test.cpp slots_test.cpp
  LIBS pvg_image_test_support pvg::core pvg::target_host)

pvg_add_gtest(pvg_host_image_tests
  SOURCES host_image_test.cpp
  LIBS pvg::host_image pvg::host_model pvg::host_robot pvg::host_common pvg::core)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(pvg_host_image_tests PRIVATE nlohmann_json::nlohmann_json)

# The commands end to end: pack the bundled set, inspect it, refuse what is wrong.
if(TARGET pvg)  # the CLI exists in the release build only (PVG_HOST_TOOLS)
  set(_img ${CMAKE_CURRENT_BINARY_DIR}/cli_two_guides.img)
  add_test(NAME pvg_cli_pack COMMAND pvg pack --guides ${PROJECT_SOURCE_DIR}/host/data/guides/two_guides.json
           --sequence 7 --created 1700000000 -o ${_img})
  set_tests_properties(pvg_cli_pack PROPERTIES FIXTURES_SETUP cli_image)
  add_test(NAME pvg_cli_inspect_json COMMAND pvg inspect --json ${_img})
  set_tests_properties(pvg_cli_inspect_json PROPERTIES FIXTURES_REQUIRED cli_image
                       PASS_REGULAR_EXPRESSION "\"valid\": true")
  # Refusals: the exit code (tools/pvg/cli_support.hpp) and the message, not just any failure.
  set(_expect ${PROJECT_SOURCE_DIR}/tests/support/expect_exit.sh)
  add_test(NAME pvg_cli_inspect_rejects_non_image
           COMMAND ${_expect} 2 "two_guides.json: rejected: not a pvg guide image \\(bad magic\\) \\[bad_magic, code 2\\] at byte 0"
                   $<TARGET_FILE:pvg> inspect ${PROJECT_SOURCE_DIR}/host/data/guides/two_guides.json)
  add_test(NAME pvg_cli_pack_refuses_over_limit
           COMMAND ${_expect} 1 "guides\\[0\\] 'lower shelf' \\(id 1\\) has 5 Gaussians; the image is packed for at most 4 per guide \\(max_gaussians\\)"
                   $<TARGET_FILE:pvg> pack --guides ${PROJECT_SOURCE_DIR}/host/data/guides/two_guides.json --max-gaussians 4
                   -o ${CMAKE_CURRENT_BINARY_DIR}/cli_refused.img)
  # Issue 18: an image the app would refuse on the default board is refused by pack, and
  # (packed for another board) by inspect, with the board reason; the update test is tests/app/trial_boot_test.
  add_test(NAME pvg_cli_pack_refuses_tick_rate_the_app_refuses
           COMMAND ${_expect} 1 "the app would refuse the packed image on the default board .*worst-case CAN bus load above 70 % .*\\[board_bus_load, code 83\\] at byte 1004"
                   $<TARGET_FILE:pvg> pack --guides ${PROJECT_SOURCE_DIR}/host/data/guides/two_guides.json --tick-rate 2000
                   -o ${CMAKE_CURRENT_BINARY_DIR}/cli_refused.img)
  add_test(NAME pvg_cli_inspect_refuses_tick_rate_the_app_refuses
           COMMAND bash -c "$<TARGET_FILE:pvg> pack --guides ${PROJECT_SOURCE_DIR}/host/data/guides/two_guides.json --tick-rate 2000 --no-board-check -o ${CMAKE_CURRENT_BINARY_DIR}/cli_2000hz.img >/dev/null && ${_expect} 2 'cli_2000hz.img: rejected: worst-case CAN bus load above 70 % at the image.s tick rate on this board \\[board_bus_load, code 83\\] at byte 1004' $<TARGET_FILE:pvg> inspect ${CMAKE_CURRENT_BINARY_DIR}/cli_2000hz.img")
  # Joint limits: an override lands in the image; a limit that cannot hold is refused by joint and field.
  add_test(NAME pvg_cli_pack_joint_limit_override
           COMMAND bash -c "$<TARGET_FILE:pvg> pack --guides ${PROJECT_SOURCE_DIR}/host/data/guides/two_guides.json --joint-limit 5:effort=9.5 --joint-limit 1:upper=0.5 -o ${CMAKE_CURRENT_BINARY_DIR}/cli_limits.img >/dev/null && $<TARGET_FILE:pvg> inspect ${CMAKE_CURRENT_BINARY_DIR}/cli_limits.img")
  set_tests_properties(pvg_cli_pack_joint_limit_override PROPERTIES
                       PASS_REGULAR_EXPRESSION "joint 1: position -2.8973 .. 0.5000 rad.*joint 5: position -2.8973 .. 2.8973 rad, velocity 2.61 rad/s, effort 9.5 N m")
  add_test(NAME pvg_cli_pack_refuses_reversed_joint_limit
           COMMAND ${_expect} 1 "joint 3 'panda_joint3': limits lower -2.8973, upper -3 \\[rad\\], velocity 2.175 \\[rad/s\\], effort 87 \\[N m\\]: lower must be below upper"
                   $<TARGET_FILE:pvg> pack --guides ${PROJECT_SOURCE_DIR}/host/data/guides/two_guides.json --joint-limit 3:upper=-3
                   -o ${CMAKE_CURRENT_BINARY_DIR}/cli_refused.img)
  # --drive-eds: the bundled FD drive can run the standard profile on fd; the classic one cannot, by file and line.
  add_test(NAME pvg_cli_pack_drive_eds_fd
           COMMAND pvg pack --guides ${PROJECT_SOURCE_DIR}/host/data/guides/two_guides.json
                   --drive-eds ${PROJECT_SOURCE_DIR}/host/data/drives/pvg_fd_drive.eds -o ${CMAKE_CURRENT_BINARY_DIR}/cli_eds.img)
  add_test(NAME pvg_cli_pack_drive_eds_classic_refused_on_fd
           COMMAND ${_expect} 1 "joint 2: .*pvg_classic_drive.eds:[0-9]+: \\[DummyUsage\\] Dummy0007: .*the shared RPDO maps 32-bit dummy entries"
                   $<TARGET_FILE:pvg> pack --guides ${PROJECT_SOURCE_DIR}/host/data/guides/two_guides.json
                   --drive-eds ${PROJECT_SOURCE_DIR}/host/data/drives/pvg_classic_drive.eds -o ${CMAKE_CURRENT_BINARY_DIR}/cli_refused.img)
  add_test(NAME pvg_cli_pack_drive_eds_classic_on_classic
           COMMAND pvg pack --guides ${PROJECT_SOURCE_DIR}/host/data/guides/two_guides.json --bus classic
                   --drive-eds 3=${PROJECT_SOURCE_DIR}/host/data/drives/pvg_classic_drive.eds -o ${CMAKE_CURRENT_BINARY_DIR}/cli_eds_classic.img)
  add_test(NAME pvg_cli_pack_drive_eds_joint_out_of_range
           COMMAND ${_expect} 1 "--drive-eds '9=x.eds': expected FILE or J=FILE with J in 1..7"
                   $<TARGET_FILE:pvg> pack --guides ${PROJECT_SOURCE_DIR}/host/data/guides/two_guides.json
                   --drive-eds 9=x.eds -o ${CMAKE_CURRENT_BINARY_DIR}/cli_refused.img)
  # --encoder: every joint's, then one joint's in SI units, into the image as inspect shows them;
  # a setting the app could not convert is refused, naming it.
  add_test(NAME pvg_cli_pack_encoder
           COMMAND bash -c "$<TARGET_FILE:pvg> pack --guides ${PROJECT_SOURCE_DIR}/host/data/guides/two_guides.json --encoder 4096,gear=100/1 --encoder 7=4096,gear=101/2,si -o ${CMAKE_CURRENT_BINARY_DIR}/cli_encoder.img >/dev/null && $<TARGET_FILE:pvg> inspect ${CMAKE_CURRENT_BINARY_DIR}/cli_encoder.img")
  set_tests_properties(pvg_cli_pack_encoder PROPERTIES
                       PASS_REGULAR_EXPRESSION "joint 6:[^\n]*\n[^\n]*drive: vendor 0x00000000, product 0x00000000, 4096 counts/rev, gear 100:1\n.*joint 7:[^\n]*\n[^\n]*drive: vendor 0x00000000, product 0x00000000, SI units, 4096 counts/rev, gear 101:2")
  add_test(NAME pvg_cli_pack_refuses_encoder_not_whole
           COMMAND ${_expect} 1 "--encoder '4096,gear=101/3': 4096 counts x 101/3 is not a whole number of counts per joint revolution"
                   $<TARGET_FILE:pvg> pack --guides ${PROJECT_SOURCE_DIR}/host/data/guides/two_guides.json --encoder 4096,gear=101/3
                   -o ${CMAKE_CURRENT_BINARY_DIR}/cli_refused.img)
  add_test(NAME pvg_cli_pack_refuses_bad_encoder_syntax
           COMMAND ${_expect} 1 "--encoder '8=4096': expected \\[J=\\]COUNTS"
                   $<TARGET_FILE:pvg> pack --guides ${PROJECT_SOURCE_DIR}/host/data/guides/two_guides.json --encoder 8=4096
                   -o ${CMAKE_CURRENT_BINARY_DIR}/cli_refused.img)
  # Sequences: --previous takes the image's + 1; 0xFFFFFFFF is refused.
  add_test(NAME pvg_cli_pack_previous_sequence
           COMMAND bash -c "$<TARGET_FILE:pvg> pack --guides ${PROJECT_SOURCE_DIR}/host/data/guides/two_guides.json --sequence 41 -o ${CMAKE_CURRENT_BINARY_DIR}/cli_seq_a.img >/dev/null && $<TARGET_FILE:pvg> pack --guides ${PROJECT_SOURCE_DIR}/host/data/guides/two_guides.json --previous ${CMAKE_CURRENT_BINARY_DIR}/cli_seq_a.img -o ${CMAKE_CURRENT_BINARY_DIR}/cli_seq_b.img")
  set_tests_properties(pvg_cli_pack_previous_sequence PROPERTIES PASS_REGULAR_EXPRESSION "cli_seq_b.img: [0-9]+ bytes, sequence 42,")
  add_test(NAME pvg_cli_pack_refuses_reserved_sequence
           COMMAND ${_expect} 1 "sequence 4294967295 \\(0xFFFFFFFF\\) is reserved"
                   $<TARGET_FILE:pvg> pack --guides ${PROJECT_SOURCE_DIR}/host/data/guides/two_guides.json --sequence 4294967295
                   -o ${CMAKE_CURRENT_BINARY_DIR}/cli_refused.img)
  add_test(NAME pvg_cli_pack_previous_must_be_an_image
           COMMAND ${_expect} 1 "--previous .*two_guides.json: not a valid image"
                   $<TARGET_FILE:pvg> pack --guides ${PROJECT_SOURCE_DIR}/host/data/guides/two_guides.json
                   --previous ${PROJECT_SOURCE_DIR}/host/data/guides/two_guides.json -o ${CMAKE_CURRENT_BINARY_DIR}/cli_refused.img)
  add_test(NAME pvg_cli_pack_refuses_bad_joint_limit_syntax
           COMMAND ${_expect} 1 "--joint-limit '3-upper=1': expected J:FIELD=VALUE"
                   $<TARGET_FILE:pvg> pack --guides ${PROJECT_SOURCE_DIR}/host/data/guides/two_guides.json --joint-limit 3-upper=1
                   -o ${CMAKE_CURRENT_BINARY_DIR}/cli_refused.img)

  # Bad input as a new user would try it (issue 15): tests/cli/pvg_cli_cases.sh, one test a case.
  set(_cli_cases
    pack_guides_as_output pack_params_as_output pack_urdf_as_output pack_output_hard_link_to_input
    train_report_is_the_output train_report_is_a_demonstration train_output_given_twice
    train_output_is_a_symlinked_demonstration
    pack_urdf_mass_not_a_number pack_urdf_link_with_two_parents
    pack_params_number_overflows pack_guides_prior_overflows pack_params_wrong_type
    train_label_not_utf8 train_file_name_not_utf8 train_negative_samples
    params_version_does_not_wrap guide_id_does_not_wrap integer_options_have_ranges
    inspect_a_folder inspect_dev_zero inspect_a_huge_file
    replaced_file_keeps_its_mode output_name_at_name_max stale_temporary_removed
    journal_of_a_killed_train_finished
    unknown_subcommand version)
  if(NOT PVG_SANITIZE)
    # An address-space limit (ASan reserves terabytes), and kills timed for a release build.
    list(APPEND _cli_cases last_resort_handler train_killed_leaves_old_or_new)
  endif()
  foreach(_case IN LISTS _cli_cases)
    add_test(NAME pvg_cli_${_case}
             COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli/pvg_cli_cases.sh $<TARGET_FILE:pvg> ${PROJECT_SOURCE_DIR}/host/data ${_case})
    set_tests_properties(pvg_cli_${_case} PROPERTIES TIMEOUT 60 LABELS cli)
  endforeach()
endif()

# Benchmark (prints numbers; not a test).
if(PVG_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(pvg_image_bench image_bench.cpp)
  target_link_libraries(pvg_image_bench PRIVATE pvg_image_test_support pvg::core pvg::target_host
                        benchmark::benchmark pvg::warnings)
endif()

pvg_add_gtest(pvg_image_no_allocation_tests
  SOURCES image_no_allocation_test.cpp
  LIBS pvg_image_test_support pvg::core)
