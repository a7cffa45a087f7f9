// The `pvg` program the VM runs: the multi-process subcommands of tools/pvg (the same
// sources, cmd_app.cpp and cmd_drives.cpp), linked -static. The full CLI also needs
// urdfdom, which Debian ships only as a shared library.
#include "cli_support.hpp"
#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"pvg (SocketCAN subset for the test VM): app, drives"};
  app.require_subcommand(1);
  pvg::cli::add_app_command(app);
  pvg::cli::add_drives_command(app);
  pvg::cli::add_upload_command(app);
  return pvg::cli::run_main(app, argc, argv);  // pvg's exit codes (cli_support.hpp)
}
