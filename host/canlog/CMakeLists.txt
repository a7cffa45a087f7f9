# candump -L logs: parsing, formatting, and a rule checker over a classified log
# (used on the host to check what a VM test recorded on a real Linux CAN bus).
add_library(pvg_host_canlog STATIC src/frame.cpp src/parse.cpp src/checker.cpp src/write.cpp)
add_library(pvg::host_canlog ALIAS pvg_host_canlog)
target_include_directories(pvg_host_canlog PUBLIC include)
target_link_libraries(pvg_host_canlog PUBLIC pvg::host_common PRIVATE pvg::warnings)
target_compile_features(pvg_host_canlog PUBLIC cxx_std_20)

# The pvg protocol's classifier for the checker: the protocol table (the DBC's source)
# and the core's decoders.
add_library(pvg_host_canlog_protocol STATIC src/protocol.cpp)
add_library(pvg::host_canlog_protocol ALIAS pvg_host_canlog_protocol)
target_link_libraries(pvg_host_canlog_protocol PUBLIC pvg::host_canlog pvg::core pvg::hal PRIVATE pvg::host_drives pvg::warnings)
