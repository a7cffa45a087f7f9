// `pvg upload`: sends a packed image to a running controller app over the bus (the host
// link's update commands as ISO-TP messages, docs/can-protocol.md "Image update"), into
// its inactive slot; the app verifies and validates it and commits it as the trial image
// its next boot runs. A progress bar on stderr; on refusal the app's reason and exit 2.
#include <poll.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>

#include "cli_support.hpp"
#include "commands.hpp"
#include "process.hpp"
#include "pvg/host/image_uploader.hpp"
#include "pvg/host/read_file.hpp"
#include "pvg/image/format.hpp"
#include "pvg/target_host/socketcan.hpp"
#include "pvg/target_host/system.hpp"

namespace pvg::cli {
namespace {

constexpr const char* kCommand = "upload";

struct UploadArgs {
  std::string can;
  std::string image_path;
  std::string bus = "fd";
  double timeout_s = 10;
  bool quiet = false;
  std::string mac_key;
};

void draw_progress(std::size_t done, std::size_t total) {
  constexpr int kWidth = 40;
  const int filled = total == 0 ? kWidth : static_cast<int>(static_cast<double>(done) / static_cast<double>(total) * kWidth);
  std::fprintf(stderr, "\rpvg upload: [%.*s%.*s] %3d %% %zu / %zu bytes", filled,
               "########################################", kWidth - filled, "                                        ",
               total == 0 ? 100 : static_cast<int>(done * 100 / total), done, total);
  std::fflush(stderr);
}

int run(const UploadArgs& a) {
  std::string bytes, error;
  if (!host::read_file(a.image_path, bytes, error, image::max_image_bytes<DefaultLimits>())) {
    cli::fail(kCommand, error);
  }
  target_host::SocketCanPort socket;
  const bool fd = a.bus == "fd";
  if (std::string e = socket.open(a.can, fd); !e.empty()) cli::fail(kCommand, e);
  target_host::SteadyClock clock;
  host::UploadOptions o;
  o.profile = fd ? can::BusProfile::fd : can::BusProfile::classic;
  o.reply_timeout_us = static_cast<std::uint64_t>(a.timeout_s * 1e6);
  if (!a.mac_key.empty()) {
    keys::MacKey key{};
    if (std::string e = read_mac_key(a.mac_key, key); !e.empty()) cli::fail(kCommand, "--mac-key " + e);
    o.mac_key = key;
    timespec ts{};  // the freshness read's E2E sequence: unlikely to repeat the last host's
    ::clock_gettime(CLOCK_REALTIME, &ts);
    o.host_sequence = static_cast<std::uint8_t>(ts.tv_nsec >> 12);
  }
  host::ImageUploader up(socket, o);
  stop_on_signals();
  up.start({reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()});
  std::size_t shown = static_cast<std::size_t>(-1);
  bool aborting = false;
  pollfd pfd{socket.native_handle(), POLLIN, 0};
  while (!up.finished()) {
    if (stop_requested() && !aborting) {
      aborting = true;
      up.request_abort();
    }
    up.poll(clock.now_us());
    if (!a.quiet && up.acknowledged_bytes() != shown) {
      shown = up.acknowledged_bytes();
      draw_progress(shown, up.total_bytes());
    }
    const timespec wait{0, 200'000};  // 200 µs: the uploader's STmin is the app's, ≥ 100 µs
    if (::ppoll(&pfd, 1, &wait, nullptr) < 0 && errno != EINTR) cli::fail(kCommand, std::string("ppoll: ") + std::strerror(errno));
  }
  if (!a.quiet) std::fprintf(stderr, "\n");
  if (!up.ok()) cli::fail(kCommand, a.image_path + ": " + up.error(), Exit::refused);
  image::Header h;
  (void)wire::decode(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), h);
  std::printf("pvg upload: %s: %zu bytes, sequence %u, committed by the app as its trial image: the next boot runs it\n",
              a.image_path.c_str(), bytes.size(), h.sequence);
  return 0;
}

}  // namespace

void add_upload_command(CLI::App& cli) {
  auto* cmd = cli.add_subcommand("upload", "Upload a packed image to a running app over CAN (into its inactive slot)");
  static UploadArgs a;
  cmd->add_option("--can", a.can, "SocketCAN interface (vcan0, can0, ...)")->required();
  cmd->add_option("image", a.image_path, "Flash image (pvg pack)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--bus", a.bus, "Bus profile (as the app's)")->check(CLI::IsMember({"fd", "classic"}))->capture_default_str();
  cmd->add_option("--timeout", a.timeout_s, "Seconds to wait for each of the app's replies")
      ->check(CLI::Range(0.1, 600.0))
      ->capture_default_str();
  cmd->add_flag("--quiet", a.quiet, "No progress bar");
  cmd->add_option("--mac-key", a.mac_key,
                  "The board's host-command MAC key (pvg keygen --mac): authenticate every request")
      ->check(CLI::ExistingFile);
  cmd->callback([] {
    const int rc = run(a);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace pvg::cli
