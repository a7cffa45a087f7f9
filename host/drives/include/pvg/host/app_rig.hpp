// The firmware's controller app in lockstep on the host target: the app on a port of a
// simulated CAN bus, the joints' simulated CiA 402 drives on the same bus (DriveRig, on
// their own joint-space plant or on one the caller owns, such as the MuJoCo arm), a
// host-link port, the bus's clock and a watchdog that counts expiries — all stepped by
// simulated time only, so the same inputs give the same bytes. The app tests, the
// lockstep simulation (`pvg sim`) and the Cortex-M test data (`pvg-fwdata app`) run the
// app through this one rig.
//
// One step: the bus to the new time, the `before_drives` hook (e.g. the hand pushing
// the plant), the drives and their plant, one poll of the app (frames through the app's
// port recorded when asked), the host port drained, the watchdog checked, and the
// `on_cycle` hook when the app processed a cycle.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "pvg/app/controller_app.hpp"
#include "pvg/host/drive_rig.hpp"
#include "pvg/host/urdf_chain.hpp"
#include "pvg/target_host/sim_bus.hpp"
#include "pvg/target_host/system.hpp"

namespace pvg::host {

// The app's configuration for a robot: one drive per joint, the joints' torque limits
// from the URDF efforts (torque_limits.hpp), the given bus.
template <typename S>
typename app::ControllerApp<S>::Config app_config(const UrdfChain& robot, can::BusProfile profile, can::BitRates rates,
                                                  can::CyclicProfile cyclic = can::CyclicProfile::pvg_e2e);

// The app's port on the bus; it can record the frames that pass through it.
class AppPort final : public hal::Can {
 public:
  explicit AppPort(target_host::SimCanPort& port) noexcept : port_(&port) {}
  hal::SendResult send(const hal::CanFrame& f) noexcept override;
  bool receive(hal::CanFrame& f) noexcept override;
  hal::ErrorState error_state() noexcept override { return port_->error_state(); }
  hal::CanErrorCounters error_counters() noexcept override { return port_->error_counters(); }

  void record(bool on) { recording_ = on; }
  std::vector<hal::CanFrame> received, sent;  // while recording (sent: what the port took)

 private:
  target_host::SimCanPort* port_;
  bool recording_ = false;
};

template <typename S>
class AppRig {
 public:
  using App = app::ControllerApp<S>;
  using Engine = typename App::Engine;

  struct Options {
    can::BusProfile profile = can::BusProfile::fd;
    can::BitRates rates{1'000'000, 5'000'000};
    std::uint64_t step_ns = 10'000;  // lockstep granularity [ns]
    DriveRigConfig drives{};         // its profile is set from `profile`, its cyclic profile from the app's
    bool keep_host_frames = false;   // collect what the app sends to the host in host_rx()
  };

  // The drives on their own joint-space plant of `robot`, at `q0_rad`.
  AppRig(const UrdfChain& robot, const VecN<double, config::kMaxDof>& q0_rad, app::ModelSource<Engine>& model,
         const typename App::Config& config, const Options& options);
  // The drives on `plant`, which must outlive the rig.
  AppRig(DrivePlant& plant, app::ModelSource<Engine>& model, const typename App::Config& config,
         const Options& options);
  AppRig(const AppRig&) = delete;
  AppRig& operator=(const AppRig&) = delete;

  void step();
  void run_us(std::uint64_t us);
  // Steps until pred() holds or the timeout passes; whether it held.
  bool run_until(const std::function<bool()>& pred, std::uint64_t timeout_us);
  bool run_to_running(std::uint64_t timeout_us = 500'000);
  void run_cycles(std::uint32_t n);
  // A host command on the host port, with the next sequence number (from 1).
  hal::SendResult send_host(can::HostCommandKind kind, std::uint8_t argument);

  void before_drives(std::function<void()> f) { before_drives_ = std::move(f); }
  void on_cycle(std::function<void(const typename App::CycleReport&)> f) { on_cycle_ = std::move(f); }
  void pause_app(bool paused) { app_paused_ = paused; }

  App& app() { return app_; }
  DriveRig& drives() { return *drives_; }
  target_host::SimBus& bus() { return bus_; }
  target_host::SimCanPort& app_port() { return app_port_; }
  AppPort& app_tap() { return tap_; }
  target_host::SimCanPort& host_port() { return host_port_; }
  target_host::SimWatchdog& watchdog() { return watchdog_; }
  target_host::MemoryLog& log() { return log_; }
  std::vector<hal::CanFrame>& host_rx() { return host_rx_; }
  std::uint64_t now_ns() const { return now_ns_; }
  hal::Micros now_us() const { return now_ns_ / 1000; }

 private:
  AppRig(const Options& options, app::ModelSource<Engine>& model, const typename App::Config& config,
         const std::function<std::unique_ptr<DriveRig>(target_host::SimBus&, const DriveRigConfig&)>& make_drives);

  Options options_;
  target_host::SimBus bus_;
  target_host::SimCanPort& app_port_;
  AppPort tap_;
  std::unique_ptr<DriveRig> drives_;
  target_host::SimCanPort& host_port_;
  target_host::SimClock clock_;
  target_host::SimWatchdog watchdog_;
  target_host::MemoryLog log_;
  App app_;
  std::uint64_t now_ns_ = 0;
  std::uint32_t seen_cycle_ = 0;
  std::vector<hal::CanFrame> host_rx_;
  std::uint8_t host_sequence_ = 1;
  bool app_paused_ = false;
  std::function<void()> before_drives_;
  std::function<void(const typename App::CycleReport&)> on_cycle_;
};

}  // namespace pvg::host
