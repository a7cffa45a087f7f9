# Shared by every Cortex-M board's images (the QEMU boards here, targets/stm32g4).
# Tick data from the host: pvg-fwdata (tools/fwdata) loads the bundled arm and guides
# with the host libraries and writes the content, the scripted joint states and the
# host's expected outputs as one header. The tool is a host program, so a cross build
# gets it from a host sub-build of this same source tree (built once, then only when
# its sources change), unless PVG_FWDATA_TOOL names one already built.
set(PVG_FWDATA_TOOL "" CACHE FILEPATH "A host-built pvg-fwdata to use instead of the host sub-build")
set(PVG_PACK_TOOL "" CACHE FILEPATH "A host-built pvg (for pvg pack) to use instead of the host sub-build")
if(PVG_FWDATA_TOOL AND PVG_PACK_TOOL)
  set(_fwdata_tool ${PVG_FWDATA_TOOL})
  set(_pack_tool ${PVG_PACK_TOOL})
  set(_fwdata_tool_target "")
else()
  include(ExternalProject)
  set(_host_dir ${CMAKE_BINARY_DIR}/host-tools)
  set(_fwdata_tool ${_host_dir}/tools/pvg-fwdata)
  set(_pack_tool ${_host_dir}/tools/pvg)
  ExternalProject_Add(pvg_host_tools
    SOURCE_DIR ${PROJECT_SOURCE_DIR}
    BINARY_DIR ${_host_dir}
    CMAKE_GENERATOR Ninja
    CMAKE_ARGS -DCMAKE_BUILD_TYPE=Release
               -DPVG_MAX_GUIDES=${PVG_MAX_GUIDES} -DPVG_MAX_GAUSSIANS=${PVG_MAX_GAUSSIANS}
               -DPVG_MAX_DOF=${PVG_MAX_DOF}
    BUILD_COMMAND ${CMAKE_COMMAND} --build <BINARY_DIR> --target pvg-fwdata pvg -j 2
    INSTALL_COMMAND ""
    BUILD_ALWAYS ON
    BUILD_BYPRODUCTS ${_fwdata_tool} ${_pack_tool})
  set(_fwdata_tool_target pvg_host_tools)
endif()

set(_fwdata_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)  # the including directory's
set(_urdf ${PROJECT_SOURCE_DIR}/host/data/robots/panda_like.urdf)
set(_guides ${PROJECT_SOURCE_DIR}/host/data/guides/two_guides.json)
add_custom_command(OUTPUT ${_fwdata_dir}/pvg_fwdata.hpp
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_fwdata_dir}
  COMMAND ${_fwdata_tool} --urdf ${_urdf} --guides ${_guides} ${PVG_FWDATA_EXTRA_ARGS} -o ${_fwdata_dir}/pvg_fwdata.hpp
  DEPENDS ${_fwdata_tool} ${_fwdata_tool_target} ${_urdf} ${_guides}
  COMMENT "pvg-fwdata: tick data for the test images"
  VERBATIM)
add_custom_target(pvg_fwdata_header DEPENDS ${_fwdata_dir}/pvg_fwdata.hpp)
add_library(pvg_fwdata INTERFACE)
target_include_directories(pvg_fwdata INTERFACE ${_fwdata_dir})
add_dependencies(pvg_fwdata pvg_fwdata_header)

# The packed guide image the app test boots from: the bundled guides and arm, packed by
# `pvg pack` with a fixed sequence and creation time (reproducible bytes).
# A board without the float-to-fixed loader (PVG_FIXED_FORM_ONLY) boots only from an image
# with the fixed-point form.
set(PVG_PACKED_IMAGE ${_fwdata_dir}/two_guides.pvgimg)
set(_pack_form "")
if(PVG_FIXED_FORM_ONLY)
  set(_pack_form --fixed-form)
endif()
add_custom_command(OUTPUT ${PVG_PACKED_IMAGE}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_fwdata_dir}
  COMMAND ${_pack_tool} pack --guides ${_guides} --urdf ${_urdf} --sequence 1 --created 0 ${_pack_form} -o ${PVG_PACKED_IMAGE}
  DEPENDS ${_pack_tool} ${_fwdata_tool_target} ${_urdf} ${_guides}
  COMMENT "pvg pack: the guide image for the app test"
  VERBATIM)
add_custom_target(pvg_packed_image DEPENDS ${PVG_PACKED_IMAGE})
set(PVG_FWDATA_TOOL_PATH ${_fwdata_tool})
set(PVG_PACK_TOOL_PATH ${_pack_tool})  # pvg pack/keygen (images/trust)
set(PVG_HOST_TOOLS_TARGET ${_fwdata_tool_target})
set(PVG_TEST_URDF ${_urdf})
