#include "pvg/target_host/can_backend.hpp"

namespace pvg::target_host {

std::string CanBackend::open(const std::string& name, SimBus* sim_bus, bool enable_fd) {
  if (name == "sim" || name.rfind("sim:", 0) == 0) {
    if (sim_bus == nullptr) return "CAN '" + name + "': a simulated port needs a simulated bus";
    SimCanPort& p = sim_bus->attach(name.size() > 4 ? name.substr(4) : std::string("node"));
    p.set_fd_enabled(enable_fd);
    port_ = &p;
    return {};
  }
  SocketCanPort s;
  if (std::string err = s.open(name, enable_fd); !err.empty()) return err;
  port_ = std::move(s);
  return {};
}

bool CanBackend::is_open() const {
  if (const auto* s = std::get_if<SocketCanPort>(&port_)) return s->is_open();
  return std::holds_alternative<SimCanPort*>(port_);
}

hal::SendResult CanBackend::send(const hal::CanFrame& f) noexcept {
  if (auto* p = std::get_if<SimCanPort*>(&port_)) return (*p)->send(f);
  if (auto* s = std::get_if<SocketCanPort>(&port_)) return s->send(f);
  return hal::SendResult::io_error;
}

bool CanBackend::receive(hal::CanFrame& f) noexcept {
  if (auto* p = std::get_if<SimCanPort*>(&port_)) return (*p)->receive(f);
  if (auto* s = std::get_if<SocketCanPort>(&port_)) return s->receive(f);
  return false;
}

hal::ErrorState CanBackend::error_state() noexcept {
  if (auto* p = std::get_if<SimCanPort*>(&port_)) return (*p)->error_state();
  if (auto* s = std::get_if<SocketCanPort>(&port_)) return s->error_state();
  return hal::ErrorState::bus_off;
}

}  // namespace pvg::target_host
