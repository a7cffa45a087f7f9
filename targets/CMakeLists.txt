# Board targets. The host target (Linux HAL, simulated bus) is built with the host
# parts (and for the fuzz build: the controller app target); the Cortex-M boards by their
# cross presets (cortex-m4f, cortex-m3).
if(NOT CMAKE_CROSSCOMPILING)
  add_subdirectory(host/fatal)  # hal::fatal for every host build
endif()
if(PVG_BUILD_HOST OR PVG_FUZZ)
  add_subdirectory(host)
endif()
if(PVG_BUILD_HOST)
  add_subdirectory(stm32g4/logic)  # the NUCLEO-G474RE's driver logic, for its host tests
endif()
set(PVG_BOARD "" CACHE STRING "A real board to build for (stm32g474); empty: the QEMU board of PVG_ARM_CPU")
if(CMAKE_CROSSCOMPILING AND PVG_BOARD STREQUAL "stm32g474")
  add_subdirectory(stm32g4)
elseif(CMAKE_CROSSCOMPILING AND PVG_ARM_CPU)
  add_subdirectory(cortex-m)
endif()
