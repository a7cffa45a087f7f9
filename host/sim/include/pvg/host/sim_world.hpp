// The simulated world of the paper's experiment, as MuJoCo MJCF text: the arm built
// from its URDF (bodies, hinge joints, inertias, collision shapes, a torque motor per
// joint, a site at the tool point), a held object at the tool, and a cupboard with
// shelves in front of the robot. The URDF stays the one description of the arm.
#pragma once

#include <string>

namespace pvg::host {

// A cupboard open towards the robot (−x), its inside from front_x_m to back_x_m.
struct CupboardSpec {
  double front_x_m = 0.50;
  double back_x_m = 0.85;
  double half_width_m = 0.30;      // inside, around centre_y_m
  double centre_y_m = 0.10;
  double board_thickness_m = 0.02;
  // Tops of the boards, from the bottom one up [m]. The objects sit on the first two; the
  // tasks' tool heights (0.30 and 0.62 m, as in the synthetic demonstrations) leave the
  // held object 2 cm above either board as it slides in.
  double board_top_z_m[3] = {0.24, 0.56, 0.90};
};

struct HeldObjectSpec {
  double half_size_m[3] = {0.03, 0.03, 0.04};  // a small box centred on the tool point
  double mass_kg = 0.1;
};

struct WorldSpec {
  std::string urdf_path;
  std::string root_link = "panda_link0";
  std::string tool_link = "panda_tcp";
  double timestep_s = 0.001;
  double joint_armature_kgm2 = 0.1;  // reflected rotor inertia, as on geared drives
  double joint_damping_nms = 0.05;   // viscous friction [Nm s/rad]
  CupboardSpec cupboard;
  HeldObjectSpec object;
};

// Returns MJCF text, or an empty string and fills `error` (naming the URDF element).
std::string build_world_mjcf(const WorldSpec& spec, std::string& error);

// Names the generated model uses.
inline constexpr const char* kToolSite = "tool";
inline constexpr const char* kObjectGeom = "held_object";
inline constexpr const char* kCupboardPrefix = "cupboard_";
inline constexpr const char* kArmGeomPrefix = "arm_";

}  // namespace pvg::host
