# The controller app against the host's recorded drive feedback, booted from a packed
# image in the board's flash slots (see main.cpp). The fixed-point core on the board
# without FPU, the float core on the other; the host runs the same app with the same
# scalar for the expected frames.
if(PVG_BOARD_HAS_FPU)
  set(_scalar float)
  set(_fixed 0)
  set(_soft "")
else()
  set(_scalar fixed)
  set(_fixed 1)
  # Boot-time only: the validator checks the image's float32 values (soft float); with
  # PVG_FIXED_FORM_ONLY the engine copies the image's fixed-point form, else fixed/load.hpp
  # converts the floats once in double (soft double). tools/check_soft_float.sh proves that
  # the fixed-point tick path calls neither.
  if(PVG_FIXED_FORM_ONLY)
    set(_soft ALLOW_SOFT_FLOAT)
  else()
    set(_soft ALLOW_SOFT_FLOAT ALLOW_SOFT_DOUBLE)
  endif()
endif()

# Main stack: tools/stack-usage.py's worst chain + the 1 KiB margin, in whole KiB with
# >= 512 B to spare. Since the update session's commit is stepped, the slot check at boot
# (ImageSlots::judge → check_image) holds the validator with its Ed25519 verifier on the
# stack (≈ 4 KB), and the chain runs through its double scalar multiplication. With the .ci
# call graphs (a fresh compile): app 11 260 / 11 132 B, upload 13 564 / 13 444 B (M4F / M3);
# from the disassembly alone (objects ccache restored keep no .ci) the app is 5 256 / 5 348 B.
# The analysis charges the update session's indirect calls every vtable slot they may
# reach, the boot path among them, so the figures are upper bounds; the painted high-water
# marks are far below (docs/timing.md, "Stacks").
# On the M3 the fixed-point cuts of issue 20 grew the boot's chain: with the .ci graphs app
# 14 916 B, upload 14 964 B; from the disassembly alone the upload image is 17 964 B, since
# ImageSlots::judge allocates its frame on several paths and the fallback sums them. The M3
# images take 20 KiB so that either analysis passes (a build from ccache has only the second).
if(PVG_BOARD_HAS_FPU)
  set(_stack 16384)
  set(_upload_stack 16384)
else()
  set(_stack 20480)
  set(_upload_stack 20480)
endif()

# One app test image per scenario: its trace header and image flash generated into its own
# folder. `app`: boot, drive set-up, running, a mode change. `app_upload`: the same, and an
# upload over the bus of the image plus one new guide while the app runs, committed and hot
# swapped in, then confirmed (pvg-fwdata app --upload-guides).
function(pvg_app_test_image name)
  cmake_parse_arguments(ARG "UPLOAD" "" "FWDATA_ARGS" ${ARGN})
  set(_image_stack ${_stack})
  if(ARG_UPLOAD)
    set(_image_stack ${_upload_stack})
  endif()
  set(_gen ${CMAKE_CURRENT_BINARY_DIR}/${name}-generated)
  set(PVG_IMAGE_FLASH_BIN ${_gen}/image_flash.bin)
  add_custom_command(OUTPUT ${_gen}/pvg_fwapp.hpp ${PVG_IMAGE_FLASH_BIN}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_gen}
    COMMAND ${PVG_FWDATA_TOOL_PATH} app --image ${PVG_PACKED_IMAGE} --urdf ${PVG_TEST_URDF} --scalar ${_scalar}
            --flash-out ${PVG_IMAGE_FLASH_BIN} -o ${_gen}/pvg_fwapp.hpp ${ARG_FWDATA_ARGS}
    DEPENDS ${PVG_FWDATA_TOOL_PATH} ${PVG_HOST_TOOLS_TARGET} ${PVG_PACKED_IMAGE} ${PVG_TEST_URDF}
    COMMENT "pvg-fwdata app: the host app's trace and the image flash (${name}, ${_scalar})"
    VERBATIM)
  add_custom_target(${name}_data DEPENDS ${_gen}/pvg_fwapp.hpp ${PVG_IMAGE_FLASH_BIN})
  add_dependencies(${name}_data pvg_packed_image)
  configure_file(image_flash.S.in ${_gen}/image_flash.S @ONLY)
  set_source_files_properties(${_gen}/image_flash.S PROPERTIES OBJECT_DEPENDS ${PVG_IMAGE_FLASH_BIN})
  pvg_add_firmware(${name} SOURCES main.cpp ../timing/tick_counter.cpp ${_gen}/image_flash.S
    LIBS pvg::core pvg::cortexm_hal ${_soft} MAIN_STACK_BYTES ${_image_stack})
  add_dependencies(${name} ${name}_data)
  target_include_directories(${name} PRIVATE ../common ../timing ${_gen})
  target_compile_definitions(${name} PRIVATE PVG_APP_FIXED=${_fixed} PVG_APP_UPLOAD=$<BOOL:${ARG_UPLOAD}>)
endfunction()

pvg_app_test_image(pvg_app_test)
pvg_app_test_image(pvg_app_upload_test UPLOAD
  FWDATA_ARGS --upload-guides ${PROJECT_SOURCE_DIR}/host/data/guides/two_guides.json)

# -icount: virtual time follows the instruction count, so the watchdog (on the virtual
# clock) cannot fire because the host machine was busy; shift 6 for the instruction counts
# the image prints (tick_counter.hpp).
pvg_add_qemu_test(app IMAGE pvg_app_test ICOUNT 6 TIMEOUT 300)
pvg_add_qemu_test(app.corrupt_image IMAGE pvg_app_test ICOUNT 4 ARGS corrupt TIMEOUT 60)
# On the M3 (PVG_FIXED_FORM_ONLY) the swap takes the image's fixed-point form instead of
# converting every guide in soft double, and the test runs there too, at -icount shift=4
# (16 ns per instruction, a 62.5 MHz part at one instruction per cycle; a Cortex-M3 runs at
# up to 120 MHz): the replay's idle polls between two cycles are the host's 10 µs polls,
# and during the upload they add up to more than the app's 20 ms watchdog at shift 6 on
# this core (the largest single poll while running is 89 k instructions). The counts the
# image prints assume shift 6: there they are a quarter of the instructions.
if(PVG_BOARD_HAS_FPU)
  pvg_add_qemu_test(app.upload IMAGE pvg_app_upload_test ICOUNT 6 TIMEOUT 300)
elseif(PVG_FIXED_FORM_ONLY)
  pvg_add_qemu_test(app.upload IMAGE pvg_app_upload_test ICOUNT 4 TIMEOUT 300)
endif()
