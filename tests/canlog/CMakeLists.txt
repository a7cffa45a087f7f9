pvg_add_gtest(canlog_parse_test SOURCES parse_test.cpp LIBS pvg::host_canlog)
pvg_add_gtest(canlog_checker_test SOURCES checker_test.cpp LIBS pvg::host_canlog)
pvg_add_gtest(canlog_protocol_test SOURCES protocol_test.cpp LIBS pvg::host_canlog_protocol)
