// Host side of the harness's VM tests: checks a candump -L log the guest sent back
// against traffic.hpp.
//
//   check_traffic_log vocabulary LOG   the vocabulary, then the cansend-injected frames,
//                                      exactly, in order, nothing else
//   check_traffic_log cycle LOG        the toy master/drives protocol: start-up order,
//                                      requests answered, SYNC period, one feedback per
//                                      drive and one command per cycle, no undefined frame
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "pvg/canlog/checker.hpp"
#include "traffic.hpp"

namespace {

namespace t = pvg::vmtest::traffic;
using pvg::canlog::Checker;
using pvg::canlog::Frame;
using pvg::canlog::Kind;
using pvg::canlog::Record;

constexpr const char* kIface = "vcan0";

std::vector<Frame> frames_of(auto const& texts) {
  std::vector<Frame> out;
  for (std::string_view text : texts) {
    Frame f;
    if (auto e = pvg::canlog::parse_frame(text, f)) {
      std::fprintf(stderr, "bad frame in traffic.hpp: %.*s: %s\n", static_cast<int>(text.size()), text.data(),
                   e->message.c_str());
      std::exit(2);
    }
    out.push_back(f);
  }
  return out;
}

Checker vocabulary_checker() {
  std::vector<Frame> expected = frames_of(t::kVocabulary);
  std::vector<Frame> injected = frames_of(t::kInjected);
  expected.insert(expected.end(), injected.begin(), injected.end());
  Checker c([expected](const Frame& f) -> std::optional<Kind> {
    if (std::find(expected.begin(), expected.end(), f) == expected.end()) return std::nullopt;
    return Kind{"VOCABULARY", 0};
  });
  c.all_defined().exactly(expected);
  return c;
}

Checker cycle_checker() {
  Checker c(t::classify);
  c.all_defined()
      .first_in_order({"REQUEST", "RESPONSE", "START", "SYNC", "FEEDBACK", "COMMAND", "STOP"})
      .answered("REQUEST", "RESPONSE", 100'000)
      .count("START", 1, 1)
      .count("STOP", 1, 1)
      .count("SYNC", t::kCycles, t::kCycles)
      // The guest clock counts instructions (run-group.sh: -icount), so the master's
      // absolute schedule holds however busy the host is: every gap within 10 %.
      .period("SYNC", {t::kPeriodUs, t::kPeriodUs / 10, t::kCycles, 0.0})
      .per_cycle("SYNC", "FEEDBACK", {1, 2}, 1, t::kCycles - 1)
      .per_cycle("SYNC", "COMMAND", {0}, 1, t::kCycles - 1);
  return c;
}

void print_sync_stats(const std::vector<Record>& log) {
  std::vector<long> gaps;
  const Record* previous = nullptr;
  for (const Record& r : log) {
    auto k = t::classify(r.frame);
    if (!k || k->name != "SYNC") continue;
    if (previous) gaps.push_back(static_cast<long>(r.time_us - previous->time_us));
    previous = &r;
  }
  if (gaps.empty()) return;
  std::sort(gaps.begin(), gaps.end());
  long sum = 0;
  for (long g : gaps) sum += g;
  std::printf("SYNC period [µs]: min %ld, median %ld, max %ld, mean %ld (nominal %ld)\n", gaps.front(),
              gaps[gaps.size() / 2], gaps.back(), sum / static_cast<long>(gaps.size()), t::kPeriodUs);
}

}  // namespace

int main(int argc, char** argv) {
  std::string mode = argc == 3 ? argv[1] : "";
  if (mode != "vocabulary" && mode != "cycle") {
    std::fprintf(stderr, "usage: check_traffic_log vocabulary|cycle CANDUMP_LOG\n");
    return 2;
  }
  const std::string path = argv[2];
  std::vector<Record> log;
  std::string error;
  if (!pvg::canlog::read_log_file(path, log, error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  int bad = 0;
  for (const Record& r : log) {
    if (r.iface != kIface && bad++ < 10) {
      std::printf("%s:%zu: frame on %s; the recording was of %s\n", path.c_str(), r.line, r.iface.c_str(), kIface);
    }
  }
  for (std::size_t i = 1; i < log.size(); ++i) {
    if (log[i].time_us < log[i - 1].time_us && bad++ < 10) {
      std::printf("%s:%zu: timestamp goes back in time\n", path.c_str(), log[i].line);
    }
  }
  auto findings = (mode == "vocabulary" ? vocabulary_checker() : cycle_checker()).check(log);
  for (const auto& f : findings) std::printf("%s\n", to_string(f, path).c_str());
  if (mode == "cycle") print_sync_stats(log);
  std::printf("%s: %zu frames, %zu findings\n", path.c_str(), log.size(), findings.size() + static_cast<std::size_t>(bad));
  return findings.empty() && bad == 0 ? 0 : 1;
}
