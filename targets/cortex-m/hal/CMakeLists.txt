# pvg_cortexm_hal: the HAL of the MPS2 boards (both have the same memory map and
# peripherals): clock (SysTick), image flash over a memory region, CAN as memory-backed
# frame queues (QEMU's MPS2 boards have no CAN controller), the CMSDK APB watchdog and
# a log sink on the semihosting console. Implements the interfaces in hal/.
add_library(pvg_cortexm_hal STATIC
  src/memory_flash.cpp
  src/cmsdk_watchdog.cpp
  src/console_log.cpp
)
add_library(pvg::cortexm_hal ALIAS pvg_cortexm_hal)
target_include_directories(pvg_cortexm_hal PUBLIC include)
target_link_libraries(pvg_cortexm_hal PUBLIC pvg::hal pvg::cortexm_runtime PRIVATE pvg::warnings)
