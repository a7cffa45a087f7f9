// `pvg record`: demonstrations from the controller's tool telemetry (docs/teaching.md),
// live from a SocketCAN interface or from a candump -L log, written as the CSV files
// `pvg train` reads. A demonstration is a motion between two rests of the hand; with
// `--start escape` (the default) only a motion during which the app reported an escape.
#include <poll.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <string>

#include "cli_support.hpp"
#include "commands.hpp"
#include "process.hpp"
#include "pvg/canlog/parse.hpp"
#include "pvg/canlog/protocol.hpp"
#include "pvg/host/atomic_write.hpp"
#include "pvg/host/train/csv_reader.hpp"
#include "pvg/host/train/record_feed.hpp"
#include "pvg/target_host/socketcan.hpp"
#include "pvg/target_host/system.hpp"

namespace pvg::cli {
namespace {

constexpr const char* kCommand = "record";

struct RecordArgs {
  std::string can, candump, out_dir = ".", bus = "fd", start = "escape";
  host::train::RecorderOptions recorder;
  double timeout_s = 120;
};

// <dir>/<name>_NN.csv with the first NN from `next` that names no file yet: a recording
// never replaces an earlier one.
std::string free_path(const std::string& dir, const std::string& name, int& next) {
  for (;; ++next) {
    char stem[16];
    std::snprintf(stem, sizeof stem, "_%02d.csv", next);
    const std::string p = (std::filesystem::path(dir) / (name + stem)).string();
    if (!std::filesystem::exists(p)) return p;
  }
}

void from_candump(const RecordArgs& a, host::train::DemoRecorder& recorder, host::train::RecordFeed& feed) {
  std::vector<canlog::Record> records;
  std::string error;
  if (!canlog::read_log_file(a.candump, records, error)) fail(kCommand, error);
  for (const canlog::Record& r : records) {
    const std::optional<hal::CanFrame> f = canlog::to_hal(r.frame);
    if (f) feed.feed(recorder, *f, static_cast<double>(r.time_us) * 1e-6);
    if (recorder.done()) break;
  }
}

void from_socket(const RecordArgs& a, host::train::DemoRecorder& recorder, host::train::RecordFeed& feed) {
  target_host::SocketCanPort socket;
  if (std::string e = socket.open(a.can, a.bus == "fd"); !e.empty()) fail(kCommand, e);
  const can_filter filters[] = {target_host::exact_standard_id(can::id::kHostToolPosition),
                                target_host::exact_standard_id(can::id::kHostEvent)};
  if (std::string e = socket.set_receive_filters(filters); !e.empty()) fail(kCommand, e);
  target_host::SteadyClock clock;
  stop_on_signals();
  const std::uint64_t start_us = clock.now_us();
  std::uint64_t last_tool_us = start_us;
  pollfd pfd{socket.native_handle(), POLLIN, 0};
  std::fprintf(stderr, "pvg record: listening on %s for the tool telemetry%s\n", a.can.c_str(),
               a.recorder.start == host::train::RecorderOptions::Start::escape ? " and an escape" : "");
  while (!recorder.done() && !stop_requested()) {
    hal::CanFrame f;
    while (socket.receive(f)) {
      const std::uint64_t now = clock.now_us();
      const std::uint64_t before = feed.tool_frames;
      feed.feed(recorder, f, static_cast<double>(now - start_us) * 1e-6);
      if (feed.tool_frames != before) last_tool_us = now;
    }
    if (static_cast<double>(clock.now_us() - last_tool_us) > a.timeout_s * 1e6) {
      fail(kCommand, a.can + ": no tool telemetry for " + std::to_string(a.timeout_s) +
                         " s (is the app running with tool telemetry on? pvg app --tool-telemetry)");
    }
    const timespec wait{0, 20'000'000};
    if (::ppoll(&pfd, 1, &wait, nullptr) < 0 && errno != EINTR) fail(kCommand, std::string("ppoll: ") + std::strerror(errno));
  }
}

int run(RecordArgs a) {
  a.recorder.start = a.start == "motion" ? host::train::RecorderOptions::Start::motion
                                         : host::train::RecorderOptions::Start::escape;
  if (!std::filesystem::is_directory(a.out_dir)) fail(kCommand, a.out_dir + ": not a folder");
  recover_output_folders(kCommand, {(std::filesystem::path(a.out_dir) / "x").string()});
  host::train::DemoRecorder recorder(a.recorder);
  host::train::RecordFeed feed;
  feed.profile = a.bus == "fd" ? can::BusProfile::fd : can::BusProfile::classic;
  if (!a.candump.empty()) {
    from_candump(a, recorder, feed);
  } else {
    from_socket(a, recorder, feed);
  }
  recorder.finish();
  const std::string source = a.candump.empty() ? a.can : a.candump;
  std::printf("pvg record: %s: %llu tool frames, %d escape events, %llu bad frames\n", source.c_str(),
              static_cast<unsigned long long>(feed.tool_frames), recorder.escapes(),
              static_cast<unsigned long long>(feed.bad_frames));
  for (const std::string& n : recorder.notes()) std::printf("  %s\n", n.c_str());
  int next = 1;
  for (const host::train::Demonstration& d : recorder.demonstrations()) {
    const std::string path = free_path(a.out_dir, a.recorder.name, next);
    if (std::string e = host::write_file_atomically(path, host::train::demo_to_csv(d)); !e.empty()) fail(kCommand, e);
    std::printf("  %s: %zu samples, %.2f s (t = %.2f .. %.2f s)\n", path.c_str(), d.time_s.size(),
                d.time_s.back() - d.time_s.front(), d.time_s.front(), d.time_s.back());
  }
  if (feed.tool_frames == 0) {
    fail(kCommand, source + ": no tool telemetry frames (0x693); the app sends them with tool telemetry on");
  }
  const int wanted = a.recorder.count;
  const int got = static_cast<int>(recorder.demonstrations().size());
  if (got == 0 || (wanted > 0 && got < wanted)) {
    fail(kCommand, source + ": " + std::to_string(got) + " of " + std::to_string(wanted) + " demonstrations recorded",
         Exit::refused);
  }
  return 0;
}

}  // namespace

void add_record_command(CLI::App& cli) {
  auto* cmd = cli.add_subcommand("record", "Record demonstrations from the app's tool telemetry (CAN or a candump log)");
  static RecordArgs a;
  auto* can = cmd->add_option("--can", a.can, "SocketCAN interface the app's telemetry is on (vcan0, can0, ...)");
  auto* log = cmd->add_option("--candump", a.candump, "A candump -L log instead (e.g. pvg sim --canlog)")
                  ->check(CLI::ExistingFile);
  can->excludes(log);
  cmd->add_option("-o,--out", a.out_dir, "Folder the CSV files go to (<name>_NN.csv, never over an existing file)")
      ->capture_default_str();
  cmd->add_option("--name", a.recorder.name, "Stem of the files and the demonstrations' names")->capture_default_str();
  cmd->add_option("--count", a.recorder.count, "Demonstrations to record (0: every one in the log / until Ctrl-C)")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  cmd->add_option("--start", a.start, "escape: only motions during which the app reported an escape; motion: every one")
      ->check(CLI::IsMember({"escape", "motion"}))
      ->capture_default_str();
  cmd->add_option("--still-radius", a.recorder.still_radius_m, "A rest: the hand within this radius [m]")
      ->check(CLI::Range(1e-4, 0.1))
      ->capture_default_str();
  cmd->add_option("--rest", a.recorder.rest_s, "... for this long [s]")->check(CLI::Range(0.05, 10.0))->capture_default_str();
  cmd->add_option("--min-motion", a.recorder.min_motion_s, "Shorter motions are not demonstrations [s]")
      ->check(CLI::Range(0.0, 60.0))
      ->capture_default_str();
  cmd->add_option("--bus", a.bus, "Bus profile (as the app's)")->check(CLI::IsMember({"fd", "classic"}))->capture_default_str();
  cmd->add_option("--timeout", a.timeout_s, "--can: give up after this long without tool telemetry [s]")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  cmd->callback([] {
    if (a.can.empty() && a.candump.empty()) fail(kCommand, "give --can IFACE or --candump FILE");
    const int rc = run(a);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace pvg::cli
