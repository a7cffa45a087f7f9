// pvg: train guides, pack flash images, run the firmware core on the host target.
// Exit codes: cli_support.hpp (0 ok, 1 usage or input error, 2 refused data).
#include "cli_support.hpp"
#include "commands.hpp"

int main(int argc, char** argv) {
  // The last resort is in run_main: no exception ever aborts pvg (exit 134); exit 1.
  try {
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
    pvg::cli::add_upload_command(app);
    pvg::cli::add_record_command(app);
    pvg::cli::add_slots_command(app);
    pvg::cli::add_sim_command(app);
    pvg::cli::add_experiment_command(app);
    pvg::cli::add_keys_commands(app);
    return pvg::cli::run_main(app, argc, argv);
  } catch (...) {  // registering the commands allocates: out of memory before run_main
    return static_cast<int>(pvg::cli::Exit::input_error);
  }
}
