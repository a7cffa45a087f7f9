# `import pvg`: the Python module (docs/python.md). A pybind11 extension `pvg._core` over
# the host libraries and the core, and the package `pvg` around it. Built into
# ${CMAKE_BINARY_DIR}/python/pvg, so `PYTHONPATH=build/host-release/python` imports it;
# `cmake --install` puts it where Debian's /usr/bin/python3 finds it.
#
# Debian's python3, not whatever `python3` comes first on PATH (HOST-DEPS-NOTES: two
# Pythons): the module is built for the interpreter that has numpy.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)
set(PVG_PYTHON_EXECUTABLE "${Python_EXECUTABLE}" CACHE INTERNAL "the interpreter the module is built for (tests/python)")

pybind11_add_module(pvg_python MODULE NO_EXTRAS  # no LTO: a plain link, seconds not minutes
  src/module.cpp
  src/guides.cpp
  src/image.cpp
  src/engine.cpp
  src/logs.cpp
)
set_target_properties(pvg_python PROPERTIES OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/pvg)
target_link_libraries(pvg_python PRIVATE pvg::host_train pvg::host_image pvg::host_model pvg::host_robot
  pvg::host_canlog_protocol pvg::host_common pvg::core pvg::warnings)
target_compile_definitions(pvg_python PRIVATE PVG_VERSION="${PROJECT_VERSION}")
# The source tree's path only where it is used: in every compile line it made each clone miss ccache.
set_source_files_properties(src/module.cpp src/image.cpp PROPERTIES COMPILE_DEFINITIONS
  PVG_DATA_DIR="${PROJECT_SOURCE_DIR}/host/data")

# A shared object takes position-independent code from every static library it links.
function(pvg_python_pic target)
  get_target_property(_type ${target} TYPE)
  if(_type STREQUAL "STATIC_LIBRARY" OR _type STREQUAL "OBJECT_LIBRARY")
    set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  endif()
  get_target_property(_libs ${target} LINK_LIBRARIES)
  if(_libs)
    foreach(_lib IN LISTS _libs)
      if(TARGET ${_lib})
        get_target_property(_real ${_lib} ALIASED_TARGET)
        if(NOT _real)
          set(_real ${_lib})
        endif()
        get_target_property(_imported ${_real} IMPORTED)
        get_property(_seen GLOBAL PROPERTY PVG_PYTHON_PIC_SEEN)
        if(NOT _imported AND NOT _real IN_LIST _seen)
          set_property(GLOBAL APPEND PROPERTY PVG_PYTHON_PIC_SEEN ${_real})
          pvg_python_pic(${_real})
        endif()
      endif()
    endforeach()
  endif()
endfunction()
pvg_python_pic(pvg_python)

# The package around the extension.
configure_file(pvg/__init__.py ${CMAKE_BINARY_DIR}/python/pvg/__init__.py COPYONLY)

# Install where Debian's python3 looks: <prefix>/lib/python3.X/dist-packages is on its
# path for both /usr/local (the default prefix) and /usr.
set(PVG_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages" CACHE STRING
  "Where cmake --install puts the pvg Python package (relative to the prefix)")
install(TARGETS pvg_python LIBRARY DESTINATION ${PVG_PYTHON_INSTALL_DIR}/pvg)
install(FILES pvg/__init__.py DESTINATION ${PVG_PYTHON_INSTALL_DIR}/pvg)
