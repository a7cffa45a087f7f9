#include "pvg/app/bus_port.hpp"

namespace pvg::app {

void BusPort::send(const hal::CanFrame& f) noexcept {
  if (bus_off_) return;
  if (can_->send(f) != hal::SendResult::ok) counters_->count(Counter::tx_failed);
}

BusPort::Change BusPort::watch() noexcept {
  const hal::ErrorState es = can_->error_state();
  Change change = Change::none;
  if (es == hal::ErrorState::bus_off && !bus_off_) {
    bus_off_ = true;
    counters_->count(Counter::bus_off);
    change = Change::entered_bus_off;
  } else if (es != hal::ErrorState::bus_off && bus_off_) {
    bus_off_ = false;
    change = Change::left_bus_off;
  }
  const bool passive = es == hal::ErrorState::error_passive;
  if (passive && !error_passive_) counters_->count(Counter::error_passive);
  error_passive_ = passive;
  return change;
}

}  // namespace pvg::app
