// The tick-input sequences the firmware images replay. Each is deterministic: the same
// robot and guides always give the same joint states.
#pragma once

#include "content.hpp"
#include "scenario.hpp"

namespace pvg::fwdata {

// The bundled set: a hand moving along guide 1, between guides 1 and 2 and away from
// both, in hard, soft and zero mode (with a mode change and non-finite inputs on the way).
Scenario bundled_script(const host::UrdfChain& robot, const Content& bundled, int content_index,
                        int ticks_per_segment);

// The arm held at the worst-case layout's pose (a ±0.2 mrad tremor), every cart set to
// mid phase ± 0.018 before each tick: every expf argument but the softmax maxima lands
// on a reduced-argument path, the soft factors on the subnormal one (the slowest).
Scenario worst_case_script(const WorstCaseLayout& layout,
                           int content_index, GuideMode mode, int ticks, bool absurd_angles);

// The hand moving along guide 1 of `content` and back, carts running free, hard mode;
// the scripted hand starts from, and is pulled towards, `start_pose`.
Scenario typical_script(const host::UrdfChain& robot, const Content& content, int content_index, int ticks,
                        const VecN<double, config::kMaxDof>& start_pose);

}  // namespace pvg::fwdata
