// The simulated arm as the controller sees it over the bus: one SimDrive per joint,
// each on its own port of a SimBus, moving a shared plant: its own JointPlant, or a
// DrivePlant the caller owns (the MuJoCo arm of host/sim). advance_to() runs the
// plant in fixed steps up to a bus time and then lets every drive handle its frames
// and timers at that time (a drive with neither is not polled: nothing would change);
// the caller steps the bus and the controller in lockstep.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "pvg/host/joint_plant.hpp"
#include "pvg/host/sim_drive.hpp"
#include "pvg/target_host/sim_bus.hpp"

namespace pvg::host {

struct DriveRigConfig {
  can::BusProfile profile = can::BusProfile::fd;
  std::vector<std::uint32_t> rated_torque_mnm;  // per joint (empty: 87 N m each)
  std::int32_t counts_per_rev = 1 << 20;
  std::vector<std::int32_t> joint_counts_per_rev;  // per joint, replacing counts_per_rev (empty: none)
  double plant_step_s = 1e-4;                   // plant integration step [s]
  hal::Micros boot_delay_us = 2'000;
  can::CyclicProfile cyclic = can::CyclicProfile::pvg_e2e;
  std::shared_ptr<const DriveObjects> objects;  // standard profile: the drives' catalog (null: built-in)
  // Standard profile: every drive's 0x1018 (the bundled FD EDS's by default).
  std::uint32_t vendor_id = SimDriveConfig::kExampleVendorId;
  std::uint32_t product_code = SimDriveConfig::kExampleProductCode;
  std::uint32_t revision = 0x00010000;
};

class DriveRig {
 public:
  DriveRig(target_host::SimBus& bus, const JointPlant::Chain& chain, const JointPlant::Joints& q0_rad,
           const DriveRigConfig& config);
  DriveRig(target_host::SimBus& bus, JointPlant plant, const DriveRigConfig& config);
  // Drives `plant`, which must outlive the rig; plant_step_s must suit it.
  DriveRig(target_host::SimBus& bus, DrivePlant& plant, const DriveRigConfig& config);
  DriveRig(const DriveRig&) = delete;
  DriveRig& operator=(const DriveRig&) = delete;

  void advance_to(std::uint64_t t_ns);

  int drives() const { return static_cast<int>(drives_.size()); }
  SimDrive& drive(int joint) { return *drives_[static_cast<std::size_t>(joint)]; }
  target_host::SimCanPort& port(int joint) { return *ports_[static_cast<std::size_t>(joint)]; }
  // The rig's own JointPlant (throws std::logic_error for a rig on an external plant).
  JointPlant& plant();
  DrivePlant& drive_plant() { return *plant_; }
  double time_s() const { return plant_time_s_; }

 private:
  void attach_drives(target_host::SimBus& bus);

  target_host::SimBus* bus_ = nullptr;
  std::optional<JointPlant> owned_;
  DrivePlant* plant_;
  DriveRigConfig config_;
  std::vector<target_host::SimCanPort*> ports_;
  std::vector<std::unique_ptr<SimDrive>> drives_;
  double plant_time_s_ = 0;
  std::uint64_t seen_port_events_ = ~std::uint64_t{0};  // the bus's, after the last round (advance_to)
};

}  // namespace pvg::host
