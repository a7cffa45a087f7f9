// Worst-case bus load of a configuration, in integers (no floating point on the board):
// every frame the protocol sends, at worst-case stuffing, times how often it is sent.
// The tools and the app's configuration check refuse a load above kMaxBusLoadPpm.
//
// Also the worst-case time from SYNC to the last feedback frame of a cycle: one
// blocking frame (the longest the protocol sends, already on the bus when SYNC is
// queued), SYNC itself and every feedback frame; and the whole cycle's exchange,
// which adds the command frames and a second blocking frame.
#pragma once

#include <array>
#include <cstdint>

#include "pvg/can/bit_timing.hpp"
#include "pvg/can/host_link.hpp"
#include "pvg/can/pdo.hpp"
#include "pvg/can/profile.hpp"
#include "pvg/can/standard_pdo.hpp"

namespace pvg::can {

inline constexpr std::uint32_t kMaxBusLoadPpm = 700'000;  // 70 %

struct BusLoadConfig {
  int drives = 7;
  std::uint32_t rate_hz = 1000;           // SYNC (control) rate
  BusProfile profile = BusProfile::fd;
  BitRates rates{};
  std::uint32_t telemetry_hz = 50;        // status + force + one frame per guide
  int guides = 8;                         // guides reported in telemetry
  std::uint32_t tool_telemetry_hz = 0;    // tool position + velocity (teaching); 0: off
  std::uint32_t heartbeat_ms = 100;       // each drive's heartbeat period
  std::uint32_t acyclic_frames_per_s = 20;  // reserve: EMCY, host commands, acks, counters (8-byte classic)
  CyclicProfile cyclic = CyclicProfile::pvg_e2e;
  bool e2e = false;                       // standard: any drive maps the E2E header (all counted with it)
  bool shared_command = true;             // standard on fd: one RPDO for all drives
};

struct BusLoadItem {
  const char* name = "";
  hal::CanFrame frame{};             // its format and length (payload zero)
  FrameBits bits{};
  std::uint64_t duration_ns = 0;
  std::uint32_t per_cycle = 0;       // frames per SYNC cycle (0: not cyclic)
  std::uint64_t busy_ns_per_s = 0;   // bus time it takes per second
};

struct BusLoad {
  std::array<BusLoadItem, 10> items{};
  int count = 0;
  std::uint64_t busy_ns_per_s = 0;     // total
  std::uint32_t load_ppm = 0;          // busy fraction [ppm]
  std::uint64_t period_ns = 0;
  std::uint64_t blocking_ns = 0;       // longest frame
  std::uint64_t feedback_ns = 0;       // SYNC queued → last feedback frame done, worst case
  std::uint64_t cycle_exchange_ns = 0; // SYNC + feedback + commands + 2 blocking frames
  bool valid = false;                  // false: drives or rates out of range
};

enum class BusLoadCheck : std::uint8_t {
  ok = 0,
  bad_configuration,   // drives not 1..15, a rate zero, FD profile with data rate < nominal
  over_limit,          // load above 70 %
  cycle_too_long,      // the cycle's exchange does not fit one SYNC period
};

constexpr const char* to_string(BusLoadCheck c) noexcept {
  switch (c) {
    case BusLoadCheck::ok: return "ok";
    case BusLoadCheck::bad_configuration: return "bad bus configuration";
    case BusLoadCheck::over_limit: return "worst-case bus load above 70 %";
    case BusLoadCheck::cycle_too_long: return "one cycle's frames do not fit the SYNC period";
  }
  return "?";
}

constexpr BusLoad compute_bus_load(const BusLoadConfig& c) noexcept {
  BusLoad out;
  if (c.drives < 1 || c.drives > kMaxDrives || c.rate_hz == 0 || c.rates.nominal_bps == 0 ||
      c.rates.data_bps == 0 || c.heartbeat_ms == 0 || c.guides < 0 ||
      (c.profile == BusProfile::fd && c.rates.data_bps < c.rates.nominal_bps)) {
    return out;
  }
  const auto drives = static_cast<std::uint32_t>(c.drives);
  const auto add = [&](const char* name, const hal::CanFrame& f, std::uint32_t per_cycle, std::uint64_t per_s_num,
                       std::uint64_t per_s_den) {
    BusLoadItem it;
    it.name = name;
    it.frame = f;
    it.bits = worst_case_frame_bits(f);
    it.duration_ns = duration_ns(it.bits, c.rates);
    it.per_cycle = per_cycle;
    it.busy_ns_per_s = it.duration_ns * per_s_num / per_s_den;
    out.items[static_cast<std::size_t>(out.count++)] = it;
    out.busy_ns_per_s += it.busy_ns_per_s;
    if (it.duration_ns > out.blocking_ns) out.blocking_ns = it.duration_ns;
  };
  const BusProfile p = c.profile;
  add("SYNC", classic_frame(id::kSync, 1), 1, c.rate_hz, 1);
  if (c.cyclic == CyclicProfile::standard) {
    const NodeId n = 1;
    if (p == BusProfile::fd && c.shared_command) {
      add("command (all drives)", pvg_frame(p, id::kCommandFd, shared_command_payload_bytes(c.drives, c.e2e)), 1,
          c.rate_hz, 1);
    } else {
      add("command", pvg_frame(p, id::rpdo1(n), standard_payload_bytes(standard_rpdo(n), c.e2e)), drives,
          std::uint64_t{c.rate_hz} * drives, 1);
    }
    for (int k = 0; k < standard_tpdo_count(p); ++k) {
      const StandardPdo t = standard_tpdo(n, p, k);
      add(k == 0 ? (p == BusProfile::fd ? "feedback" : "feedback status+position") : "feedback velocity+torque",
          pvg_frame(p, t.cob_id, standard_payload_bytes(t, c.e2e)), drives, std::uint64_t{c.rate_hz} * drives, 1);
    }
  } else if (p == BusProfile::fd) {
    add("command (all drives)", pvg_frame(p, id::kCommandFd, fd_command_payload_bytes(c.drives)), 1, c.rate_hz, 1);
    add("feedback", pvg_frame(p, id::tpdo1(1), kFdFeedbackBytes), drives, std::uint64_t{c.rate_hz} * drives, 1);
  } else {
    add("command", pvg_frame(p, id::rpdo1(1), kClassicCommandBytes), drives, std::uint64_t{c.rate_hz} * drives, 1);
    add("feedback status+position", pvg_frame(p, id::tpdo1(1), kClassicFeedback1Bytes), drives,
        std::uint64_t{c.rate_hz} * drives, 1);
    add("feedback velocity", pvg_frame(p, id::tpdo2(1), kClassicFeedback2Bytes), drives,
        std::uint64_t{c.rate_hz} * drives, 1);
  }
  add("telemetry status+force", pvg_frame(p, id::kHostStatus, kHostStatusBytes), 0, std::uint64_t{c.telemetry_hz} * 2, 1);
  add("telemetry guides", pvg_frame(p, id::kHostGuide, kHostGuideBytes), 0,
      std::uint64_t{c.telemetry_hz} * static_cast<std::uint32_t>(c.guides), 1);
  if (c.tool_telemetry_hz != 0) {
    add("telemetry tool pos+vel", pvg_frame(p, id::kHostToolPosition, kHostToolPositionBytes), 0,
        std::uint64_t{c.tool_telemetry_hz} * 2, 1);
  }
  add("heartbeats", classic_frame(id::heartbeat(1), 1), 0, std::uint64_t{drives} * 1000u, c.heartbeat_ms);
  add("acyclic reserve", classic_frame(id::emcy(1), 8), 0, c.acyclic_frames_per_s, 1);

  out.load_ppm = static_cast<std::uint32_t>(out.busy_ns_per_s / 1000u);
  out.period_ns = 1'000'000'000ull / c.rate_hz;
  std::uint64_t feedback = 0, command = 0;
  for (int i = 0; i < out.count; ++i) {
    const BusLoadItem& it = out.items[static_cast<std::size_t>(i)];
    if (it.per_cycle == 0 || it.frame.id == id::kSync) continue;
    const std::uint64_t t = it.duration_ns * it.per_cycle;
    if (it.frame.id == id::kCommandFd || it.frame.id == id::rpdo1(1)) command += t; else feedback += t;
  }
  const std::uint64_t sync = out.items[0].duration_ns;
  out.feedback_ns = out.blocking_ns + sync + feedback;
  out.cycle_exchange_ns = out.feedback_ns + command + out.blocking_ns;
  out.valid = true;
  return out;
}

constexpr BusLoadCheck check_bus_load(const BusLoad& b) noexcept {
  if (!b.valid) return BusLoadCheck::bad_configuration;
  if (b.load_ppm > kMaxBusLoadPpm) return BusLoadCheck::over_limit;
  if (b.cycle_exchange_ns > b.period_ns) return BusLoadCheck::cycle_too_long;
  return BusLoadCheck::ok;
}

}  // namespace pvg::can
