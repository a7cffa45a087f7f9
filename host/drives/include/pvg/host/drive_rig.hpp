// The simulated arm as the controller sees it over the bus: one SimDrive per joint,
// each on its own port of a SimBus, moving a shared JointPlant. advance_to() runs the
// plant in fixed steps up to a bus time and then lets every drive handle its frames
// and timers at that time; the caller steps the bus and the controller in lockstep.
#pragma once

#include <memory>
#include <vector>

#include "pvg/host/joint_plant.hpp"
#include "pvg/host/sim_drive.hpp"
#include "pvg/target_host/sim_bus.hpp"

namespace pvg::host {

struct DriveRigConfig {
  can::BusProfile profile = can::BusProfile::fd;
  std::vector<std::uint32_t> rated_torque_mnm;  // per joint (empty: 87 N m each)
  std::int32_t counts_per_rev = 1 << 20;
  double plant_step_s = 1e-4;                   // plant integration step [s]
  hal::Micros boot_delay_us = 2'000;
};

class DriveRig {
 public:
  DriveRig(target_host::SimBus& bus, const JointPlant::Chain& chain, const JointPlant::Joints& q0_rad,
           const DriveRigConfig& config);
  DriveRig(target_host::SimBus& bus, JointPlant plant, const DriveRigConfig& config);

  void advance_to(std::uint64_t t_ns);

  int drives() const { return static_cast<int>(drives_.size()); }
  SimDrive& drive(int joint) { return *drives_[static_cast<std::size_t>(joint)]; }
  target_host::SimCanPort& port(int joint) { return *ports_[static_cast<std::size_t>(joint)]; }
  JointPlant& plant() { return plant_; }
  double time_s() const { return plant_time_s_; }

 private:
  JointPlant plant_;
  DriveRigConfig config_;
  std::vector<target_host::SimCanPort*> ports_;
  std::vector<std::unique_ptr<SimDrive>> drives_;
  double plant_time_s_ = 0;
};

}  // namespace pvg::host
