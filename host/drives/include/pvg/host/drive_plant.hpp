// What a simulated drive needs from the mechanics it moves: per joint a torque in,
// a holding brake, and the measured position and velocity out, plus a time step.
// JointPlant (a light joint-space model) and the MuJoCo arm of host/sim both are one,
// so the same SimDrive/DriveRig drive either.
#pragma once

namespace pvg::host {

class DrivePlant {
 public:
  virtual ~DrivePlant() = default;
  virtual int dof() const = 0;
  virtual void set_torque(int joint, double torque_nm) = 0;
  virtual void set_brake(int joint, bool engaged) = 0;
  virtual bool brake(int joint) const = 0;
  virtual double position_rad(int joint) const = 0;
  virtual double velocity_radps(int joint) const = 0;
  // Advances the mechanics by dt_s (a plant may require a fixed step: see its docs).
  virtual void step(double dt_s) = 0;
};

}  // namespace pvg::host
