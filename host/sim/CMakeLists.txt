find_package(mujoco REQUIRED)
find_package(urdfdom REQUIRED)
# The MuJoCo world and arm, the plant the simulated drives move, the simulated person and
# the lockstep episode runner (app + bus + drives + arm + person).
add_library(pvg_host_sim STATIC src/sim_world.cpp src/mujoco_arm.cpp src/mujoco_plant.cpp src/person.cpp src/polyline_distance.cpp
  src/sim_arm.cpp src/episode_monitor.cpp src/host_link_client.cpp src/socketcan_session.cpp src/sim_session.cpp src/lockstep_session.cpp src/sim_scenario.cpp src/paper_experiment.cpp src/paper_plots.cpp)
add_library(pvg::host_sim ALIAS pvg_host_sim)
target_include_directories(pvg_host_sim PUBLIC include)
target_compile_options(pvg_host_sim PRIVATE $<$<CONFIG:Debug>:-O1>)
target_link_libraries(pvg_host_sim PUBLIC pvg::core pvg::host_drives pvg::host_eds pvg::host_app_rig
  PRIVATE mujoco::mujoco urdfdom::urdfdom_model pvg::host_robot pvg::host_demo pvg::host_canlog_protocol pvg::target_host pvg::host_image
  pvg::host_model pvg::host_train pvg::host_common pvg::warnings)
