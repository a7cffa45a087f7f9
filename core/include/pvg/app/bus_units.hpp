// The unit conversions at the bus edge, in the app's scalar S: torque in N m ↔ drive
// commands in ‰ of the drive's rated torque (0x6076 [mN m]), the command limits, the
// values written into the drives at start, and the host link's fixed-point units. The
// arithmetic is scalar_io.hpp's: plain casts in float and double (no double on a
// float-only FPU), 64-bit integers in fixed point (no floating point on the M3).
#pragma once

#include <cstdint>

#include "pvg/app/config.hpp"
#include "pvg/app/drive_setup.hpp"
#include "pvg/app/scalar_io.hpp"
#include "pvg/app/torque_output.hpp"
#include "pvg/math/scalar.hpp"

namespace pvg::app {

// The torque a command in ‰ means [N m].
template <typename S>
S permille_to_torque(std::int32_t permille, std::uint32_t rated_mnm) noexcept {
  if constexpr (kIsFixed<S>) {
    return ratio<S>(std::int64_t{permille} * rated_mnm, 1'000'000);
  } else {
    return from_int<S>(permille) * from_int<S>(rated_mnm) * math::cst<S>(1e-6);
  }
}

// The command for a torque, rounded and saturated to ±32767; false (and `permille`
// untouched) when the torque is not finite: a non-finite command is never sent.
template <typename S>
bool torque_to_permille(S torque_nm, std::uint32_t rated_mnm, std::int32_t& permille) noexcept {
  if constexpr (kIsFixed<S>) {
    permille = round_scaled(torque_nm, 1'000'000, rated_mnm, -32767, 32767);  // a fixed-point value is always finite
    return true;
  } else {
    const S p = torque_nm * math::cst<S>(1e6) / from_int<S>(rated_mnm);
    if (!math::is_finite(p)) return false;
    permille = round_clamped(p, -32767, 32767);
    return true;
  }
}

// A joint's limits in ‰: its torque limit rounded to nearest, the torque-step limit
// rounded down (a step in ‰ never exceeds the rate limit in N m).
template <typename S>
PermilleLimits command_limits(S torque_limit_nm, S step_cap_nm, std::uint32_t rated_mnm) noexcept {
  PermilleLimits l;
  l.limit = static_cast<std::int16_t>(round_scaled(torque_limit_nm, 1'000'000, rated_mnm, 0, 32767));
  if constexpr (kIsFixed<S>) {
    l.step = static_cast<std::int16_t>(floor_scaled(step_cap_nm, 1'000'000, rated_mnm, 1, 32767));
  } else {
    const S step = step_cap_nm * math::cst<S>(1e6) / from_int<S>(rated_mnm);
    l.step = static_cast<std::int16_t>(round_clamped(step - math::cst<S>(0.5), 1, 32767));
  }
  return l;
}

// What the SDO set-up writes into joint j's drive.
template <typename S, int MaxDof>
DriveSetupValues setup_values(const AppConfig<S, MaxDof>& c, int j) noexcept {
  DriveSetupValues v;
  v.reaction = c.lost_comm_reaction;
  v.heartbeat_ms = c.drive_heartbeat_ms;
  v.command_timeout_ms = c.drive_command_timeout_ms;
  const JointDrive<S>& d = c.joints[static_cast<std::size_t>(j)];
  v.cyclic = c.cyclic;
  v.layout = {c.profile, d.e2e, c.shared_command && c.profile == can::BusProfile::fd};
  v.check_identity = d.check_identity;
  v.vendor_id = d.vendor_id;
  v.product_code = d.product_code;
  v.si_units = d.units == EncoderUnits::si;
  v.encoder_increments = static_cast<std::uint32_t>(d.counts_per_rev > 0 ? d.counts_per_rev : 0);
  v.gear_num = static_cast<std::uint32_t>(d.gear_num > 0 ? d.gear_num : 1);
  v.gear_den = static_cast<std::uint32_t>(d.gear_den > 0 ? d.gear_den : 1);
  v.torque_limit_mnm = static_cast<std::uint32_t>(
      round_scaled(c.joints[static_cast<std::size_t>(j)].torque_limit_nm, 1000, 1, 1, 2'000'000'000));
  return v;
}

// Host-link units: force [0.01 N], phase and weight [1e-4].
template <typename S>
std::int16_t to_centi_newton(S force_n) noexcept {
  return static_cast<std::int16_t>(round_scaled(force_n, 100, 1, -32767, 32767));
}
template <typename S>
std::uint16_t to_ten_thousandths(S fraction) noexcept {
  return static_cast<std::uint16_t>(round_scaled(fraction, 10'000, 1, 0, 65535));
}
// Tool telemetry units: position [0.1 mm], velocity [1 mm/s] (saturated).
template <typename S>
std::int16_t to_tenth_millimetre(S position_m) noexcept {
  return static_cast<std::int16_t>(round_scaled(position_m, 10'000, 1, -32767, 32767));
}
template <typename S>
std::int16_t to_millimetre_per_s(S velocity_mps) noexcept {
  return static_cast<std::int16_t>(round_scaled(velocity_mps, 1'000, 1, -32767, 32767));
}

}  // namespace pvg::app
