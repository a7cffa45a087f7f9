// `pvg dbc`: the DBC description of every frame of the protocol, generated from the
// protocol table in core (docs/pvg.dbc is this for the FD profile and 7 drives).
#include <cstdio>
#include <string>

#include "cli_support.hpp"
#include "commands.hpp"
#include "pvg/host/atomic_write.hpp"
#include "pvg/host/dbc.hpp"

namespace pvg::cli {

void add_dbc_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("dbc", "Write the DBC file describing every CAN frame of the protocol");
  static int drives = 7;
  static std::string bus = "fd";
  static std::string out;
  static bool markdown = false;
  static std::string profile = "pvg-e2e";
  static bool authenticated = false;
  cmd->add_option("--joints", drives, "Drives on the bus")->transform(whole_number(1, 15));
  cmd->add_flag("--markdown", markdown, "The frame table of docs/can-protocol.md instead (both profiles)");
  cmd->add_option("--bus", bus, "Bus profile")->check(CLI::IsMember({"fd", "classic"}));
  cmd->add_option("--profile", profile, std::string(kProfileHelp) + "; standard: its default drive set-up, no E2E header")
      ->check(CLI::IsMember({"standard", "pvg-e2e"}))
      ->capture_default_str();
  cmd->add_flag("--authenticated", authenticated,
                "For a board with a MAC key: the authenticated host command and the freshness answer "
                "(with --markdown: their table in docs/can-protocol.md)");
  cmd->add_option("-o,--output", out, "Output file (default: standard output)");
  cmd->callback([] {
    const can::CyclicProfile cyclic = parse_cyclic_profile(profile);
    const std::string text =
        markdown ? (authenticated ? host::make_secured_frame_table() : host::make_frame_table(drives, cyclic))
                 : host::make_dbc(bus == "fd" ? can::BusProfile::fd : can::BusProfile::classic, drives, cyclic,
                                  authenticated);
    if (out.empty()) {
      std::fwrite(text.data(), 1, text.size(), stdout);
      return;
    }
    check_outputs("dbc", {}, {{"-o", out}});
    if (const std::string err = host::write_file_atomically(out, text); !err.empty()) fail("dbc", err);
  });
}

}  // namespace pvg::cli
