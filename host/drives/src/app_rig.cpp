#include "pvg/host/app_rig.hpp"

#include "pvg/fixed/engine.hpp"
#include "pvg/host/torque_limits.hpp"

namespace pvg::host {

template <typename S>
typename app::ControllerApp<S>::Config app_config(const UrdfChain& robot, can::BusProfile profile, can::BitRates rates,
                                                  can::CyclicProfile cyclic) {
  typename app::ControllerApp<S>::Config c;
  c.drives = robot.chain.dof;
  c.profile = profile;
  c.cyclic = cyclic;
  c.rates = rates;
  const std::vector<double> limits = torque_limits_nm(robot);
  for (std::size_t j = 0; j < limits.size() && j < c.joints.size(); ++j) c.joints[j].torque_limit_nm = math::cst<S>(limits[j]);
  return c;
}

hal::SendResult AppPort::send(const hal::CanFrame& f) noexcept {
  const hal::SendResult r = port_->send(f);
  if (recording_ && r == hal::SendResult::ok) sent.push_back(f);
  return r;
}

bool AppPort::receive(hal::CanFrame& f) noexcept {
  if (!port_->receive(f)) return false;
  if (recording_) received.push_back(f);
  return true;
}

namespace {
DriveRigConfig with_profile(DriveRigConfig c, can::BusProfile p, can::CyclicProfile cyclic) {
  c.profile = p;
  c.cyclic = cyclic;
  return c;
}
}  // namespace

template <typename S>
AppRig<S>::AppRig(const Options& o, app::ModelSource<Engine>& model, const typename App::Config& config,
                  const std::function<std::unique_ptr<DriveRig>(target_host::SimBus&, const DriveRigConfig&)>& make_drives)
    : options_(o),
      bus_(target_host::SimBusConfig{o.rates}),
      app_port_(bus_.attach("app")),
      tap_(app_port_),
      drives_(make_drives(bus_, with_profile(o.drives, o.profile, config.cyclic))),
      host_port_(bus_.attach("host")),
      clock_(bus_),
      watchdog_(clock_),
      app_(app::AppHal{tap_, clock_, watchdog_, log_}, config, model) {}

template <typename S>
AppRig<S>::AppRig(const UrdfChain& robot, const VecN<double, config::kMaxDof>& q0_rad, app::ModelSource<Engine>& model,
                  const typename App::Config& config, const Options& o)
    : AppRig(o, model, config, [&](target_host::SimBus& bus, const DriveRigConfig& c) {
        return std::make_unique<DriveRig>(bus, robot.chain, q0_rad, c);
      }) {}

template <typename S>
AppRig<S>::AppRig(DrivePlant& plant, app::ModelSource<Engine>& model, const typename App::Config& config,
                  const Options& o)
    : AppRig(o, model, config, [&](target_host::SimBus& bus, const DriveRigConfig& c) {
        return std::make_unique<DriveRig>(bus, plant, c);
      }) {}

template <typename S>
void AppRig<S>::step() {
  now_ns_ += options_.step_ns;
  bus_.advance_to(now_ns_);
  if (before_drives_) before_drives_();
  drives_->advance_to(now_ns_);
  tap_.received.clear();
  tap_.sent.clear();
  if (!app_paused_) app_.poll();
  hal::CanFrame f;
  while (host_port_.pending_rx() != 0 && host_port_.receive(f)) {
    if (options_.keep_host_frames) host_rx_.push_back(f);
  }
  watchdog_.check();
  if (app_.last_cycle().index != seen_cycle_) {
    seen_cycle_ = app_.last_cycle().index;
    if (on_cycle_) on_cycle_(app_.last_cycle());
  }
}

template <typename S>
void AppRig<S>::run_us(std::uint64_t us) {
  const std::uint64_t end = now_ns_ + us * 1000;
  while (now_ns_ < end) step();
}

template <typename S>
bool AppRig<S>::run_until(const std::function<bool()>& pred, std::uint64_t timeout_us) {
  const std::uint64_t end = now_ns_ + timeout_us * 1000;
  while (now_ns_ < end) {
    if (pred()) return true;
    step();
  }
  return pred();
}

template <typename S>
bool AppRig<S>::run_to_running(std::uint64_t timeout_us) {
  return run_until([&] { return app_.state() == app::AppState::running; }, timeout_us);
}

template <typename S>
void AppRig<S>::run_cycles(std::uint32_t n) {
  const std::uint32_t target = app_.last_cycle().index + n;
  while (app_.last_cycle().index < target) step();
}

template <typename S>
hal::SendResult AppRig<S>::send_host(can::HostCommandKind kind, std::uint8_t argument) {
  return host_port_.send(can::encode_host_command(options_.profile, {host_sequence_++, kind, argument}));
}

template class AppRig<float>;
template class AppRig<double>;
template class AppRig<fixed::Scalar>;
template app::ControllerApp<float>::Config app_config<float>(const UrdfChain&, can::BusProfile, can::BitRates,
                                                              can::CyclicProfile);
template app::ControllerApp<double>::Config app_config<double>(const UrdfChain&, can::BusProfile, can::BitRates,
                                                                can::CyclicProfile);
template app::ControllerApp<fixed::Scalar>::Config app_config<fixed::Scalar>(const UrdfChain&, can::BusProfile,
                                                                             can::BitRates, can::CyclicProfile);

}  // namespace pvg::host
