# Test images for this board. Each prints over semihosting and exits with its
# failed-check count (faults: 255); ctest runs them under QEMU.
add_subdirectory(bringup)
