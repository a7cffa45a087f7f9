# pvg_target_host: the Linux host target's implementations of the HAL interfaces
# (simulated CAN bus, SocketCAN, flash, clock). Each backend adds its sources from its
# own subfolder.
add_library(pvg_target_host STATIC)
add_library(pvg::target_host ALIAS pvg_target_host)
target_link_libraries(pvg_target_host PUBLIC pvg::core pvg::hal PRIVATE pvg::warnings)
target_compile_features(pvg_target_host PUBLIC cxx_std_20)

add_subdirectory(flash)
add_subdirectory(can)
add_subdirectory(system)
