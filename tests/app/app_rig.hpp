// Test support: the controller app on the host target, against seven simulated drives
// on a simulated bus, with a host-link port, stepped in lockstep by simulated time
// (host::AppRig), on the bundled robot and guides.
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "bundled.hpp"
#include "pvg/app/controller_app.hpp"
#include "pvg/host/app_rig.hpp"
#include "pvg/host/torque_limits.hpp"
#include "pvg/host/guide_set.hpp"
#include "pvg/host/urdf_chain.hpp"
#include "pvg/target_host/sim_bus.hpp"
#include "pvg/target_host/system.hpp"

namespace pvg::test {

// The bundled robot and guides (tests/support, loaded once per program).
struct TestInputs {
  const host::UrdfChain& robot;
  const std::vector<host::CoreGmr>& guides;
};

inline TestInputs test_inputs() { return {bundled_robot(), bundled_guides()}; }

// A model source that configures the engine straight from the loaded inputs (what the
// image loader does on a board from a packed image).
template <typename S>
class DirectModel final : public app::ModelSource<GuideEngine<S>> {
 public:
  DirectModel(const TestInputs& in, const ControllerParams<double>& params) : in_(in), params_(params) {}
  app::BootResult load(GuideEngine<S>& engine) noexcept override {
    if (fail_) return {false, 99, "test: no valid image"};
    if (Status s = engine.configure(convert_params<S>(params_), convert_chain<S>(in_.robot.chain)); s != Status::ok) {
      return {false, static_cast<std::uint16_t>(s), to_string(s)};
    }
    engine.clear_guides();
    for (const auto& g : in_.guides) {
      if (Status s = engine.add_guide(convert_model<S>(g)); s != Status::ok) {
        return {false, static_cast<std::uint16_t>(s), to_string(s)};
      }
    }
    app::BootResult ok{true, 0, ""};
    if (with_limits_) {  // the URDF's <limit> values, as an image carries them
      for (std::size_t j = 0; j < in_.robot.joints.size() && j < ok.joint_limits.joints.size(); ++j) {
        const host::JointLimits& l = in_.robot.joints[j];
        ok.joint_limits.joints[j] = {static_cast<float>(l.lower_rad), static_cast<float>(l.upper_rad),
                                     static_cast<float>(l.velocity_radps), static_cast<float>(l.effort_nm)};
      }
      ok.joint_limits.dof = in_.robot.chain.dof;
      for (const auto& [j, limit] : limit_overrides_) ok.joint_limits.joints[static_cast<std::size_t>(j)] = limit;
    }
    return ok;
  }
  void set_fail(bool f) { fail_ = f; }
  void set_joint_limits(bool on) { with_limits_ = on; }
  void set_joint_limit(int joint, const JointLimit& limit) { limit_overrides_.emplace_back(joint, limit); }

 private:
  TestInputs in_;
  ControllerParams<double> params_;
  bool fail_ = false;
  bool with_limits_ = true;
  std::vector<std::pair<int, JointLimit>> limit_overrides_;
};

struct RigOptions {
  can::BusProfile profile = can::BusProfile::fd;
  can::BitRates rates{1'000'000, 5'000'000};
  std::uint32_t tick_rate_hz = 1000;
  std::uint64_t step_ns = 10'000;
  double plant_step_s = 2.5e-4;
  ControllerParams<double> params{};
  std::shared_ptr<const host::DriveObjects> drive_objects;  // standard profile: the drives' catalog
  std::uint32_t drive_product_code = host::SimDriveConfig::kExampleProductCode;  // their 0x1018:02
};

template <typename S>
struct DirectModelHolder {
  DirectModel<S> model_;
};

// The host's lockstep app rig (host/drives app_rig.hpp) on the bundled arm at the ready
// pose, its model given directly, every frame the app sends to the host kept.
template <typename S>
class AppRig : private DirectModelHolder<S>, public host::AppRig<S> {
 public:
  using App = app::ControllerApp<S>;

  explicit AppRig(const RigOptions& o = {}, const std::function<void(typename App::Config&)>& tweak = {})
      : DirectModelHolder<S>{DirectModel<S>(test_inputs(), params_for(o))},
        host::AppRig<S>(test_inputs().robot, ready_pose(), this->model_, make_config(o, tweak), rig_options(o)) {}

  DirectModel<S>& model() { return this->model_; }
  void send_host(can::HostCommandKind kind, std::uint8_t arg) {
    ASSERT_EQ(host::AppRig<S>::send_host(kind, arg), hal::SendResult::ok);
  }

 private:
  static typename host::AppRig<S>::Options rig_options(const RigOptions& o) {
    typename host::AppRig<S>::Options r;
    r.profile = o.profile;
    r.rates = o.rates;
    r.step_ns = o.step_ns;
    r.drives.plant_step_s = o.plant_step_s;
    r.drives.rated_torque_mnm = host::rated_torques_mnm(test_inputs().robot);
    r.keep_host_frames = true;
    r.drives.objects = o.drive_objects;
    r.drives.product_code = o.drive_product_code;
    return r;
  }
  static ControllerParams<double> params_for(const RigOptions& o) {
    ControllerParams<double> p = o.params;
    p.tick_rate_hz = o.tick_rate_hz;
    return p;
  }
  static typename App::Config make_config(const RigOptions& o, const std::function<void(typename App::Config&)>& tweak) {
    typename App::Config c = host::app_config<S>(test_inputs().robot, o.profile, o.rates);
    if (tweak) tweak(c);
    return c;
  }
};

}  // namespace pvg::test
