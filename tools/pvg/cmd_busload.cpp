// `pvg busload`: the worst-case bus load of a configuration, frame by frame, and the
// verdict the app's configuration check would give (over 70 % is refused).
#include <cstdio>
#include <string>

#include "cli_support.hpp"
#include "commands.hpp"
#include "pvg/can/busload.hpp"

namespace {
// [ns] → [µs] for printing.
double us(std::uint64_t ns) { return static_cast<double>(ns) / 1e3; }
}  // namespace

namespace pvg::cli {

void add_busload_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("busload", "Worst-case CAN bus load of a joint/rate/bit-rate configuration");
  static can::BusLoadConfig cfg;
  static std::string bus = "fd";
  cmd->add_option("--joints", cfg.drives, "Drives on the bus")->transform(whole_number(1, 15));
  cmd->add_option("--rate", cfg.rate_hz, "Control (SYNC) rate [Hz]")->transform(whole_number(1, 100000));
  cmd->add_option("--bus", bus, "Bus profile")->check(CLI::IsMember({"fd", "classic"}));
  static std::string profile = "standard";
  cmd->add_option("--profile", profile, kProfileHelp)->check(CLI::IsMember({"standard", "pvg-e2e"}))->capture_default_str();
  cmd->add_flag("--e2e", cfg.e2e, "standard profile: the drives map the pvg E2E header");
  cmd->add_option("--nominal", cfg.rates.nominal_bps, "Nominal (arbitration) bit rate [bit/s]")
      ->transform(whole_number(10'000, 1'000'000));
  cmd->add_option("--data", cfg.rates.data_bps, "CAN FD data-phase bit rate [bit/s]")
      ->transform(whole_number(10'000, 12'000'000));
  cmd->add_option("--telemetry", cfg.telemetry_hz, "Host-link telemetry rate [Hz]")->transform(whole_number(0, 100000));
  cmd->add_option("--tool-telemetry", cfg.tool_telemetry_hz, "Tool position + velocity frames (teaching) [Hz]; 0: off")
      ->transform(whole_number(0, 100000));
  cmd->add_option("--guides", cfg.guides, "Guides reported in telemetry")->transform(whole_number(0, 255));
  cmd->add_option("--heartbeat", cfg.heartbeat_ms, "Drive heartbeat period [ms]")->transform(whole_number(1, 65535));
  cmd->callback([] {
    cfg.profile = bus == "fd" ? can::BusProfile::fd : can::BusProfile::classic;
    cfg.cyclic = parse_cyclic_profile(profile);
    if (cfg.profile == can::BusProfile::classic) cfg.rates.data_bps = cfg.rates.nominal_bps;
    const can::BusLoad load = can::compute_bus_load(cfg);
    const can::BusLoadCheck verdict = can::check_bus_load(load);
    if (!load.valid) {
      fail("busload", std::string(can::to_string(verdict)) + " (data rate must be at least the nominal rate)", Exit::refused);
    }
    std::printf("%d joints at %u Hz, %s profile, %s CAN, %u bit/s nominal", cfg.drives, cfg.rate_hz,
                can::to_string(cfg.cyclic), can::to_string(cfg.profile),
                cfg.rates.nominal_bps);
    if (cfg.profile == can::BusProfile::fd) std::printf(", %u bit/s data", cfg.rates.data_bps);
    std::printf("; telemetry %u Hz x %d guides, heartbeat %u ms\nworst-case stuffing\n\n", cfg.telemetry_hz, cfg.guides,
                cfg.heartbeat_ms);
    std::printf("%-26s %7s %5s %6s %6s %9s %10s %7s\n", "frame", "format", "bytes", "nom.b", "data.b", "frame[us]",
                "us/s", "load");
    for (int i = 0; i < load.count; ++i) {
      const can::BusLoadItem& it = load.items[static_cast<std::size_t>(i)];
      std::printf("%-26s %7s %5d %6u %6u %9.2f %10.1f %6.2f%%\n", it.name,
                  it.frame.fd ? (it.frame.bit_rate_switch ? "FD+BRS" : "FD") : "classic", it.frame.length,
                  it.bits.nominal, it.bits.data, us(it.duration_ns), us(it.busy_ns_per_s),
                  static_cast<double>(it.busy_ns_per_s) / 1e7);
    }
    std::printf("\nworst-case bus load        %.2f %% (limit %.0f %%)\n", load.load_ppm / 1e4, can::kMaxBusLoadPpm / 1e4);
    std::printf("SYNC to last feedback      %.1f us of a %.1f us period (one blocking frame included)\n",
                us(load.feedback_ns), us(load.period_ns));
    std::printf("whole cycle exchange       %.1f us\n", us(load.cycle_exchange_ns));
    if (verdict != can::BusLoadCheck::ok) {
      std::printf("verdict: refused\n");
      fail("busload", std::string("refused: ") + can::to_string(verdict), Exit::refused);
    }
    std::printf("verdict: ok\n");
  });
}

}  // namespace pvg::cli
