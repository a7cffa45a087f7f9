# `import pvg` tested with pytest against the C++ it is built from (test_pvg.py), and the
# example script run headless (docs/examples/guides.py writes its PNGs).
add_executable(pvg_python_reference reference.cpp)
target_link_libraries(pvg_python_reference PRIVATE pvg::host_model pvg::host_robot pvg::core pvg::warnings)

set(_pvg_python_env "PYTHONPATH=${CMAKE_BINARY_DIR}/python" "PVG_CLI=$<TARGET_FILE:pvg>"
  "PVG_REFERENCE=$<TARGET_FILE:pvg_python_reference>" "MPLBACKEND=Agg" "PYTHONDONTWRITEBYTECODE=1")
add_test(NAME python.pytest
  COMMAND ${PVG_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_pvg.py)
set_tests_properties(python.pytest PROPERTIES ENVIRONMENT "${_pvg_python_env}" LABELS python TIMEOUT 300)
add_test(NAME python.example
  COMMAND ${PVG_PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/docs/examples/guides.py ${CMAKE_CURRENT_BINARY_DIR}/example)
set_tests_properties(python.example PROPERTIES ENVIRONMENT "${_pvg_python_env}" LABELS python TIMEOUT 300)
