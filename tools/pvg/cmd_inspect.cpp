// `pvg inspect IMAGE`: header, sections, chain, parameters and guides of a flash image,
// and the firmware validator's verdict. `--keys BOARD` judges it as the board with that key
// area would (pvg provision): unsigned, foreign-signed and badly signed images refused;
// without it a signed image is only checked to be self-consistent (its signature verifies
// under the key it carries) and its key id shown. `--security-counter N`: the board's
// security counter (an image below it is refused as a rollback). Exit status 0 when the image is valid, 2 when
// the validator refuses it, 1 when the file cannot be read (not a regular file, or
// larger than the largest image this build's limits allow: no more is read).
#include <cstdio>
#include <string>

#include "cli_support.hpp"
#include "commands.hpp"
#include "pvg/host/atomic_write.hpp"
#include "pvg/host/image_inspect.hpp"
#include "pvg/host/signing.hpp"
#include "pvg/image/format.hpp"

namespace pvg::cli {

void add_inspect_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("inspect", "Show a flash image and the firmware validator's verdict");
  static std::string path;
  static bool as_json = false;
  static std::string keys_path;
  static std::uint32_t counter = 0;
  cmd->add_option("image", path, "Image file")->required();
  cmd->add_flag("--json", as_json, "Print the report as JSON");
  cmd->add_option("--keys", keys_path, "Judge against this board key area (pvg provision)");
  cmd->add_option("--security-counter", counter, "The board's security counter (anti-rollback floor; default 0)")
      ->transform(whole_number(0, UINT32_MAX));
  cmd->callback([] {
    std::string bytes, error;
    if (!host::read_file(path, bytes, error, image::max_image_bytes<DefaultLimits>())) fail("inspect", error);
    const std::span<const std::uint8_t> data(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    keys::TrustedKeys board_keys;
    if (!keys_path.empty()) {
      if (std::string e = host::read_key_area_file(keys_path, board_keys); !e.empty()) fail("inspect", "--keys " + e);
    }
    const image::ImagePolicy policy{keys_path.empty() ? nullptr : &board_keys, counter};
    const host::ImageReport report = host::inspect_image(data, policy);
    const std::string text = as_json ? host::report_json(report, path) : host::report_text(report, path);
    std::fputs(text.c_str(), stdout);
    if (!report.ok()) {
      fail("inspect", path + ": rejected: " + host::describe_image_error(report.verdict.error, data), Exit::refused);
    }
  });
}

}  // namespace pvg::cli
