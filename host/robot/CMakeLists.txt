find_package(urdfdom REQUIRED)
add_library(pvg_host_robot STATIC src/urdf_chain.cpp src/torque_limits.cpp)
add_library(pvg::host_robot ALIAS pvg_host_robot)
target_include_directories(pvg_host_robot PUBLIC include)

target_link_libraries(pvg_host_robot PUBLIC pvg::core PRIVATE urdfdom::urdfdom_model pvg::warnings)
