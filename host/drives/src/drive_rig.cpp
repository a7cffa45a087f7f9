#include "pvg/host/drive_rig.hpp"

#include <stdexcept>

namespace pvg::host {

DriveRig::DriveRig(target_host::SimBus& bus, const JointPlant::Chain& chain, const JointPlant::Joints& q0_rad,
                   const DriveRigConfig& config)
    : DriveRig(bus, JointPlant(chain, JointPlant::joints_from_chain(chain, q0_rad), q0_rad), config) {}

DriveRig::DriveRig(target_host::SimBus& bus, JointPlant plant, const DriveRigConfig& config)
    : owned_(std::move(plant)), plant_(&*owned_), config_(config) {
  attach_drives(bus);
}

DriveRig::DriveRig(target_host::SimBus& bus, DrivePlant& plant, const DriveRigConfig& config)
    : plant_(&plant), config_(config) {
  attach_drives(bus);
}

JointPlant& DriveRig::plant() {
  if (!owned_) throw std::logic_error("DriveRig::plant(): this rig drives an external plant");
  return *owned_;
}

void DriveRig::attach_drives(target_host::SimBus& bus) {
  bus_ = &bus;
  const int n = plant_->dof();
  for (int j = 0; j < n; ++j) {
    SimDriveConfig dc;
    dc.node = static_cast<can::NodeId>(j + 1);
    dc.drives_on_bus = n;
    dc.profile = config_.profile;
    dc.counts_per_rev = static_cast<std::size_t>(j) < config_.joint_counts_per_rev.size()
                            ? config_.joint_counts_per_rev[static_cast<std::size_t>(j)]
                            : config_.counts_per_rev;
    dc.boot_delay_us = config_.boot_delay_us;
    dc.cyclic = config_.cyclic;
    dc.objects = config_.objects;
    dc.vendor_id = config_.vendor_id;
    dc.product_code = config_.product_code;
    dc.revision = config_.revision;
    if (static_cast<std::size_t>(j) < config_.rated_torque_mnm.size()) {
      dc.rated_torque_mnm = config_.rated_torque_mnm[static_cast<std::size_t>(j)];
    }
    ports_.push_back(&bus.attach("drive" + std::to_string(j + 1)));
    drives_.push_back(std::make_unique<SimDrive>(dc, *ports_.back(), *plant_, j));
  }
}

void DriveRig::advance_to(std::uint64_t t_ns) {
  const double t_s = static_cast<double>(t_ns) * 1e-9;
  while (plant_time_s_ + config_.plant_step_s <= t_s + 1e-12) {
    plant_->step(config_.plant_step_s);
    plant_time_s_ += config_.plant_step_s;
  }
  // A drive with no frame waiting and no timer due would do nothing: skipped, the same
  // bytes. After a round every drive's port is drained, so while the bus reports no
  // delivery and no bus-off change, the earliest timer decides alone.
  const hal::Micros now_us = t_ns / 1000u;
  if (bus_->port_events() == seen_port_events_) {
    bool due = false;  // read afresh: a test control (drive(j).inject_fault()) makes a drive due at once
    for (const auto& d : drives_) due = due || now_us >= d->next_due_us();
    if (!due) return;
  }
  for (std::size_t j = 0; j < drives_.size(); ++j) {
    const target_host::SimCanPort& port = *ports_[j];
    SimDrive& d = *drives_[j];
    if (!(now_us < d.next_due_us() && port.pending_rx() == 0 && port.bus_off() == d.bus_off_seen())) d.poll(now_us);
  }
  seen_port_events_ = bus_->port_events();
}

}  // namespace pvg::host
