# The host target's CAN backends: the simulated bus and SocketCAN.
target_sources(pvg_target_host PRIVATE src/sim_bus.cpp src/socketcan.cpp src/can_backend.cpp)
target_include_directories(pvg_target_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
