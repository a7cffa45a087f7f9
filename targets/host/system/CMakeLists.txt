# The host target's clock, watchdog and log sinks.
target_sources(pvg_target_host PRIVATE src/system.cpp)
target_include_directories(pvg_target_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
