// Each `pvg` subcommand lives in its own cmd_*.cpp and registers itself here.
// A command reports failure by throwing CLI::RuntimeError(exit_code) after printing
// its message to stderr.
#pragma once

#include <CLI/CLI.hpp>

namespace pvg::cli {

void add_demo_command(CLI::App& app);
void add_pack_command(CLI::App& app);
void add_inspect_command(CLI::App& app);
void add_busload_command(CLI::App& app);
void add_dbc_command(CLI::App& app);
void add_train_command(CLI::App& app);
void add_demos_command(CLI::App& app);
void add_app_command(CLI::App& app);
void add_drives_command(CLI::App& app);
void add_upload_command(CLI::App& app);
void add_record_command(CLI::App& app);
void add_slots_command(CLI::App& app);
void add_sim_command(CLI::App& app);
void add_experiment_command(CLI::App& app);
void add_keys_commands(CLI::App& app);  // keygen, provision

}  // namespace pvg::cli
