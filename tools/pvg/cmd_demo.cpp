// `pvg demo`: the core on a bundled guide set, driven by a scripted hand.
#include <cstdio>
#include <string>
#include <vector>

#include "bundled_data.hpp"
#include "cli_support.hpp"
#include "commands.hpp"
#include "pvg/host/guide_demo.hpp"

namespace pvg::cli {

void add_demo_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("demo", "Run the core on a guide set with a scripted hand, print a table");
  static host::GuideDemoConfig cfg;
  static std::string scalar = "float";
  cfg.urdf_path = cli::bundled_data("robots/panda_like.urdf");
  cfg.guides_path = cli::bundled_data("guides/two_guides.json");
  cmd->add_option("--urdf", cfg.urdf_path, "Robot description")->check(CLI::ExistingFile);
  cmd->add_option("--guides", cfg.guides_path, "Guide set (JSON)")->check(CLI::ExistingFile);
  cmd->add_option("--scalar", scalar, "Core scalar")->check(CLI::IsMember({"float", "double"}));
  cmd->add_option("--row-period", cfg.row_period_s, "Seconds of simulated time per table row");
  cmd->callback([] {
    cfg.use_float = scalar == "float";
    std::vector<host::GuideDemoRow> rows;
    if (const std::string err = host::run_guide_demo(cfg, rows); !err.empty()) {
      fail("demo", err);
    }
    std::printf("Core (%s) on %s, scripted hand, 1 kHz ticks\n\n", scalar.c_str(), cfg.guides_path.c_str());
    std::printf("%-5s %-16s %6s %6s %6s %6s %6s %8s %8s %8s %7s %8s\n", "mode", "hand", "t[s]", "s1", "s2",
                "w1", "w2", "Fx[N]", "Fy[N]", "Fz[N]", "|F|[N]", "off[mm]");
    std::string last_mode;
    for (const auto& r : rows) {
      if (r.mode != last_mode && !last_mode.empty()) std::printf("\n");
      last_mode = r.mode;
      std::printf("%-5s %-16s %6.2f %6.3f %6.3f %6.3f %6.3f %8.2f %8.2f %8.2f %7.2f %8.1f\n", r.mode.c_str(),
                  r.segment.c_str(), r.time_s, r.phase[0], r.phase[1], r.weight[0], r.weight[1], r.force_n[0],
                  r.force_n[1], r.force_n[2], r.force_norm_n, 1e3 * r.hand_offset_m);
    }
  });
}

}  // namespace pvg::cli
