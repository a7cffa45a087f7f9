# Simulated CiA 402 drives, the joint-space plant they move, and host views of the protocol (DBC).
add_library(pvg_host_drives STATIC src/joint_plant.cpp src/sim_drive.cpp src/drive_objects.cpp src/drive_rig.cpp src/dbc.cpp
  src/socket_drives.cpp src/object_dictionary.cpp src/sdo_server.cpp src/image_uploader.cpp)
add_library(pvg::host_drives ALIAS pvg_host_drives)
target_include_directories(pvg_host_drives PUBLIC include)
target_link_libraries(pvg_host_drives PUBLIC pvg::core pvg::hal pvg::target_host PRIVATE pvg::warnings)
# Eigen at -O0 is very slow; the closed-loop tests run the plant for many steps under ASan.
target_compile_options(pvg_host_drives PRIVATE $<$<CONFIG:Debug>:-O1>)

# The app in lockstep with the drives (app_rig.hpp), on a robot loaded from its URDF:
# apart from pvg_host_drives, whose statically linked users (the VM's pvg) have no URDF.
add_library(pvg_host_app_rig STATIC src/app_rig.cpp)
add_library(pvg::host_app_rig ALIAS pvg_host_app_rig)
target_link_libraries(pvg_host_app_rig PUBLIC pvg::host_drives pvg::host_robot PRIVATE pvg::warnings)
target_compile_options(pvg_host_app_rig PRIVATE $<$<CONFIG:Debug>:-O1>)
