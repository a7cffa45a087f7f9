// The seam between tick test data and the engine: the content (robot, parameters,
// guides) of the tick-level images (selftest, timing) is compiled in from the generated
// aggregates of pvg-fwdata, so that the synthetic worst-case set (8 × 16, beyond what a
// trained set gives) can be timed; the app test boots from a real packed image in the
// image flash instead (images/app). With PVG_CORE_FIXED (the Cortex-M3 board) the engine
// is the fixed-point one, loaded through the core's fixed-point loader.
#pragma once

#include "pvg/fixed/engine.hpp"
#include "pvg/guide/engine.hpp"
#include "pvg_fwdata.hpp"

namespace pvg::image_test {

#if PVG_CORE_FIXED
using Engine = GuideEngine<fixed::Scalar>;
inline constexpr const char* kEngineName = "GuideEngine<fixed::Scalar>";
#else
using Engine = GuideEngine<float>;
inline constexpr const char* kEngineName = "GuideEngine<float>";
#endif

static_assert(fwdata::kMaxGuides == Engine::kMaxGuides && fwdata::kMaxGaussians == Engine::kMaxGaussians &&
                  fwdata::kMaxDof == Engine::kMaxDof,
              "the tick data was generated for other limits than this build's");

// The generated parameters and guide as the core's types. A model is filled in place: it
// is too large to pass around on a small stack.
ControllerParams<float> params_of(const fwdata::Params& in) noexcept;
void model_of(const fwdata::Guide& in, GmrModel<float, Engine::kMaxGaussians>& out) noexcept;

// configure(params, chain), then add_guide() for each guide in order. Returns the
// first status that is not ok.
Status configure_engine(Engine& engine, const fwdata::Content& content) noexcept;

// The per-step set-up of the replay rule (reset, mode, phases) and the joint state.
void prepare_step(Engine& engine, const fwdata::Input& in, bool honour_reset) noexcept;
Engine::JointVector joint_positions(const fwdata::Input& in) noexcept;
Engine::JointVector joint_velocities(const fwdata::Input& in) noexcept;

}  // namespace pvg::image_test
