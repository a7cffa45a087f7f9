# pvg_hal: the interfaces a board provides to the app. Plain std only.
add_library(pvg_hal INTERFACE)
add_library(pvg::hal ALIAS pvg_hal)
target_include_directories(pvg_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(pvg_hal INTERFACE cxx_std_20)

# Compile-only conformance checks of the interfaces (static_asserts; no code).
add_library(pvg_hal_conformance OBJECT conformance/conformance.cpp)
target_link_libraries(pvg_hal_conformance PRIVATE pvg::hal pvg::warnings)
