// `pvg experiment paper`: the experiments of the paper's section VI in simulation
// (host/sim/paper_experiment.hpp): a Markdown report with the numbers, CSV/data files
// and gnuplot plots, all in one folder.
#include <cstdio>
#include <string>

#include "bundled_data.hpp"
#include "cli_support.hpp"
#include "commands.hpp"
#include "pvg/host/paper_experiment.hpp"
#include "pvg/limits.hpp"

namespace pvg::cli {

void add_experiment_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("experiment", "Run the paper's experiments in simulation");
  cmd->require_subcommand(1);
  auto* paper = cmd->add_subcommand("paper", "Section VI (A switching, B escape, C on-the-fly guide, D Fig. 10)");
  static host::PaperOptions o;
  o.urdf_path = cli::bundled_data("robots/panda_like.urdf");
  o.demos_path = cli::bundled_data("demos");
  o.out_dir = "experiment";
  paper->add_option("--guides", o.guides_path, "Trained guide set with the lower- and upper-shelf guides (pvg train)")
      ->required()->check(CLI::ExistingFile);
  paper->add_option("--demos", o.demos_path, "The demonstrations it was trained from (drawn in Fig. 6)")->capture_default_str();
  paper->add_option("--urdf", o.urdf_path, "Robot description")->check(CLI::ExistingFile)->capture_default_str();
  paper->add_option("--params", o.params_path, "Controller parameters JSON the images carry (default: the defaults)")
      ->check(CLI::ExistingFile);
  paper->add_option("-o,--out", o.out_dir, "Folder for report.md, data and plots")->capture_default_str();
  paper->add_option("--episodes", o.episodes, "VI-D: episodes per task and mode")
      ->transform(whole_number(1, 1000))
      ->capture_default_str();
  paper->add_option("--block", o.use_case_block, "VI-C: episodes per block")
      ->transform(whole_number(2, 100))
      ->capture_default_str();
  paper->add_option("--retrain-gaussians", o.retrain_gaussians, "VI-C: Gaussians of the guide trained on the fly")
      ->transform(whole_number(1, config::kMaxGaussians))
      ->capture_default_str();
  paper->add_option("--seed", o.seed, "Seeds every simulated person")
      ->transform(whole_number(0, UINT64_MAX))
      ->capture_default_str();
  paper->add_flag("!--no-plots", o.plots, "Write data and report only");
  paper->callback([] {
    const std::string e = host::run_paper_experiment(o);
    if (!e.empty()) {
      fail("experiment paper", e);
    }
    std::printf("wrote %s/report.md%s\n", o.out_dir.c_str(), o.plots ? " and the plots (fig6..fig10 PNG)" : "");
  });
}

}  // namespace pvg::cli
