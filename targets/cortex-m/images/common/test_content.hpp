// The seam between test data and the engine. Today the content (robot, parameters,
// guides) is compiled in from the generated aggregates of pvg-fwdata. When the flash
// image format lands, configure_engine() gives way to: validate the packed image linked
// into the test image, load it into the static runtime model, configure the engine from
// that — and only this file and its .cpp change; the scenarios and checks stay.
#pragma once

#include "pvg/guide/engine.hpp"
#include "pvg_fwdata.hpp"

namespace pvg::image_test {

using Engine = GuideEngine<float>;

static_assert(fwdata::kMaxGuides == Engine::kMaxGuides && fwdata::kMaxGaussians == Engine::kMaxGaussians &&
                  fwdata::kMaxDof == Engine::kMaxDof,
              "the tick data was generated for other limits than this build's");

// configure(params, chain), then add_guide() for each guide in order. Returns the
// first status that is not ok.
Status configure_engine(Engine& engine, const fwdata::Content& content) noexcept;

// The per-step set-up of the replay rule (reset, mode, phases) and the joint state.
void prepare_step(Engine& engine, const fwdata::Input& in, bool honour_reset) noexcept;
Engine::JointVector joint_positions(const fwdata::Input& in) noexcept;
Engine::JointVector joint_velocities(const fwdata::Input& in) noexcept;

}  // namespace pvg::image_test
