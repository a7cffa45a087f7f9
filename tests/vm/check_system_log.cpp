// Host side of the VM's whole-system test (system.vm.sh): the controller app and the
// simulated drives ran as separate processes on vcan0, a host injected frames with
// cansend, and candump -L recorded the bus. This decodes that log with the project's
// own protocol (host/canlog protocol.hpp: the DBC's table and the core's decoders) and
// checks it.
//
//   check_system_log frames OUT   write the frames to inject, "NAME FRAME" per line in
//                                 cansend syntax (made with the core's encoders)
//   check_system_log check LOG    check the recording (pvg-e2e profile)
//   check_system_log check-standard LOG   the same for the standard profile's run
#include <algorithm>
#include <cstdio>
#include <map>
#include <optional>
#include <set>
#include <cstdlib>
#include <string>
#include <vector>

#include "pvg/app/counters.hpp"
#include "pvg/app/drive_setup.hpp"
#include "pvg/can/emcy.hpp"
#include "pvg/can/host_link.hpp"
#include "pvg/can/nmt.hpp"
#include "pvg/can/sdo.hpp"
#include "pvg/canlog/protocol.hpp"
#include "pvg/host/atomic_write.hpp"

namespace {

using pvg::canlog::Checker;
using pvg::canlog::Classified;
using pvg::canlog::Frame;
using pvg::canlog::Kind;
using pvg::canlog::Record;
namespace can = pvg::can;
namespace app = pvg::app;

constexpr const char* kIface = "vcan0";
constexpr can::BusProfile kProfile = can::BusProfile::fd;
can::CyclicProfile g_cyclic = can::CyclicProfile::pvg_e2e;  // the run being checked
constexpr unsigned kDrives = 7;
constexpr std::size_t kMinTicks = 5000;        // the app runs --ticks 5000 (system.vm.sh)
constexpr std::int64_t kPeriodUs = 1000;       // the image's tick rate: 1 kHz
constexpr std::int64_t kTelemetryUs = 20'000;  // 50 Hz
constexpr std::uint8_t kImageMode = 2;         // hard: the image's default mode
constexpr std::uint8_t kInjectedMode = 1;      // soft

// The SYNC period the log must show. The guest clock counts instructions
// (run-group.sh: -icount), so the app's absolute SYNC schedule does not depend on the
// host's load, and the app keeps it exactly: its overrun counter must read 0 and the
// whole run must last (SYNCs − 1) periods to within kSyncToleranceUs (no drift, no SYNC
// missing). Single gaps as candump stamps them are not that exact: at the group's
// 2 ns per instruction they come out as ≈ 965 µs four times and ≈ 1160 µs the fifth,
// every 5 ms (mean 1000.0 µs), a guest timekeeping artefact between the clock the app
// reads and the one that stamps received frames. Now and then one gap is longer: a
// SYNC 243 µs late was seen once in a CI run (the guest forks cansend while the app
// runs; icount keeps the guest clock but not every interleaving). Each gap must be
// within ± kSyncGapToleranceUs, which holds that and still catches any missed (2 000 µs)
// or doubled (≈ 0 µs) SYNC; the whole run's span keeps the strict kSyncToleranceUs.
constexpr std::int64_t kSyncToleranceUs = 200;     // 20 % of the period
constexpr std::int64_t kSyncGapToleranceUs = 400;  // 40 % of the period

struct Injected {
  const char* name;
  pvg::hal::CanFrame frame;
};

std::vector<Injected> injected_frames() {
  pvg::hal::CanFrame bad_length;  // drive 1's feedback id, classic and 5 bytes: wrong format
  bad_length.id = can::id::tpdo1(1);
  bad_length.length = 5;
  bad_length.data = {0xBA, 0xD0, 0x01, 0x02, 0x03};
  pvg::hal::CanFrame unknown_node = can::encode_heartbeat(9, can::NmtState::operational);  // no drive 9 here
  return {
      {"set-mode-soft", can::encode_host_command(kProfile, {1, can::HostCommandKind::set_mode, kInjectedMode})},
      {"bad-length", bad_length},
      {"unknown-node", unknown_node},
      {"read-counters", can::encode_host_command(kProfile, {2, can::HostCommandKind::read_counter, can::kAllCounters})},
  };
}

Frame injected(const char* name) {
  for (const Injected& i : injected_frames()) {
    if (std::string(i.name) == name) return pvg::canlog::from_hal(i.frame);
  }
  std::fprintf(stderr, "no injected frame %s\n", name);
  std::exit(2);
}

bool is(const Classified& c, const char* kind) { return c.kind && c.kind->name == kind; }

pvg::hal::CanFrame hal_of(const Classified& c) { return *pvg::canlog::to_hal(c.record->frame); }

// The SDO setup of every drive, request by request (pvg/app/drive_setup.hpp): the
// objects, and whether each is a write (download) or a read (upload).
struct SdoStep {
  std::uint16_t index;
  std::uint8_t subindex;
  bool write;
  bool text;  // a string read in segments (0x1008): segment requests follow the initiate
};
// Node n's SDO set-up as the app makes it (app/drive_setup.hpp, the app's default
// values for this profile): the one definition of the sequence.
std::vector<SdoStep> setup_steps(unsigned node) {
  app::DriveSetupValues v;
  v.cyclic = g_cyclic;
  v.layout = {kProfile, false, true};
  app::DriveSetup setup;
  setup.start(static_cast<can::NodeId>(node), v, 20'000);
  std::vector<SdoStep> out;
  for (int k = 0; k < setup.step_count(); ++k) {
    const app::SetupStep& s = setup.step(k);
    out.push_back({s.address.index, s.address.subindex, !s.upload, s.text});
  }
  return out;
}

void startup_rule(Checker& checker) {
  checker.rule("start-up sequence", [](const std::vector<Classified>& log, const Checker::Report& report) {
    std::map<unsigned, std::size_t> power_on, boot_ups, sdo_steps;
    const Record* reset = nullptr;
    const Record* start = nullptr;
    std::size_t last_sdo_line = 0;
    std::map<unsigned, std::vector<SdoStep>> steps_of;
    for (unsigned n = 1; n <= kDrives; ++n) steps_of[n] = setup_steps(n);
    for (const Classified& c : log) {
      if (is(c, "NMT_RESET_COMM")) {
        if (reset) report(c.record->line, "a second NMT reset communication");
        reset = c.record;
      } else if (is(c, "BOOT_UP")) {
        // A drive announces itself once at power-on (maybe before the app is up) and
        // once after the app's reset communication.
        if (!reset) {
          if (++power_on[c.kind->node] > 1) {
            report(c.record->line, "a second boot-up of node " + std::to_string(c.kind->node) + " before NMT reset");
          }
        } else {
          ++boot_ups[c.kind->node];
        }
      } else if (is(c, "SDO_REQUEST")) {
        const unsigned node = c.kind->node;
        if (boot_ups.size() < kDrives) {
          report(c.record->line, "SDO request to node " + std::to_string(node) + " before every drive's boot-up");
        }
        if (start) report(c.record->line, "SDO request after NMT start");
        if ((hal_of(c).data[0] & 0xE0u) == 0x60u) {  // an upload segment request (CiA 301 ccs 3)
          const std::size_t k = sdo_steps[node];
          if (k == 0 || !steps_of[node][k - 1].text) {
            report(c.record->line, "node " + std::to_string(node) + ": a segment request outside a string upload");
          }
          last_sdo_line = c.record->line;
          continue;
        }
        can::SdoMessage m;
        (void)can::decode_sdo(hal_of(c), false, m);
        const std::size_t k = sdo_steps[node]++;
        const std::vector<SdoStep>& steps = steps_of[node];
        if (k >= steps.size()) {
          report(c.record->line, "node " + std::to_string(node) + ": more SDO requests than the setup's " +
                                     std::to_string(steps.size()) + " (a retry?)");
        } else {
          const SdoStep& want = steps[k];
          const bool write = m.kind == can::SdoKind::download_request;
          if (m.address.index != want.index || m.address.subindex != want.subindex || write != want.write) {
            char buf[160];
            std::snprintf(buf, sizeof buf, "node %u request %zu: %s %04X:%02X; the setup's step is %s %04X:%02X", node,
                          k + 1, write ? "write" : "read", m.address.index, m.address.subindex,
                          want.write ? "write" : "read", want.index, want.subindex);
            report(c.record->line, buf);
          }
        }
        last_sdo_line = c.record->line;
      } else if (is(c, "SDO_RESPONSE")) {
        if (hal_of(c).data[0] == can::sdo_cs::kAbort) {
          report(c.record->line, "SDO abort from node " + std::to_string(c.kind->node));
        }
        last_sdo_line = c.record->line;
      } else if (is(c, "NMT_START")) {
        if (start) report(c.record->line, "a second NMT start");
        start = c.record;
        if (c.record->line < last_sdo_line) report(c.record->line, "NMT start before the SDO setup ended");
      } else if (is(c, "SYNC") && !start) {
        report(c.record->line, "SYNC before NMT start");
      }
    }
    for (unsigned n = 1; n <= kDrives; ++n) {
      if (boot_ups[n] != 1) report(0, "node " + std::to_string(n) + " sent " + std::to_string(boot_ups[n]) + " boot-ups after NMT reset; expected 1");
      if (sdo_steps[n] != steps_of[n].size()) {
        report(0, "node " + std::to_string(n) + " got " + std::to_string(sdo_steps[n]) + " SDO requests; the setup has " +
                      std::to_string(steps_of[n].size()));
      }
    }
  });
}

// The host link: the injected mode command is answered, accepted and obeyed.
void mode_rule(Checker& checker) {
  checker.rule("host mode command", [](const std::vector<Classified>& log, const Checker::Report& report) {
    const Frame command = injected("set-mode-soft");
    std::size_t command_at = 0, ack_at = 0, before = 0, after = 0;
    for (std::size_t i = 0; i < log.size(); ++i) {
      const Classified& c = log[i];
      if (command_at == 0 && c.record->frame == command) command_at = i + 1;
      if (is(c, "HOST_ACK") && command_at != 0 && ack_at == 0) {
        can::HostCommand hc;
        can::HostResult r;
        (void)can::decode_host_ack(hal_of(c), kProfile, hc, r);
        if (hc.sequence == 1) {
          ack_at = i + 1;
          if (hc.kind != can::HostCommandKind::set_mode || r != can::HostResult::accepted) {
            report(c.record->line, "the mode command's answer is command " + std::to_string(int(hc.kind)) + ", result " +
                                       std::to_string(int(r)) + "; expected set mode (1), accepted (0)");
          }
        }
      }
      if (!is(c, "HOST_STATUS")) continue;
      can::HostStatus s;
      (void)can::decode_host_status(hal_of(c), kProfile, s);
      if (s.state != app::AppState::running) continue;
      const std::uint8_t want = ack_at == 0 ? kImageMode : kInjectedMode;
      if (ack_at == 0 && command_at == 0) ++before;
      if (ack_at != 0) ++after;
      if (command_at != 0 && ack_at == 0) continue;  // command on the bus, not yet answered: either mode
      if (s.mode != want) {
        report(c.record->line, "status reports mode " + std::to_string(s.mode) + "; expected " + std::to_string(want) +
                                   (ack_at ? " after the accepted mode command" : " (the image's) before it"));
      }
      if (s.fault != app::FaultCause::none || s.flags != can::status_flag::kDrivesEnabled || s.guides != 2 ||
          s.drives_enabled != (1u << kDrives) - 1) {
        report(c.record->line, "running status: flags " + std::to_string(s.flags) + ", fault " +
                                   std::to_string(int(s.fault)) + ", guides " + std::to_string(s.guides) +
                                   ", drives enabled " + std::to_string(s.drives_enabled) +
                                   "; expected flags 1 (all enabled), no fault, 2 guides, drives 127");
      }
    }
    if (command_at == 0) return report(0, "the injected mode command is not on the log");
    if (ack_at == 0) return report(0, "the mode command was never answered");
    if (before < 3) report(0, std::to_string(before) + " running status frames before the mode command; at least 3 expected");
    if (after < 10) report(0, std::to_string(after) + " running status frames after the mode command; at least 10 expected");
  });
}

// Cycles the log shows as missed: a drive's FEEDBACK for a SYNC came after the app's
// COMMAND of that cycle, or not at all. The app sends its COMMAND only once it has
// closed the cycle (every feedback in, or the deadline), and vcan hands a frame to the
// app and to candump in the one order of the bus, so every such cycle is one the app
// counted in feedback_missing, and every such frame one it counted in feedback_late. The
// app may count more: a frame that reached the bus just before the COMMAND but after
// the app's deadline check is on time in the log and late for the app.
struct LogMisses {
  std::uint32_t cycles = 0;       // cycles with some drive's feedback after the COMMAND
  std::uint32_t late_frames = 0;  // FEEDBACK frames after their cycle's COMMAND
  std::size_t first_line = 0;     // the first such cycle's SYNC
};

// Up to (not including) line `until`: the counters are a snapshot taken there.
LogMisses log_misses(const std::vector<Classified>& log, std::size_t until) {
  LogMisses m;
  const Record* sync = nullptr;
  bool commanded = false;
  std::set<unsigned> on_time;  // drives whose FEEDBACK came before the COMMAND
  auto close = [&] {
    if (sync && commanded && on_time.size() < kDrives && m.cycles++ == 0) m.first_line = sync->line;
  };
  for (const Classified& c : log) {
    if (c.record->line >= until) break;
    if (is(c, "SYNC")) {
      close();
      sync = c.record;
      commanded = false;
      on_time.clear();
    } else if (sync && is(c, "COMMAND")) {
      commanded = true;
    } else if (sync && is(c, "FEEDBACK")) {
      if (commanded) {
        ++m.late_frames;
      } else {
        on_time.insert(c.kind->node);
      }
    }
  }
  return m;
}

// The guest has one CPU, shared with a busybox shell that forks while the control loop
// runs (the wait for the app's ready file, cansend); one CI run saw every drive answer
// the first SYNC after the 800 µs deadline (not reproduced; docs/socketcan-vm.md). At most this many cycles of
// a run may miss, each one confirmed by the log (above); the app's handling of them is
// checked by the fault and overrun counters staying 0.
constexpr std::uint32_t kMaxMissedCycles = 5;  // 0.1 % of the run's 5 000 cycles

// The injected bad frames: counted and ignored. The counters come back over the host
// link in answer to the injected read-counters command.
void counter_rule(Checker& checker) {
  checker.rule("counters", [](const std::vector<Classified>& log, const Checker::Report& report) {
    const Frame command = injected("read-counters");
    bool asked = false, answered = false;
    std::size_t asked_line = 0;
    std::map<unsigned, std::uint32_t> values;
    std::size_t last_line = 0;
    for (const Classified& c : log) {
      if (c.record->frame == command && !asked) {
        asked = true;
        asked_line = c.record->line;
      }
      if (asked && is(c, "HOST_ACK")) {
        can::HostCommand hc;
        can::HostResult r;
        (void)can::decode_host_ack(hal_of(c), kProfile, hc, r);
        if (hc.sequence == 2) {
          answered = true;
          if (r != can::HostResult::accepted) report(c.record->line, "read-counters not accepted: " + std::to_string(int(r)));
        }
      }
      if (is(c, "HOST_COUNTER")) {
        if (!asked) report(c.record->line, "a counter frame nobody asked for");
        can::HostCounterValue v;
        (void)can::decode_host_counter(hal_of(c), kProfile, v);
        if (values.count(v.kind)) report(c.record->line, "counter " + std::to_string(v.kind) + " sent twice");
        values[v.kind] = v.value;
        last_line = c.record->line;
      }
    }
    if (!asked) return report(0, "the injected read-counters command is not on the log");
    if (!answered) report(0, "the read-counters command was never answered");
    if (values.size() != static_cast<std::size_t>(app::kCounterCount)) {
      report(last_line, std::to_string(values.size()) + " counters came back; the app has " +
                            std::to_string(app::kCounterCount));
    }
    std::string all;
    for (const auto& [kind, value] : values) {
      all += std::string(" ") + app::to_string(static_cast<app::Counter>(kind)) + "=" + std::to_string(value);
    }
    std::printf("counters read over the host link:%s\n", all.c_str());
    struct Want {
      app::Counter counter;
      std::uint32_t value;
      const char* why;
    };
    const Want wants[] = {
        {app::Counter::wrong_format, 1, "the injected 5-byte classic frame on drive 1's feedback id"},
        {app::Counter::unknown_frame, 1, "the injected heartbeat of node 9"},
        {app::Counter::mode_changes, 1, "the injected mode command"},
        {app::Counter::host_command_rejected, 0, "both host commands were good"},
        {app::Counter::e2e_crc_error, 0, "nothing corrupts frames on vcan"},
        {app::Counter::e2e_repeated, 0, "no frame is sent twice"},
        {app::Counter::e2e_wrong_sequence, 0, "no frame of another cycle"},
        {app::Counter::fault_latched, 0, "the run has no fault"},
        {app::Counter::sdo_timeout, 0, "every SDO request was answered"},
        {app::Counter::sdo_abort, 0, "no drive refused a setup value"},
        {app::Counter::tx_failed, 0, "the socket took every frame"},
        {app::Counter::bus_off, 0, "vcan has no bus-off"},
        {app::Counter::overrun, 0, "the app kept its SYNC schedule"},
    };
    const LogMisses misses = log_misses(log, asked_line);
    const auto value_of = [&](app::Counter k) -> std::uint32_t {
      auto it = values.find(static_cast<unsigned>(k));
      return it == values.end() ? 0 : it->second;
    };
    const std::uint32_t missing = value_of(app::Counter::feedback_missing), late = value_of(app::Counter::feedback_late);
    std::printf("missed cycles: the app counted %u (%u late frames); the log shows %u (%u late frames)%s\n", missing,
                late, misses.cycles, misses.late_frames,
                misses.cycles ? (", the first at line " + std::to_string(misses.first_line)).c_str() : "");
    if (missing < misses.cycles) {
      report(misses.first_line, "feedback_missing = " + std::to_string(missing) + "; the log shows " +
                                    std::to_string(misses.cycles) + " cycles with feedback after the COMMAND");
    }
    if (late < misses.late_frames) {
      report(misses.first_line, "feedback_late = " + std::to_string(late) + "; the log shows " +
                                    std::to_string(misses.late_frames) + " feedback frames after their cycle's COMMAND");
    }
    if (missing > kMaxMissedCycles) {
      report(last_line, "feedback_missing = " + std::to_string(missing) + "; at most " +
                            std::to_string(kMaxMissedCycles) + " expected (every drive answers before the deadline)");
    }
    for (const Want& w : wants) {
      const auto k = static_cast<unsigned>(w.counter);
      if (values.count(k) && values[k] != w.value) {
        report(last_line, std::string(app::to_string(w.counter)) + " = " + std::to_string(values[k]) + "; expected " +
                              std::to_string(w.value) + " (" + w.why + ")");
      }
    }
  });
}

// When the app stops, each drive's own command deadline (0x1400:05 = 10 ms, written
// at setup) fires: EMCY 0x8250 from every drive, 10 ms after the last command (the
// drives look every millisecond). No EMCY before.
void silent_master_rule(Checker& checker) {
  checker.rule("silent master", [](const std::vector<Classified>& log, const Checker::Report& report) {
    const Record* last_command = nullptr;
    for (const Classified& c : log) {
      if (is(c, "COMMAND")) last_command = c.record;
    }
    if (!last_command) return report(0, "no COMMAND at all");
    std::map<unsigned, std::int64_t> delay;
    for (const Classified& c : log) {
      if (!is(c, "EMCY")) continue;
      can::NodeId node = 0;
      can::Emergency e;
      (void)can::decode_emcy(hal_of(c), node, e);
      if (c.record->line < last_command->line) {
        report(c.record->line, "EMCY from node " + std::to_string(node) + " while the app was running");
        continue;
      }
      if (e.error_code != can::emcy_code::kRpdoTimeout) {
        char buf[96];
        std::snprintf(buf, sizeof buf, "EMCY %04X from node %u; expected %04X (command deadline)", e.error_code, node,
                      can::emcy_code::kRpdoTimeout);
        report(c.record->line, buf);
      }
      if (!delay.count(node)) delay[node] = c.record->time_us - last_command->time_us;
    }
    for (unsigned n = 1; n <= kDrives; ++n) {
      if (!delay.count(n)) {
        report(0, "node " + std::to_string(n) + " sent no EMCY after the app stopped");
      } else if (delay[n] < 10'000 || delay[n] > 15'000) {
        report(0, "node " + std::to_string(n) + "'s EMCY came " + std::to_string(delay[n]) +
                      " µs after the last command; expected 10..15 ms (deadline 10 ms, polled every ms)");
      }
    }
  });
}

Checker system_checker() {
  const pvg::canlog::ProtocolOptions protocol{kProfile, kDrives, g_cyclic};
  const pvg::canlog::Classifier decode = pvg::canlog::protocol_classifier(protocol);
  const Frame bad_length = injected("bad-length"), unknown_node = injected("unknown-node");
  Checker c([=](const Frame& f) -> std::optional<Kind> {
    if (f == bad_length || f == unknown_node) return Kind{"INJECTED_BAD", 0};
    return decode(f);
  });
  std::set<unsigned> drives;
  for (unsigned n = 1; n <= kDrives; ++n) drives.insert(n);
  c.all_defined()
      .count("INJECTED_BAD", 2, 2)
      // The first COMMAND may precede the first FEEDBACK: when the first cycle misses its
      // deadline (counted, and checked against the log, in the counters rule).
      .first_in_order({"NMT_RESET_COMM", "SDO_REQUEST", "SDO_RESPONSE", "NMT_START", "SYNC", "FEEDBACK"})
      .first_in_order({"SYNC", "COMMAND", "HOST_STATUS"})
      .count("NMT_RESET_COMM", 1, 1)
      .count("NMT_START", 1, 1)
      // The standard profile sends each drive to pre-operational before its set-up.
      .count("NMT", g_cyclic == can::CyclicProfile::standard ? kDrives : 0,
             g_cyclic == can::CyclicProfile::standard ? kDrives : 0)
      .answered("SDO_REQUEST", "SDO_RESPONSE", 20'000)
      .period("SYNC", {kPeriodUs, kSyncGapToleranceUs, kMinTicks, 0.0})
      .per_cycle("SYNC", "FEEDBACK", drives, 1, kMinTicks)
      .per_cycle("SYNC", "COMMAND", {0}, 1, kMinTicks)
      // Telemetry goes out when its cycle is processed, which moves with the drives'
      // answer and the tick (≈ 100..300 µs after SYNC), on top of the SYNC tolerance.
      .period("HOST_STATUS", {kTelemetryUs, 2 * kSyncToleranceUs, kMinTicks / 20, 0.0});
  c.rule("SYNC schedule", [](const std::vector<Classified>& log, const Checker::Report& report) {
    const Record* first = nullptr;
    const Record* last = nullptr;
    std::int64_t n = 0;
    for (const Classified& k : log) {
      if (!is(k, "SYNC")) continue;
      if (!first) first = k.record;
      last = k.record;
      ++n;
    }
    if (n < 2) return;
    const std::int64_t span = last->time_us - first->time_us, want = (n - 1) * kPeriodUs;
    if (span < want - kSyncToleranceUs || span > want + kSyncToleranceUs) {
      report(last->line, std::to_string(n) + " SYNCs over " + std::to_string(span) + " µs; " + std::to_string(want) +
                             " µs ± " + std::to_string(kSyncToleranceUs) + " expected (drift or a missed SYNC)");
    }
  });
  startup_rule(c);
  pvg::canlog::add_cycle_counter_rules(c, protocol);
  mode_rule(c);
  counter_rule(c);
  silent_master_rule(c);
  return c;
}

void print_stats(const std::vector<Record>& log) {
  const auto decode = pvg::canlog::protocol_classifier({kProfile, kDrives, g_cyclic});
  std::map<std::string, std::size_t> kinds;
  std::vector<std::int64_t> gaps;
  const Record* previous = nullptr;
  for (const Record& r : log) {
    auto k = decode(r.frame);
    ++kinds[k ? k->name : "(other)"];
    if (!k || k->name != "SYNC") continue;
    if (previous) gaps.push_back(r.time_us - previous->time_us);
    previous = &r;
  }
  std::printf("frames by kind:");
  for (const auto& [k, n] : kinds) std::printf(" %s=%zu", k.c_str(), n);
  std::printf("\n");
  if (gaps.empty()) return;
  std::sort(gaps.begin(), gaps.end());
  std::int64_t sum = 0;
  for (auto g : gaps) sum += g;
  std::printf("SYNC period [µs]: min %lld, p1 %lld, median %lld, p99 %lld, max %lld, mean %.2f over %zu gaps (nominal %lld)\n",
              static_cast<long long>(gaps.front()), static_cast<long long>(gaps[gaps.size() / 100]),
              static_cast<long long>(gaps[gaps.size() / 2]), static_cast<long long>(gaps[gaps.size() * 99 / 100]),
              static_cast<long long>(gaps.back()), static_cast<double>(sum) / static_cast<double>(gaps.size()),
              gaps.size(), static_cast<long long>(kPeriodUs));
}

int write_frames(const std::string& path) {
  std::string text;
  for (const Injected& i : injected_frames()) {
    text += std::string(i.name) + " " + pvg::canlog::format_frame(pvg::canlog::from_hal(i.frame)) + "\n";
  }
  if (std::string e = pvg::host::write_file_atomically(path, text); !e.empty()) {
    std::fprintf(stderr, "%s\n", e.c_str());
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc == 3 ? argv[1] : "";
  if (mode == "frames") return write_frames(argv[2]);
  if (mode != "check" && mode != "check-standard") {
    std::fprintf(stderr, "usage: check_system_log frames OUT | check CANDUMP_LOG | check-standard CANDUMP_LOG\n");
    return 2;
  }
  if (mode == "check-standard") g_cyclic = can::CyclicProfile::standard;
  const std::string path = argv[2];
  std::vector<Record> log;
  std::string error;
  if (!pvg::canlog::read_log_file(path, log, error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  int bad = 0;
  for (std::size_t i = 0; i < log.size(); ++i) {
    if (log[i].iface != kIface && bad++ < 10) {
      std::printf("%s:%zu: frame on %s; the recording was of %s\n", path.c_str(), log[i].line, log[i].iface.c_str(), kIface);
    }
    if (i > 0 && log[i].time_us < log[i - 1].time_us && bad++ < 10) {
      std::printf("%s:%zu: timestamp goes back in time\n", path.c_str(), log[i].line);
    }
  }
  print_stats(log);
  const auto findings = system_checker().check(log);
  for (const auto& f : findings) std::printf("%s\n", to_string(f, path).c_str());
  std::printf("%s: %zu frames checked, %zu findings\n", path.c_str(), log.size(),
              findings.size() + static_cast<std::size_t>(bad));
  return findings.empty() && bad == 0 ? 0 : 1;
}
