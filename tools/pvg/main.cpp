// pvg: train guides, pack flash images, run the firmware core on the host target.
#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"pvg - multiple probabilistic virtual guides: train, pack, simulate"};
  app.require_subcommand(1);
  pvg::cli::add_demo_command(app);
  pvg::cli::add_pack_command(app);
  pvg::cli::add_inspect_command(app);
  pvg::cli::add_busload_command(app);
  pvg::cli::add_dbc_command(app);
  pvg::cli::add_train_command(app);
  pvg::cli::add_demos_command(app);
  pvg::cli::add_app_command(app);
  pvg::cli::add_drives_command(app);
  pvg::cli::add_sim_command(app);
  pvg::cli::add_experiment_command(app);
  CLI11_PARSE(app, argc, argv);
  return 0;
}
