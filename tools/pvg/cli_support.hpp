// What every `pvg` subcommand shares: the exit codes, failing with a message, checked
// ranges for whole-number options, and the output checks before anything is written.
//
// Exit codes (README "Exit codes"), the same for every subcommand:
//   0  done;
//   1  usage or input error: an unknown subcommand or option, a value outside its range,
//      a file that cannot be read or parsed, an output that is an input, a write that
//      failed (the previous file is kept), `pvg app` ending with a latched fault, any
//      unexpected error (printed; pvg never aborts);
//   2  refused data: the input was read whole, and the check the command applies to it
//      says no (`pvg inspect`: the firmware validator refuses the image; `pvg busload`:
//      the configuration is over the bus-load limit; `pvg provision`: the key area is
//      already provisioned with other keys, or damaged).
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "pvg/can/profile.hpp"
#include "pvg/keys/key_area.hpp"
#include "pvg/host/file_identity.hpp"

namespace pvg::cli {

enum class Exit : int { ok = 0, input_error = 1, refused = 2 };

// Prints "pvg <command>: <message>" on stderr and ends the command with `code`.
[[noreturn]] void fail(std::string_view command, const std::string& message, Exit code = Exit::input_error);

// A whole number in [lo, hi], decimal only (CLI11 alone would read "-5" into an unsigned
// option as 2^64 - 5, "010" as 8 and "4294967297" into 32 bits as 1). As a transform it
// hands CLI11 the canonical decimal; the error gives the range.
CLI::Validator whole_number(std::int64_t lo, std::uint64_t hi);

// First thing a command that writes does: finishes an interrupted earlier write in each
// output's folder (atomic_write.hpp), so a killed run never leaves a mixed set behind.
void recover_output_folders(std::string_view command, const std::vector<std::string>& outputs);

// Before any output is written: recover_output_folders, then refuses an output that is an
// input or another output, naming both.
void check_outputs(std::string_view command, const std::vector<host::NamedFile>& inputs,
                   const std::vector<host::NamedFile>& outputs);

// The version line `pvg --version` prints.
std::string version_text();

// A per-joint file option (`--eds`, `--drive-eds`): each value FILE (every joint) or J=FILE
// (joint J from 1, later values win); the file of each of `joints` joints, "" for none.
// A bad J fails `command`, naming the option and the value.
std::vector<std::string> per_joint_files(std::string_view command, std::string_view option,
                                         const std::vector<std::string>& values, int joints);

// `--profile`: what the cyclic frames carry ("standard" or "pvg-e2e").
inline constexpr const char* kProfileHelp =
    "Cyclic profile: standard (CiA 402 objects, PDOs mapped over SDO) or pvg-e2e (pvg's protected frames)";
inline can::CyclicProfile parse_cyclic_profile(const std::string& s) {
  return s == "pvg-e2e" ? can::CyclicProfile::pvg_e2e : can::CyclicProfile::standard;
}

// main() of a pvg program whose subcommands are registered on `app`: parses, runs the
// command, and maps every outcome to the exit codes above. An unknown subcommand is named;
// no exception leaves it (the last resort prints it, exit 1).
// The host-command MAC key file (pvg keygen --mac): exactly its 32 raw bytes. "" or what
// is wrong with it, naming the file.
std::string read_mac_key(const std::string& path, keys::MacKey& out);

int run_main(CLI::App& app, int argc, char** argv) noexcept;

}  // namespace pvg::cli
