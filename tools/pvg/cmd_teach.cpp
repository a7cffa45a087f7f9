// `pvg teach`: a new guide taught on the robot, the paper's section VI-C (docs/teaching.md).
// Over the bus to a running app (pvg app --hot-swap, or a board):
//   1. wait for the person to escape the guides in soft mode (the app's escape event) and
//      record the demonstrations (pvg record's rules);
//   2. train one guide from them and add it to the current set; the current guides stay
//      bit-identical (checked against the running image's bytes);
//   3. pack with the running image's parameters, robot and sequence + 1;
//   4. upload into the inactive slot; the app hot swaps it in (or runs it from the next
//      boot) as its trial, and confirms it after its healthy cycles;
//   5. print what it did and how long each step took.
#include <poll.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "bundled_data.hpp"
#include "cli_support.hpp"
#include "commands.hpp"
#include "process.hpp"
#include "pvg/host/atomic_write.hpp"
#include "pvg/host/guide_set.hpp"
#include "pvg/host/image_inspect.hpp"
#include "pvg/host/image_uploader.hpp"
#include "pvg/host/image_writer.hpp"
#include "pvg/host/read_file.hpp"
#include "pvg/host/signing.hpp"
#include "pvg/host/train/csv_reader.hpp"
#include "pvg/host/train/record_feed.hpp"
#include "pvg/host/train/trainer.hpp"
#include "pvg/host/train/trim.hpp"
#include "pvg/app/counters.hpp"
#include "pvg/image/convert.hpp"
#include "pvg/image/format.hpp"
#include "pvg/target_host/socketcan.hpp"
#include "pvg/target_host/system.hpp"

namespace pvg::cli {
namespace {

constexpr const char* kCommand = "teach";

struct TeachArgs {
  std::string can, image_path, guides_path, out_path, demos_dir, bus = "fd";
  host::RobotSource robot{cli::bundled_data("robots/panda_like.urdf")};
  host::train::RecorderOptions recorder;
  int gaussians = 6;
  std::string guide_name = "taught on the robot";
  double timeout_s = 300;
  double swap_wait_s = 3;
  int use_motions = 0;  // after the swap: motions to watch the new guide's weight over
  std::string sign_key;  // --sign: the Ed25519 key the running image is (and the new one will be) signed with
  std::string mac_key;   // --mac-key: the board's host-command MAC key (authenticated upload)
};

double seconds_since(target_host::SteadyClock& clock, std::uint64_t t0_us) {
  return static_cast<double>(clock.now_us() - t0_us) * 1e-6;
}

// Every counter of the app (host command read_counter 0xFF), or an empty vector when they
// do not all arrive within a second. Other frames are dropped meanwhile.
std::vector<std::uint32_t> read_counters(target_host::SteadyClock& clock, target_host::SocketCanPort& socket,
                                         pollfd& pfd, can::BusProfile profile, std::uint8_t sequence) {
  std::vector<std::uint32_t> v(app::kCounterCount, 0);
  std::vector<bool> seen(app::kCounterCount, false);
  int got = 0;
  if (socket.send(can::encode_host_command(profile, {sequence, can::HostCommandKind::read_counter, can::kAllCounters})) !=
      hal::SendResult::ok) {
    return {};
  }
  const std::uint64_t t0 = clock.now_us();
  while (got < app::kCounterCount && seconds_since(clock, t0) < 1.0) {
    hal::CanFrame f;
    while (socket.receive(f)) {
      can::HostCounterValue c;
      if (can::decode_host_counter(f, profile, c) == can::HostDecode::ok && c.kind < app::kCounterCount && !seen[c.kind]) {
        seen[c.kind] = true;
        v[c.kind] = c.value;
        ++got;
      }
    }
    const timespec wait{0, 200'000};
    (void)::ppoll(&pfd, 1, &wait, nullptr);
  }
  return got == app::kCounterCount ? v : std::vector<std::uint32_t>{};
}

// After the swap, the person uses the new guide: its weight (HostGuide of its index) over
// the middle 80 % of each motion (cut like the demonstrations, every motion), the paper's
// Fig. 9 B.1 figure. The smallest weight of each motion.
std::vector<double> watch_new_guide(target_host::SteadyClock& clock, target_host::SocketCanPort& socket, pollfd& pfd,
                                    can::BusProfile profile, std::uint8_t guide, const TeachArgs& a) {
  host::train::RecorderOptions ro = a.recorder;
  ro.start = host::train::RecorderOptions::Start::motion;
  ro.count = a.use_motions;
  host::train::DemoRecorder motions(ro);
  host::train::RecordFeed feed;
  feed.profile = profile;
  std::vector<std::pair<double, double>> weight;  // (t, w) as received
  const std::uint64_t t0 = clock.now_us();
  double last_tool_s = 0;
  bool gap = false;
  while (!motions.done() && !stop_requested() && seconds_since(clock, t0) < a.timeout_s &&
         seconds_since(clock, t0) - last_tool_s < 5.0) {  // no telemetry for 5 s: the arm stopped
    if (!gap && seconds_since(clock, t0) - last_tool_s > ro.max_gap_s) {  // the app stopped sending: disabled, ended
      motions.add_gap(seconds_since(clock, t0));
      gap = true;
    }
    hal::CanFrame f;
    while (socket.receive(f)) {
      const double t = seconds_since(clock, t0);
      if (f.id == can::id::kHostToolPosition) {
        last_tool_s = t;
        gap = false;
      }
      can::HostGuide g;
      if (can::decode_host_guide(f, profile, g) == can::HostDecode::ok && g.guide == guide) {
        weight.emplace_back(t, g.weight * can::kFractionUnit);
      }
      feed.feed(motions, f, t);
    }
    const timespec wait{0, 200'000};
    (void)::ppoll(&pfd, 1, &wait, nullptr);
  }
  std::vector<double> mins;
  for (const host::train::Demonstration& d : motions.demonstrations()) {
    const host::train::StillTrim cut = host::train::find_still_ends(d, ro.still_radius_m);
    const double t_a = d.time_s[cut.first], t_b = d.time_s[cut.last];
    const double lo = t_a + 0.1 * (t_b - t_a), hi = t_b - 0.1 * (t_b - t_a);
    double m = 2, sum = 0;
    int n = 0, high = 0;
    for (const auto& [t, w] : weight) {
      if (t < lo || t > hi) continue;
      m = std::min(m, w);
      sum += w;
      ++n;
      high += w >= 0.8 ? 1 : 0;
    }
    mins.push_back(n == 0 ? -1 : m);
    std::printf("pvg teach: motion %zu (%.2f .. %.2f s), the new guide's weight over its middle 80 %%: smallest %.3f, "
                "mean %.3f, >= 0.8 in %d of %d telemetry frames\n",
                mins.size(), t_a, t_b, mins.back(), n ? sum / n : 0.0, high, n);
  }
  return mins;
}

// The running image's parameters, as pack takes them (float in the image: exact in double).
ControllerParams<double> params_of(const image::Params& p) {
  return convert_params<double>(image::params_from_record(p));
}

using Bytes = std::vector<std::uint8_t>;

// The bytes of guide record k of a valid image.
std::span<const std::uint8_t> guide_record(const Bytes& img, const host::ImageReport& r, std::size_t k) {
  const image::SectionEntry& s = r.header.sections[static_cast<std::size_t>(image::Section::guides)];
  const std::uint32_t end = k + 1 < r.guides.size() ? r.guides[k + 1].offset : s.offset + s.size;
  return {img.data() + r.guides[k].offset, end - r.guides[k].offset};
}


int run(const TeachArgs& a) {
  // The running image, and the set it was packed from: repacked with the image's own
  // parameters, robot, time and sequence, it must give the image's bytes, so that the
  // new image carries exactly these guides and parameters (and can be hot swapped).
  std::string text, error;
  if (!host::read_file(a.image_path, text, error, image::max_image_bytes<DefaultLimits>())) fail(kCommand, error);
  const Bytes current(text.begin(), text.end());
  const host::ImageReport cur = host::inspect_image(current);
  if (!cur.ok()) fail(kCommand, a.image_path + ": not a valid image: " + host::describe_image_error(cur.verdict.error, current));
  std::optional<host::SigningKey> signer;
  if (!a.sign_key.empty()) {
    host::SigningKey key;
    if (std::string e = host::read_signing_key(a.sign_key, key); !e.empty()) fail(kCommand, "--sign " + e);
    signer = key;
  }
  if (cur.signed_image && !signer) {
    fail(kCommand, a.image_path + ": a signed image (key id " + host::key_id_hex(cur.signature.key_id) +
                       "): give --sign with the key it was signed with, so that the new image is signed too");
  }
  host::GuideSet set;
  if (std::string e = host::read_guide_set(a.guides_path, set); !e.empty()) fail(kCommand, e);
  host::PackOptions pack;
  pack.params = params_of(cur.params);
  pack.created_unix_s = cur.header.created_unix_s;
  pack.sequence = cur.header.sequence;
  pack.guides_source = a.guides_path;
  if (cur.signed_image) {  // Ed25519 signs deterministically: the same key gives the same bytes
    pack.signer = signer;
    pack.security_version = cur.header.security_version;
  }
  Bytes again;
  if (std::string e = host::build_image(set, a.robot, pack, again); !e.empty()) fail(kCommand, e);
  if (again != current) {
    fail(kCommand, a.image_path + " was not packed from " + a.guides_path + " and " + a.robot.urdf_path +
                       (cur.signed_image ? " and signed with " + a.sign_key : std::string()) +
                       " (repacked with its parameters, they give other bytes): give the guide set, URDF" +
                       (cur.signed_image ? ", signing key" : "") + " it was packed from");
  }

  target_host::SocketCanPort socket;
  const bool fd = a.bus == "fd";
  if (std::string e = socket.open(a.can, fd); !e.empty()) fail(kCommand, e);
  // Only the host link's frames: the drives' traffic would fill the socket's queue while
  // training runs, and the app's answers would be dropped behind it.
  std::vector<can_filter> filters;
  for (const std::uint32_t id : {can::id::kHostToolPosition, can::id::kHostEvent, can::id::kHostStatus, can::id::kHostGuide,
                                 can::id::kHostCounter, can::id::kHostAck, can::id::kIsoTpAppToHost}) {
    filters.push_back(target_host::exact_standard_id(id));
  }
  if (std::string e = socket.set_receive_filters(filters); !e.empty()) fail(kCommand, e);
  target_host::SteadyClock clock;
  stop_on_signals();
  pollfd pfd{socket.native_handle(), POLLIN, 0};
  const auto wait_a_little = [&] {
    const timespec wait{0, 200'000};
    if (::ppoll(&pfd, 1, &wait, nullptr) < 0 && errno != EINTR) fail(kCommand, std::string("ppoll: ") + std::strerror(errno));
  };

  // 1. Escape and record.
  host::train::DemoRecorder recorder(a.recorder);
  host::train::RecordFeed feed;
  feed.profile = fd ? can::BusProfile::fd : can::BusProfile::classic;
  const std::uint64_t t0 = clock.now_us();
  std::printf("pvg teach: %s runs %zu guides (sequence %u); waiting on %s for an escape in soft mode and %d "
              "demonstration(s)\n",
              a.image_path.c_str(), set.guides.size(), cur.header.sequence, a.can.c_str(), a.recorder.count);
  std::fflush(stdout);
  double first_escape_s = -1;
  while (!recorder.done()) {
    if (stop_requested()) fail(kCommand, "stopped before the demonstrations were recorded");
    if (seconds_since(clock, t0) > a.timeout_s) {
      fail(kCommand, "no " + std::to_string(a.recorder.count) + " demonstrations within " + std::to_string(a.timeout_s) +
                         " s (" + std::to_string(recorder.demonstrations().size()) + " recorded, " +
                         std::to_string(feed.tool_frames) + " tool frames: is pvg app sending tool telemetry?)");
    }
    hal::CanFrame f;
    while (socket.receive(f) && !recorder.done()) {
      const int escapes = recorder.escapes();
      feed.feed(recorder, f, seconds_since(clock, t0));
      if (recorder.escapes() != escapes && first_escape_s < 0) {
        first_escape_s = seconds_since(clock, t0);
        std::printf("pvg teach: escape at %.2f s\n", first_escape_s);
      }
    }
    wait_a_little();
  }
  const double recorded_s = seconds_since(clock, t0);
  for (const std::string& n : recorder.notes()) std::printf("  %s\n", n.c_str());
  host::train::DemoSet demos;
  demos.demos = recorder.demonstrations();
  for (const host::train::Demonstration& d : demos.demos) {
    std::printf("  %s: %zu samples, %.2f s\n", d.name.c_str(), d.time_s.size(), d.time_s.back() - d.time_s.front());
  }
  if (!a.demos_dir.empty()) {
    for (const host::train::Demonstration& d : demos.demos) {
      const std::string p = (std::filesystem::path(a.demos_dir) / (d.name + ".csv")).string();
      if (std::string e = host::write_file_atomically(p, host::train::demo_to_csv(d)); !e.empty()) fail(kCommand, e);
    }
  }

  // 2. One new guide, after the current ones.
  host::train::TrainOptions t;
  t.cut = host::train::CutMode::clusters;
  t.clusters = 1;
  t.min_demos = 1;
  t.selection.fixed_gaussians = a.gaussians;
  host::train::TrainResult trained = host::train::train_guides(demos, t);
  if (trained.guides.guides.size() != 1) fail(kCommand, "training gave no guide from the demonstrations", Exit::refused);
  host::Guide taught = trained.guides.guides.front();
  int id = 0;
  for (const host::Guide& g : set.guides) id = std::max(id, g.id);
  taught.id = id + 1;
  taught.name = a.guide_name;
  host::GuideSet next = set;
  next.guides.push_back(taught);

  // 3. Pack: the same parameters and robot, the next sequence, now.
  host::PackOptions np = pack;
  np.created_unix_s.reset();
  np.signer = signer;  // a signed running image: the same key and security version (above)
  np.security_version = cur.signed_image ? cur.header.security_version : 0;
  std::uint32_t seq = 0;
  if (std::string e = host::sequence_after(cur.header.sequence, seq); !e.empty()) fail(kCommand, e);
  np.sequence = seq;
  Bytes image;
  if (std::string e = host::build_image(next, a.robot, np, image); !e.empty()) fail(kCommand, "packing the new set: " + e);
  const host::ImageReport rep = host::inspect_image(image);
  for (std::size_t k = 0; k < set.guides.size(); ++k) {
    const auto old_bytes = guide_record(current, cur, k), new_bytes = guide_record(image, rep, k);
    if (!std::equal(old_bytes.begin(), old_bytes.end(), new_bytes.begin(), new_bytes.end())) {
      fail(kCommand, "guide " + std::to_string(k + 1) + " would change in the new image: refusing");
    }
  }
  if (!a.out_path.empty()) {
    if (std::string e = host::write_file_atomically(a.out_path, std::string(image.begin(), image.end())); !e.empty()) {
      fail(kCommand, e);
    }
  }
  const double trained_s = seconds_since(clock, t0);
  std::printf("pvg teach: guide %d '%s' trained from %zu demonstrations (%d Gaussians); image sequence %u, %zu bytes, "
              "the %zu current guides byte-identical\n",
              taught.id, taught.name.c_str(), demos.demos.size(), a.gaussians, seq, image.size(), set.guides.size());

  // 4. Upload, then wait for the swap (the status telemetry's guide count). The app's
  // counters before and after tell what the control cycle missed meanwhile.
  timespec now_ts{};
  ::clock_gettime(CLOCK_REALTIME, &now_ts);
  auto sequence = static_cast<std::uint8_t>(now_ts.tv_nsec >> 12);  // as HostLinkClient: unlike an earlier client's
  for (hal::CanFrame stale; socket.receive(stale);) {
  }  // what queued up while training ran
  const std::vector<std::uint32_t> before = read_counters(clock, socket, pfd, feed.profile, ++sequence);
  host::UploadOptions o;
  o.profile = feed.profile;
  if (!a.mac_key.empty()) {
    keys::MacKey key;
    if (std::string e = read_mac_key(a.mac_key, key); !e.empty()) fail(kCommand, "--mac-key " + e);
    o.mac_key = key;
  }
  host::ImageUploader up(socket, o);
  up.start(image);
  while (!up.finished()) {
    if (stop_requested()) up.request_abort();
    up.poll(clock.now_us());
    wait_a_little();
  }
  if (!up.ok()) fail(kCommand, "upload: " + up.error(), Exit::refused);
  const double uploaded_s = seconds_since(clock, t0);
  bool swapped = false;
  const std::uint64_t swap_t0 = clock.now_us();
  while (!swapped && seconds_since(clock, swap_t0) < a.swap_wait_s) {
    hal::CanFrame f;
    while (socket.receive(f)) {
      can::HostStatus st;
      if (can::decode_host_status(f, feed.profile, st) == can::HostDecode::ok && st.guides == next.guides.size()) {
        swapped = true;
      }
    }
    wait_a_little();
  }
  const double active_s = seconds_since(clock, t0);
  const std::vector<std::uint32_t> after = read_counters(clock, socket, pfd, feed.profile, ++sequence);
  if (before.empty() || after.empty()) {
    std::printf("pvg teach: the app's counters did not arrive: what the upload cost the loop is not known\n");
  } else {
    const auto diff = [&](app::Counter c) { return after[static_cast<std::size_t>(c)] - before[static_cast<std::size_t>(c)]; };
    std::printf("pvg teach: during the upload and swap the app counted %u overrun, %u feedback_missing, %u "
                "feedback_late, %u hold_ticks cycles\n",
                diff(app::Counter::overrun), diff(app::Counter::feedback_missing), diff(app::Counter::feedback_late),
                diff(app::Counter::hold_ticks));
  }
  std::printf("pvg teach: uploaded in %.2f s; %s\n", uploaded_s - trained_s,
              swapped ? "the app hot swapped it in: it runs the new guide as its trial and confirms it after its healthy cycles"
                      : "committed as the trial image: the app runs it from its next boot");
  std::printf("pvg teach: escape at %.2f s, demonstrations recorded at %.2f s, trained and packed at %.2f s, uploaded at "
              "%.2f s%s\n",
              first_escape_s, recorded_s, trained_s, uploaded_s,
              swapped ? (", new guide active at " + std::to_string(active_s).substr(0, 5) + " s (" +
                         std::to_string(active_s - first_escape_s).substr(0, 5) + " s after the first escape)")
                            .c_str()
                      : "");
  std::fflush(stdout);
  if (swapped && a.use_motions > 0) {
    const std::vector<double> mins =
        watch_new_guide(clock, socket, pfd, feed.profile, static_cast<std::uint8_t>(set.guides.size()), a);
    if (static_cast<int>(mins.size()) < a.use_motions) {
      fail(kCommand, "only " + std::to_string(mins.size()) + " of " + std::to_string(a.use_motions) +
                         " motions with the new guide seen", Exit::refused);
    }
  }
  return 0;
}

}  // namespace

void add_teach_command(CLI::App& cli) {
  auto* cmd = cli.add_subcommand("teach", "Teach a new guide on the robot: escape, record, train, pack, upload, swap");
  static TeachArgs a;
  a.recorder.count = 3;
  a.recorder.name = "taught";
  cmd->add_option("--can", a.can, "SocketCAN interface of the running app (vcan0, can0, ...)")->required();
  cmd->add_option("--image", a.image_path, "The image the app runs (pvg pack output)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--guides", a.guides_path, "The guide set that image was packed from (JSON)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--urdf", a.robot.urdf_path, "The robot that image was packed from")->check(CLI::ExistingFile)->capture_default_str();
  cmd->add_option("--count", a.recorder.count, "Demonstrations of the new task")->check(CLI::Range(1, 50))->capture_default_str();
  cmd->add_option("--gaussians", a.gaussians, "Gaussians of the new guide")->check(CLI::Range(1, 16))->capture_default_str();
  cmd->add_option("--name", a.guide_name, "The new guide's name")->capture_default_str();
  cmd->add_option("--rest", a.recorder.rest_s, "A rest ends a demonstration: the hand still this long [s]")
      ->check(CLI::Range(0.05, 10.0))
      ->capture_default_str();
  cmd->add_option("--still-radius", a.recorder.still_radius_m, "... within this radius [m]")
      ->check(CLI::Range(1e-4, 0.1))
      ->capture_default_str();
  cmd->add_option("--use-motions", a.use_motions,
                  "After the swap, report the new guide's weight over this many motions (0: none)")
      ->check(CLI::Range(0, 50))
      ->capture_default_str();
  cmd->add_option("--sign", a.sign_key,
                  "The Ed25519 private key (pvg keygen) the running image was signed with: the new image is signed "
                  "with it too")
      ->check(CLI::ExistingFile);
  cmd->add_option("--mac-key", a.mac_key, "The board's host-command MAC key (pvg keygen --mac): authenticate the upload")
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", a.out_path, "Also write the new image here");
  cmd->add_option("--demos", a.demos_dir, "Also write the demonstrations here (CSV)")->check(CLI::ExistingDirectory);
  cmd->add_option("--bus", a.bus, "Bus profile (as the app's)")->check(CLI::IsMember({"fd", "classic"}))->capture_default_str();
  cmd->add_option("--timeout", a.timeout_s, "Give up recording after this long [s]")->check(CLI::Range(1.0, 3600.0))->capture_default_str();
  cmd->callback([] {
    const int rc = run(a);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace pvg::cli
