// The app's side of the board's CAN controller. Every frame the app's parts send goes
// through here, so that nothing is sent while the controller is bus-off and every frame
// the port refuses is counted (tx_failed); and the controller's fault-confinement state
// is read once per poll, counting each entry into error-passive and bus-off, and, where
// the backend reads them (hal::CanErrorCounters), the frames it lost and the peaks of
// its error counters.
#pragma once

#include <cstdint>

#include "pvg/app/counters.hpp"
#include "pvg/hal/can.hpp"

namespace pvg::app {

class BusPort {
 public:
  BusPort(hal::Can& can, Counters& counters) noexcept : can_(&can), counters_(&counters) {}

  // Whether the frame was queued (the update session sends a refused frame again).
  bool send(const hal::CanFrame& f) noexcept {
    if (bus_off_) return false;
    if (can_->send(f) == hal::SendResult::ok) return true;
    counters_->count(Counter::tx_failed);
    return false;
  }
  bool receive(hal::CanFrame& f) noexcept { return can_->receive(f); }

  enum class Change : std::uint8_t { none, entered_bus_off, left_bus_off };
  // Reads the controller's state; says when bus-off began or ended since the last call.
  // Once per poll: inline.
  Change watch() noexcept {
    const hal::ErrorState es = can_->error_state();
    Change change = Change::none;
    if ((es == hal::ErrorState::bus_off) != bus_off_) {
      bus_off_ = !bus_off_;
      if (bus_off_) counters_->count(Counter::bus_off);
      change = bus_off_ ? Change::entered_bus_off : Change::left_bus_off;
    }
    const bool passive = es == hal::ErrorState::error_passive;
    if (passive && !error_passive_) counters_->count(Counter::error_passive);
    error_passive_ = passive;
    errors_ = can_->error_counters();
    counters_->add(Counter::rx_lost, errors_.rx_lost - rx_lost_seen_);  // wraps with the port's count
    rx_lost_seen_ = errors_.rx_lost;
    if (errors_.known) {
      counters_->raise_to(Counter::tec_peak, errors_.transmit_errors);
      counters_->raise_to(Counter::rec_peak, errors_.receive_errors);
    }
    return change;
  }
  // The controller's counters as last read (known false: the backend does not read them).
  const hal::CanErrorCounters& error_counters() const noexcept { return errors_; }
  bool bus_off() const noexcept { return bus_off_; }
  bool error_passive() const noexcept { return error_passive_; }

 private:
  hal::Can* can_;
  Counters* counters_;
  bool bus_off_ = false;
  bool error_passive_ = false;
  hal::CanErrorCounters errors_{};
  std::uint32_t rx_lost_seen_ = 0;
};

}  // namespace pvg::app
