// Teaching on the robot, the app's side (app/config.hpp tool_telemetry_hz, escape):
// the tool position and velocity frames at their decimated rate, equal to the engine's
// x_r and ẋ_r to the unit; the escape event in soft mode once every weight stayed low for
// the hold time, once per escape; neither when off (the default).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "app_rig.hpp"

namespace pvg::test {
namespace {

constexpr auto kFd = can::BusProfile::fd;

struct ToolSample {
  std::uint32_t cycle = 0;
  Vec3<double> position_m, velocity_mps;
};

int count_id(const std::vector<hal::CanFrame>& frames, std::uint32_t id) {
  int n = 0;
  for (const hal::CanFrame& f : frames) n += f.id == id ? 1 : 0;
  return n;
}

// The hand pushes the tool from the ready pose along -y, 15 cm in 1.5 s, then holds.
void push_sideways(AppRig<float>& rig) {
  auto& plant = rig.drives().plant();
  const double t0 = static_cast<double>(rig.now_ns()) * 1e-9;
  const Vec3<double> start = forward_kinematics(plant.chain(), plant.q()).tool_position;
  int substep = 0;
  rig.before_drives([&rig, &plant, t0, start, substep]() mutable {
    if (substep++ % 25 != 0) return;
    const double t = static_cast<double>(rig.now_ns()) * 1e-9;
    const double u = std::clamp((t - t0) / 1.5, 0.0, 1.0);
    const Vec3<double> target = start + Vec3<double>(0.0, -0.15 * u * u * (3 - 2 * u), 0.0);
    const auto pose = forward_kinematics(plant.chain(), plant.q());
    const Vec3<double> xd = geometric_jacobian(plant.chain(), pose).topRows<3>() * plant.qd();
    Vec3<double> f = 300.0 * (target - pose.tool_position) - 30.0 * xd;
    if (f.norm() > 40.0) f *= 40.0 / f.norm();
    plant.set_tool_force(f);
  });
}

TEST(TeachTelemetry, OffByDefault) {
  AppRig<float> rig;
  ASSERT_TRUE(rig.run_to_running());
  rig.host_rx().clear();
  rig.run_cycles(200);
  EXPECT_EQ(count_id(rig.host_rx(), can::id::kHostToolPosition), 0);
  EXPECT_EQ(count_id(rig.host_rx(), can::id::kHostToolVelocity), 0);
}

TEST(TeachTelemetry, ToolFramesAtTheirRateCarryTheEnginesToolPoint) {
  RigOptions o;
  o.params.default_mode = GuideMode::zero;  // nothing holds the hand back
  AppRig<float> rig(o, [](auto& c) { c.tool_telemetry_hz = 100; });
  ASSERT_TRUE(rig.run_to_running());
  push_sideways(rig);
  // Each processed cycle's x_r and ẋ_r, to compare with the frames the cycle sent.
  std::vector<Vec3<double>> x, xd;
  rig.on_cycle([&](const AppRig<float>::App::CycleReport&) {
    const auto& out = rig.app().engine().last_output();
    x.push_back(out.tool_position_m.cast<double>());
    xd.push_back(out.tool_velocity_mps.cast<double>());
  });
  rig.host_rx().clear();
  rig.run_cycles(1000);
  ASSERT_EQ(x.size(), 1000u);
  std::vector<Vec3<double>> got_x, got_v;
  for (const hal::CanFrame& f : rig.host_rx()) {
    can::HostToolPosition p;
    can::HostToolVelocity v;
    if (can::decode_host_tool_position(f, kFd, p) == can::HostDecode::ok) {
      got_x.emplace_back(p.position_decimm[0] * can::kToolPositionUnitM, p.position_decimm[1] * can::kToolPositionUnitM,
                         p.position_decimm[2] * can::kToolPositionUnitM);
    } else if (can::decode_host_tool_velocity(f, kFd, v) == can::HostDecode::ok) {
      got_v.emplace_back(v.velocity_mmps[0] * can::kToolVelocityUnitMps, v.velocity_mmps[1] * can::kToolVelocityUnitMps,
                         v.velocity_mmps[2] * can::kToolVelocityUnitMps);
    }
  }
  ASSERT_EQ(got_x.size(), 100u) << "100 Hz for 1 s";
  ASSERT_EQ(got_v.size(), 100u);
  // Frame k is the last tick of a 10-cycle period: find that alignment once, then every
  // frame must match its tick to half a unit.
  double moved = 0;
  int matched = 0;
  for (std::size_t k = 0; k < got_x.size(); ++k) {
    bool found = false;
    for (std::size_t i = k * 10; i < std::min(x.size(), k * 10 + 10) && !found; ++i) {
      found = (got_x[k] - x[i]).cwiseAbs().maxCoeff() <= 0.5e-4 + 1e-9 &&
              (got_v[k] - xd[i]).cwiseAbs().maxCoeff() <= 0.5e-3 + 1e-9;
    }
    matched += found ? 1 : 0;
    if (k > 0) moved = std::max(moved, (got_x[k] - got_x[0]).norm());
  }
  EXPECT_EQ(matched, 100) << "each frame is one tick's x_r and xdot_r to the unit";
  EXPECT_GT(moved, 0.05) << "the tool moved under the hand, and the frames show it";
}

TEST(TeachTelemetry, EscapeInSoftModeIsReportedOnceAfterTheHold) {
  RigOptions o;
  o.params.default_mode = GuideMode::soft;
  AppRig<float> rig(o, [](auto& c) { c.escape.hold_ms = 300; });
  ASSERT_TRUE(rig.run_to_running());
  push_sideways(rig);  // 15 cm off both guides: every soft weight falls to ~0
  std::vector<std::uint32_t> low_since;  // cycle at which every weight went below 0.05
  std::uint32_t cycle = 0, first_low = 0;
  bool low = false;
  rig.on_cycle([&](const AppRig<float>::App::CycleReport&) {
    ++cycle;
    const auto& out = rig.app().engine().last_output();
    const bool all_low = out.weight[0] < 0.05f && out.weight[1] < 0.05f;
    if (all_low && !low) first_low = cycle;
    low = all_low;
  });
  rig.host_rx().clear();
  std::uint32_t event_cycle = 0;
  int events = 0;
  for (int c = 0; c < 3000; ++c) {
    const std::size_t before = rig.host_rx().size();
    rig.run_cycles(1);
    for (std::size_t i = before; i < rig.host_rx().size(); ++i) {
      can::HostEventMessage e;
      if (can::decode_host_event(rig.host_rx()[i], kFd, e) == can::HostDecode::ok && e.event == can::HostEvent::escape) {
        ++events;
        event_cycle = cycle;
        EXPECT_EQ(e.guide, can::kNoGuide);
      }
    }
  }
  ASSERT_TRUE(low) << "the hand ended off every guide";
  ASSERT_EQ(events, 1) << "one escape, however long the hand stays off";
  // Sent on the 300th tick with every weight low; the frame reaches the host while the
  // next cycle runs.
  EXPECT_GE(event_cycle, first_low + 299) << "not before 300 ms (300 ticks) with every weight low";
  EXPECT_LE(event_cycle, first_low + 300) << "on the tick the hold ends";
}

TEST(TeachTelemetry, NoEscapeInHardMode) {
  AppRig<float> rig({}, [](auto& c) { c.escape.hold_ms = 300; });  // the bundled image's mode: hard
  ASSERT_TRUE(rig.run_to_running());
  push_sideways(rig);
  rig.host_rx().clear();
  rig.run_cycles(3000);
  int events = 0;
  for (const hal::CanFrame& f : rig.host_rx()) {
    can::HostEventMessage e;
    events += can::decode_host_event(f, kFd, e) == can::HostDecode::ok && e.event == can::HostEvent::escape ? 1 : 0;
  }
  EXPECT_EQ(events, 0) << "hard mode always has a guide";
}

// The watch alone: the hold, the re-arm, and a mode change.
TEST(EscapeWatch, HoldRearmAndModes) {
  app::EscapeWatch<float> w;
  w.configure(3, 0.05f, 0.2f);
  const float low[2] = {0.01f, 0.04f}, mid[2] = {0.1f, 0.01f}, high[2] = {0.5f, 0.0f};
  EXPECT_FALSE(w.escaped(GuideMode::soft, low, 2));
  EXPECT_FALSE(w.escaped(GuideMode::soft, low, 2));
  EXPECT_TRUE(w.escaped(GuideMode::soft, low, 2)) << "the third low tick";
  EXPECT_FALSE(w.escaped(GuideMode::soft, low, 2)) << "once";
  EXPECT_FALSE(w.escaped(GuideMode::soft, mid, 2));  // not low, but not re-armed either
  for (int k = 0; k < 5; ++k) EXPECT_FALSE(w.escaped(GuideMode::soft, low, 2)) << k;
  EXPECT_FALSE(w.escaped(GuideMode::soft, high, 2));  // re-armed
  EXPECT_FALSE(w.escaped(GuideMode::soft, low, 2));
  EXPECT_FALSE(w.escaped(GuideMode::soft, low, 2));
  EXPECT_TRUE(w.escaped(GuideMode::soft, low, 2));
  EXPECT_FALSE(w.escaped(GuideMode::zero, low, 2)) << "zero mode: no guides to escape";
  EXPECT_FALSE(w.escaped(GuideMode::soft, low, 2));
  EXPECT_FALSE(w.escaped(GuideMode::soft, low, 2));
  EXPECT_TRUE(w.escaped(GuideMode::soft, low, 2)) << "a mode change re-arms";
  app::EscapeWatch<float> off;
  off.configure(0, 0.05f, 0.2f);
  for (int k = 0; k < 10; ++k) EXPECT_FALSE(off.escaped(GuideMode::soft, low, 2));
}

}  // namespace
}  // namespace pvg::test
