#include "cli_support.hpp"

#include <charconv>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <system_error>

#include "pvg/host/atomic_write.hpp"
#include "pvg/host/read_file.hpp"
#include "pvg/image/format.hpp"

namespace pvg::cli {

void fail(std::string_view command, const std::string& message, Exit code) {
  std::fprintf(stderr, "pvg %.*s: %s\n", static_cast<int>(command.size()), command.data(), message.c_str());
  throw CLI::RuntimeError(static_cast<int>(code));
}

CLI::Validator whole_number(std::int64_t lo, std::uint64_t hi) {
  const std::string range = std::to_string(lo) + ".." + std::to_string(hi);
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        const char* first = text.data();
        const char* last = first + text.size();
        const bool negative = first != last && *first == '-';
        const auto bad = [&] { return "'" + text + "' is not a whole number in " + range; };
        if (first == last || (first + 1 == last && negative)) return bad();
        for (const char* p = first + (negative ? 1 : 0); p != last; ++p) {
          if (*p < '0' || *p > '9') return bad();
        }
        if (negative) {
          std::int64_t v = 0;
          const auto [ptr, ec] = std::from_chars(first, last, v);
          if (ec != std::errc() || ptr != last || v < lo) return text + " is outside " + range;
          text = std::to_string(v);
          return {};
        }
        std::uint64_t v = 0;
        const auto [ptr, ec] = std::from_chars(first, last, v);
        if (ec != std::errc() || ptr != last || v > hi || (lo > 0 && v < static_cast<std::uint64_t>(lo))) {
          return text + " is outside " + range;
        }
        text = std::to_string(v);
        return {};
      },
      "[" + range + "]");
}

void recover_output_folders(std::string_view command, const std::vector<std::string>& outputs) {
  for (const std::string& out : outputs) {
    const std::filesystem::path parent = std::filesystem::path(out).parent_path();
    if (std::string e = host::recover_interrupted_writes(parent.empty() ? "." : parent.string()); !e.empty()) {
      fail(command, e);
    }
  }
}

void check_outputs(std::string_view command, const std::vector<host::NamedFile>& inputs,
                   const std::vector<host::NamedFile>& outputs) {
  std::vector<std::string> paths;
  for (const host::NamedFile& out : outputs) paths.push_back(out.path);
  recover_output_folders(command, paths);
  if (std::string e = host::check_outputs_distinct(inputs, outputs); !e.empty()) fail(command, e);
}

namespace {

// "pvg nosuch": CLI11 alone would only say that a subcommand is required.
int unknown_subcommand(const CLI::App& app, const std::string& name) {
  std::string known;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    known += (known.empty() ? "" : ", ") + sub->get_name();
  }
  std::fprintf(stderr, "pvg: unknown subcommand '%s'; the subcommands are %s (pvg --help)\n", name.c_str(),
               known.c_str());
  return static_cast<int>(Exit::input_error);
}

int parse_and_run(CLI::App& app, int argc, char** argv) {
  app.set_version_flag("--version", version_text());
  if (argc > 1 && argv[1][0] != '-') {
    try {
      (void)app.get_subcommand(argv[1]);
    } catch (const CLI::OptionNotFound&) {
      return unknown_subcommand(app, argv[1]);
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);  // --help, --version
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();  // a command failed; it printed why
  } catch (const CLI::ParseError& e) {
    (void)app.exit(e);  // prints the problem
    return static_cast<int>(Exit::input_error);
  }
  return static_cast<int>(Exit::ok);
}

}  // namespace

int run_main(CLI::App& app, int argc, char** argv) noexcept {
  try {
    return parse_and_run(app, argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pvg: unexpected error: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "pvg: unexpected error of unknown type\n");
  }
  return static_cast<int>(Exit::input_error);
}

std::string version_text() {
  return "pvg " PVG_VERSION ", flash image format versions " + std::to_string(image::kFormatVersion) + " (unsigned) and " +
         std::to_string(image::kSignedFormatVersion) + " (signed)";
}

std::vector<std::string> per_joint_files(std::string_view command, std::string_view option,
                                         const std::vector<std::string>& values, int joints) {
  std::vector<std::string> out(static_cast<std::size_t>(joints));
  for (const std::string& v : values) {
    const auto eq = v.find('=');
    if (eq == std::string::npos) {
      for (auto& f : out) f = v;
      continue;
    }
    int joint = 0;
    try {
      std::size_t used = 0;
      joint = std::stoi(v.substr(0, eq), &used);
      if (used != eq) joint = 0;
    } catch (const std::exception&) {
      joint = 0;
    }
    if (joint < 1 || joint > joints) {
      fail(command, std::string(option) + " '" + v + "': expected FILE or J=FILE with J in 1.." + std::to_string(joints));
    }
    out[static_cast<std::size_t>(joint - 1)] = v.substr(eq + 1);
  }
  return out;
}

std::string read_mac_key(const std::string& path, keys::MacKey& out) {
  std::string bytes, error;
  if (!host::read_file(path, bytes, error, keys::kMacKeyBytes + 1)) return error;
  if (bytes.size() != keys::kMacKeyBytes) {
    return path + ": " + std::to_string(bytes.size()) + " bytes; the MAC key is exactly " +
           std::to_string(keys::kMacKeyBytes) + " (pvg keygen --mac, or head -c 32 /dev/urandom)";
  }
  std::copy(bytes.begin(), bytes.end(), out.begin());
  return "";
}

}  // namespace pvg::cli
