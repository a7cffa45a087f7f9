# Test images for this board. Each prints over semihosting and exits with its
# failed-check count (faults: 255); ctest runs them under QEMU.

include(fwdata.cmake)  # the host tools' data: pvg_fwdata, PVG_PACKED_IMAGE, PVG_FWDATA_TOOL_PATH

add_subdirectory(bringup)
add_subdirectory(selftest)
add_subdirectory(timing)
add_subdirectory(footprint)
add_subdirectory(app)
add_subdirectory(crypto)
add_subdirectory(trust)
