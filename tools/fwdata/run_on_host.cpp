#include <cstddef>

#include "scenario.hpp"

namespace pvg::fwdata {

std::vector<StepExpected> run_on_host(const Content& content, const std::vector<StepInput>& inputs,
                                      int checked) {
  Engine engine;
  if (engine.configure(content.params, content.chain) != Status::ok) return {};
  for (const auto& g : content.guides) {
    if (engine.add_guide(g) != Status::ok) return {};
  }
  const std::size_t n = checked < 0 ? inputs.size() : static_cast<std::size_t>(checked);
  std::vector<StepExpected> out;
  out.reserve(n);
  for (std::size_t k = 0; k < n && k < inputs.size(); ++k) {
    const StepInput& in = inputs[k];
    if ((in.flags & kResetBefore) != 0) engine.reset();
    engine.set_mode(in.mode);
    if ((in.flags & kSetPhasesBefore) != 0) {
      for (int g = 0; g < engine.guide_count(); ++g) engine.set_phase(g, in.phase[static_cast<std::size_t>(g)]);
    }
    Engine::JointVector q, qd;
    for (int j = 0; j < kMaxDof; ++j) {
      q(j) = in.q_rad[static_cast<std::size_t>(j)];
      qd(j) = in.qd_radps[static_cast<std::size_t>(j)];
    }
    const Engine::Output& o = engine.tick(q, qd);
    StepExpected e;
    for (int j = 0; j < kMaxDof; ++j) e.torque_nm[static_cast<std::size_t>(j)] = o.torque_nm(j);
    for (int a = 0; a < 3; ++a) e.force_n[static_cast<std::size_t>(a)] = o.force_n(a);
    e.phase = o.phase;
    e.weight = o.weight;
    e.faults = o.faults.bits;
    out.push_back(e);
  }
  return out;
}

}  // namespace pvg::fwdata
