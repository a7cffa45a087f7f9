# Signed images and anti-rollback on this board: ImageBoot under a key area and the
# security counter, with images the host packed and signed (pvg keygen, pvg pack --sign)
# at build time. docs/image-format.md, "Signed images"; docs/timing.md, "Booting a signed image".
set(_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(_UNSIGNED ${_dir}/unsigned.pvgimg)
set(_SIGNED_A ${_dir}/signed_a.pvgimg)
set(_SIGNED_B ${_dir}/signed_b.pvgimg)
# A board without the float-to-fixed loader boots only images with the fixed-point form.
set(_pack_form "")
if(PVG_FIXED_FORM_ONLY)
  set(_pack_form --fixed-form)
endif()
set(_pack ${PVG_PACK_TOOL_PATH} pack --guides ${PROJECT_SOURCE_DIR}/host/data/guides/two_guides.json
          --urdf ${PVG_TEST_URDF} --sequence 5 --created 0 ${_pack_form})
add_custom_command(OUTPUT ${_UNSIGNED} ${_SIGNED_A} ${_SIGNED_B}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_dir}
  COMMAND ${CMAKE_COMMAND} -E rm -f ${_dir}/a.key ${_dir}/a.key.pub ${_dir}/b.key ${_dir}/b.key.pub
  COMMAND ${PVG_PACK_TOOL_PATH} keygen -o ${_dir}/a.key
  COMMAND ${PVG_PACK_TOOL_PATH} keygen -o ${_dir}/b.key
  COMMAND ${_pack} -o ${_UNSIGNED}
  COMMAND ${_pack} --sign ${_dir}/a.key --security-version 2 -o ${_SIGNED_A}
  COMMAND ${_pack} --sign ${_dir}/b.key --security-version 2 -o ${_SIGNED_B}
  DEPENDS ${PVG_HOST_TOOLS_TARGET}
  COMMENT "pvg keygen, pvg pack --sign: the trust test's images"
  VERBATIM)
add_custom_target(pvg_trust_images DEPENDS ${_UNSIGNED} ${_SIGNED_A} ${_SIGNED_B})
configure_file(images.S.in ${_dir}/images.S @ONLY)
set_source_files_properties(${_dir}/images.S PROPERTIES OBJECT_DEPENDS "${_UNSIGNED};${_SIGNED_A};${_SIGNED_B}")

if(PVG_BOARD_HAS_FPU)
  set(_fixed 0)
  set(_soft "")
else()
  set(_fixed 1)
  set(_soft ALLOW_SOFT_FLOAT ALLOW_SOFT_DOUBLE)  # boot only: the validator's float32 checks, the fixed loader
endif()
pvg_add_firmware(pvg_trust_test SOURCES main.cpp ../timing/tick_counter.cpp ${_dir}/images.S
  LIBS pvg::core pvg::cortexm_hal ${_soft})
add_dependencies(pvg_trust_test pvg_trust_images)
target_include_directories(pvg_trust_test PRIVATE ../common ../timing)
# The largest step of a signed commit's stepped verify [instructions], about 4 % above the
# measured on the M4F (docs/timing.md, "A signed commit in steps"); none on the M3 (its
# validator's float checks run in soft float: not measured yet).
if(PVG_BOARD_HAS_FPU)
  set(PVG_TRUST_STEP_BUDGET 43000 CACHE STRING "budget of the largest commit-verify step [instructions]")
else()
  set(PVG_TRUST_STEP_BUDGET 0 CACHE STRING "budget of the largest commit-verify step [instructions] (0: none)")
endif()
target_compile_definitions(pvg_trust_test PRIVATE PVG_TRUST_FIXED=${_fixed} PVG_TRUST_STEP_BUDGET=${PVG_TRUST_STEP_BUDGET})
pvg_add_qemu_test(trust IMAGE pvg_trust_test ICOUNT 6 TIMEOUT 120)
