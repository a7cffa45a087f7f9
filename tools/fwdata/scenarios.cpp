#include "scenarios.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>

#include "pvg/host/scripted_hand.hpp"

namespace pvg::fwdata {
namespace {

using Joints = host::ScriptedHand::Joints;

double min_jerk(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (10 - 15 * u + 6 * u * u);
}

// Joint state as the firmware gets it: float positions, velocity by finite difference
// of the double positions over one tick.
StepInput joint_state(const Joints& q, const Joints& q_prev, double dt_s, GuideMode mode, std::uint8_t flags) {
  StepInput in;
  for (int j = 0; j < kMaxDof; ++j) {
    const auto i = static_cast<std::size_t>(j);
    in.q_rad[i] = static_cast<float>(q(j));
    in.qd_radps[i] = static_cast<float>((q(j) - q_prev(j)) / dt_s);
  }
  in.mode = mode;
  in.flags = flags;
  return in;
}

Vec3<double> rail_point(const Engine::Source& m, double s) {
  return evaluate_gmr(convert_model<double>(m), s, 0.0).mean;
}

}  // namespace

Scenario bundled_script(const host::UrdfChain& robot, const Content& bundled, int content_index,
                        int ticks_per_segment) {
  Scenario sc;
  sc.name = "bundled";
  sc.content = content_index;
  sc.summary = "bundled guides: along guide 1, between 1 and 2, away from both; hard, soft, zero; " +
               std::to_string(ticks_per_segment) + " ticks per segment";
  const double dt = 1.0 / bundled.params.tick_rate_hz;
  const auto rail = [&](std::size_t n, double s) { return rail_point(bundled.guides[n], s); };
  const Vec3<double> start = rail(0, 0.0);
  struct Segment {
    std::function<Vec3<double>(double)> target;
  };
  const Segment segments[] = {
      {[&](double u) { return rail(0, min_jerk(u)); }},
      {[&](double u) { return Vec3<double>(0.5 * (rail(0, min_jerk(u)) + rail(1, min_jerk(u)))); }},
      {[&](double u) { return Vec3<double>(start + Vec3<double>(0.0, -0.25 * min_jerk(u), 0.0)); }},
  };
  for (GuideMode mode : {GuideMode::hard, GuideMode::soft, GuideMode::zero}) {
    for (std::size_t seg = 0; seg < std::size(segments); ++seg) {
      host::ScriptedHand hand(robot.chain, host::panda_ready_pose());
      for (int i = 0; i < 50; ++i) hand.move_to(segments[seg].target(0.0));
      Joints q_prev = hand.q();
      for (int k = 0; k < ticks_per_segment; ++k) {
        hand.move_to(segments[seg].target(static_cast<double>(k) / (ticks_per_segment - 1)));
        GuideMode m = mode;
        // Hard mode switches to soft for the last quarter of "between": a mode change mid-motion.
        if (mode == GuideMode::hard && seg == 1 && k >= 3 * ticks_per_segment / 4) m = GuideMode::soft;
        StepInput in = joint_state(hand.q(), q_prev, dt, m, k == 0 ? kResetBefore : 0);
        q_prev = hand.q();
        // Non-finite feedback: a NaN position in hard mode, an infinite velocity in soft.
        if (seg == 0 && k == ticks_per_segment / 2) {
          if (mode == GuideMode::hard) in.q_rad[2] = std::numeric_limits<float>::quiet_NaN();
          if (mode == GuideMode::soft) in.qd_radps[4] = std::numeric_limits<float>::infinity();
        }
        sc.inputs.push_back(in);
      }
    }
  }
  return sc;
}

Scenario worst_case_script(const WorstCaseLayout& layout,
                           int content_index, GuideMode mode, int ticks, bool absurd_angles) {
  Scenario sc;
  sc.name = std::string("worst_") + to_string(mode) + (absurd_angles ? "_absurd_angles" : "");
  sc.content = content_index;
  sc.summary = std::string("every limit full, ") + to_string(mode) +
               " mode, hand held 13.3-14.4 sigma from every guide, carts set at mid phase +-0.018" +
               (absurd_angles ? ", joint angles offset by 1000 turns (sinf/cosf's slowest path)" : "");
  const Joints centre = worst_case_pose(layout);
  const double dt = 1e-3;
  Joints q_prev = centre;
  for (int k = 0; k < ticks; ++k) {
    // A tremor of ±0.2 mrad per joint keeps every state different (d² moves by < ±0.5).
    Joints q = centre;
    for (int j = 0; j < kMaxDof; ++j) q(j) += 2e-4 * std::sin(0.013 * k * (j + 1) + j);
    StepInput in = joint_state(q, q_prev, dt, mode, static_cast<std::uint8_t>(kSetPhasesBefore | (k == 0 ? kResetBefore : 0)));
    q_prev = q;
    if (absurd_angles) {
      for (int j = 0; j < kMaxDof; ++j) {
        const auto i = static_cast<std::size_t>(j);
        in.q_rad[i] = static_cast<float>(q(j) + 2000 * std::numbers::pi);
      }
    }
    // Mid phase ± 0.018, off the midpoint between the two nearest Gaussians (spacing
    // 1/15): there the runner-up's log-weight trails the maximum by 41.7 × 0.018 = 0.75
    // > ln2/2, so its expf reduces its argument too. The grid is symmetric about mid
    // phase, so Σ_vm, and with it d², is the same on either side.
    for (int n = 0; n < kMaxGuides; ++n) {
      const double offset = (k + n) % 2 == 0 ? layout.phase_offset : -layout.phase_offset;
      in.phase[static_cast<std::size_t>(n)] = static_cast<float>(0.5 + offset);
    }
    sc.inputs.push_back(in);
  }
  return sc;
}

Scenario typical_script(const host::UrdfChain& robot, const Content& content, int content_index, int ticks,
                        const VecN<double, config::kMaxDof>& start_pose) {
  Scenario sc;
  sc.name = "typical_" + content.name;
  sc.content = content_index;
  sc.summary = "hand moving along guide 1 of " + content.name + " and back, carts free, hard mode";
  const double dt = 1.0 / content.params.tick_rate_hz;
  host::ScriptedHand hand(robot.chain, start_pose);
  const auto target = [&](int k) {
    // There and back once every `ticks` ticks, between phases 0.1 and 0.9.
    const double u = static_cast<double>(k) / (ticks - 1);
    const double s = 0.1 + 0.8 * min_jerk(u < 0.5 ? 2 * u : 2 - 2 * u);
    return rail_point(content.guides[0], s);
  };
  for (int i = 0; i < 50; ++i) hand.move_to(target(0));
  Joints q_prev = hand.q();
  for (int k = 0; k < ticks; ++k) {
    hand.move_to(target(k));
    sc.inputs.push_back(joint_state(hand.q(), q_prev, dt, GuideMode::hard, k == 0 ? kResetBefore : 0));
    q_prev = hand.q();
  }
  return sc;
}

}  // namespace pvg::fwdata
