// One recorded demonstration: time stamps and tool positions in the robot's base frame.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace pvg::host::train {

struct Demonstration {
  std::string name;     // file stem, or "<stem>[<label>]" for a file with a demo column
  std::string source;   // the file it came from
  int first_line = 0;   // line of its first sample in that file (1-based)
  std::vector<double> time_s;                 // strictly increasing [s]
  std::vector<Eigen::Vector3d> position_m;    // tool point (x, y, z) [m]
};

struct DemoSet {
  std::vector<Demonstration> demos;
  std::vector<std::string> notes;  // things ignored on the way in (extra columns), one per file
};

}  // namespace pvg::host::train
