#include <cstddef>
#include <memory>

#include "pvg/fixed/engine.hpp"
#include "pvg/fixed/load.hpp"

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

std::vector<StepExpectedFixed> run_on_host_fixed(const Content& content, const std::vector<StepInput>& inputs,
                                                 int checked) {
  using FixedEngine = GuideEngine<fixed::Scalar>;
  using S = fixed::Scalar;
  auto engine = std::make_unique<FixedEngine>();
  const ControllerParams<double> pd = convert_params<double>(content.params);
  fixed::Params p;
  fixed::Chain<kMaxDof> c;
  if (fixed::to_fixed_params(pd, p) != fixed::LoadError::ok) return {};
  if (fixed::to_fixed_chain(convert_chain<double>(content.chain), c) != fixed::LoadError::ok) return {};
  if (engine->configure(p, c) != Status::ok) return {};
  for (const auto& g : content.guides) {
    fixed::GuideModel<FixedEngine::kMaxGaussians> m;
    if (fixed::to_fixed_model(convert_model<double>(g), pd.cov_floor_m2, m) != fixed::LoadError::ok) return {};
    if (engine->add_guide(m) != Status::ok) return {};
  }
  const auto scalar = [](float v) { return S::from_double(static_cast<double>(v)); };
  const std::size_t n = checked < 0 ? inputs.size() : static_cast<std::size_t>(checked);
  std::vector<StepExpectedFixed> out;
  out.reserve(n);
  for (std::size_t k = 0; k < n && k < inputs.size(); ++k) {
    const StepInput& in = inputs[k];
    if ((in.flags & kResetBefore) != 0) engine->reset();
    engine->set_mode(in.mode);
    if ((in.flags & kSetPhasesBefore) != 0) {
      for (int g = 0; g < engine->guide_count(); ++g) engine->set_phase(g, scalar(in.phase[static_cast<std::size_t>(g)]));
    }
    FixedEngine::JointVector q, qd;
    for (int j = 0; j < kMaxDof; ++j) {
      q(j) = scalar(in.q_rad[static_cast<std::size_t>(j)]);
      qd(j) = scalar(in.qd_radps[static_cast<std::size_t>(j)]);
    }
    const FixedEngine::Output& o = engine->tick(q, qd);
    StepExpectedFixed e;
    for (int j = 0; j < kMaxDof; ++j) e.torque_raw[static_cast<std::size_t>(j)] = o.torque_nm(j).raw();
    for (int a = 0; a < 3; ++a) e.force_raw[static_cast<std::size_t>(a)] = o.force_n(a).raw();
    for (int g = 0; g < kMaxGuides; ++g) {
      e.phase_raw[static_cast<std::size_t>(g)] = o.phase[static_cast<std::size_t>(g)].raw();
      e.weight_raw[static_cast<std::size_t>(g)] = o.weight[static_cast<std::size_t>(g)].raw();
    }
    e.faults = o.faults.bits;
    out.push_back(e);
  }
  return out;
}

}  // namespace pvg::fwdata
