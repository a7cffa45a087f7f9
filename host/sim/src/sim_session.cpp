#include "pvg/host/sim_session.hpp"

#include <chrono>
#include <vector>

#include "pvg/canlog/protocol.hpp"
#include "pvg/canlog/write.hpp"
#include "pvg/host/lockstep_session.hpp"

namespace pvg::host {
namespace {

constexpr const char* kIface = "simcan0";

}  // namespace

std::optional<GuideMode> parse_mode(const std::string& t) {
  if (t == "hard") return GuideMode::hard;
  if (t == "soft") return GuideMode::soft;
  if (t == "zero") return GuideMode::zero;
  return std::nullopt;
}

EpisodeResult run_episode(const SimConfig& config, const EpisodeSpec& episode, const EpisodeLogs& logs) {
  const auto wall0 = std::chrono::steady_clock::now();
  LockstepSession session(config);
  // The candump log: frames are kept as they pass and formatted after the episode.
  struct PassedFrame {
    std::uint64_t end_ns;
    hal::CanFrame frame;
  };
  std::vector<PassedFrame> passed;
  if (logs.candump) {
    passed.reserve(1 << 16);
    session.on_frame([&](const hal::CanFrame& f, std::uint64_t end_ns) { passed.push_back({end_ns, f}); });
  }
  EpisodeResult res = session.run_episode(episode, logs);
  if (logs.candump) {
    logs.candump->reserve(logs.candump->size() + passed.size() * 48);
    for (const PassedFrame& p : passed) {
      canlog::append_line(*logs.candump, logs.time_offset_us + p.end_ns / 1000u, kIface, canlog::from_hal(p.frame));
      *logs.candump += '\n';
    }
  }
  res.can_frames = passed.size();
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace pvg::host
