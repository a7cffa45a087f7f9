// Recordings start and end with the hand at rest: the person holds still before moving
// off and after arriving. Left in, those stretches take a varying share of each
// demonstration's phase (s = normalised time), so the guide's mean path barely moves over
// its first and last few per cent and a Gaussian fitted there wiggles — a cart can stall
// on it. Training therefore cuts each end down to the last (first) sample still within
// a radius of the resting point, which keeps a motion that starts slowly but drops the
// time spent not moving.
#pragma once

#include <cstddef>

#include "pvg/host/train/demonstration.hpp"

namespace pvg::host::train {

struct StillTrim {
  std::size_t first = 0;  // first sample kept
  std::size_t last = 0;   // last sample kept (inclusive)
  double trimmed_start_s = 0, trimmed_end_s = 0;
};

// The samples of `demo` to keep. radius_m ≤ 0 keeps everything. The resting point of
// each end is its first (last) sample; at least two samples are always kept.
StillTrim find_still_ends(const Demonstration& demo, double radius_m);

// A copy of `demo` holding only the kept samples.
Demonstration trimmed(const Demonstration& demo, const StillTrim& trim);

}  // namespace pvg::host::train
