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

// The hand held at the worst-case layout's point (tiny joint motion), every cart set to
// about mid phase before each tick: every exp argument lands in expf's slow range.
Scenario worst_case_script(const host::UrdfChain& robot, const WorstCaseLayout& layout,
                           int content_index, GuideMode mode, int ticks, bool absurd_angles);

// The hand moving along guide 1 of `content` and back, carts running free, hard mode.
Scenario typical_script(const host::UrdfChain& robot, const Content& content, int content_index, int ticks);

}  // namespace pvg::fwdata
