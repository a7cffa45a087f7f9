// The two ways the protocol runs on a bus. The cyclic frames differ; everything else
// (NMT, SYNC, SDO, heartbeat, EMCY, host-link payloads) is the same.
//   fd:      every SYNC period one command frame for all drives (FD, BRS) and one
//            12-byte feedback frame per drive (FD, BRS); host-link frames FD with BRS.
//   classic: one 6-byte command frame per drive, and two feedback frames per drive
//            (statusword + position, velocity), all classic; fits 7 joints only at a
//            lower control rate (see `pvg busload`).
// CANopen services (NMT, SYNC, SDO, heartbeat, EMCY) are classic frames on both.
#pragma once

#include <cstdint>

#include "pvg/hal/can.hpp"

namespace pvg::can {

enum class BusProfile : std::uint8_t { classic = 0, fd = 1 };

constexpr const char* to_string(BusProfile p) noexcept {
  return p == BusProfile::fd ? "fd" : "classic";
}

// A frame with the format the profile uses for pvg's own frames (PDOs, host link).
constexpr hal::CanFrame pvg_frame(BusProfile p, std::uint32_t can_id, std::uint8_t payload_bytes) noexcept {
  hal::CanFrame f;
  f.id = can_id;
  f.fd = p == BusProfile::fd;
  f.bit_rate_switch = f.fd;
  f.length = f.fd ? hal::fd_length_for(payload_bytes) : payload_bytes;
  return f;
}

// A classic frame (CANopen services).
constexpr hal::CanFrame classic_frame(std::uint32_t can_id, std::uint8_t length) noexcept {
  hal::CanFrame f;
  f.id = can_id;
  f.length = length;
  return f;
}

// True when the frame has the format the profile gives pvg frames of `payload_bytes`.
constexpr bool has_pvg_format(const hal::CanFrame& f, BusProfile p, std::uint8_t payload_bytes) noexcept {
  if (f.extended) return false;
  if (p == BusProfile::fd) return f.fd && f.length == hal::fd_length_for(payload_bytes);
  return !f.fd && f.length == payload_bytes;
}

constexpr bool has_classic_format(const hal::CanFrame& f, std::uint8_t length) noexcept {
  return !f.extended && !f.fd && f.length == length;
}

}  // namespace pvg::can
