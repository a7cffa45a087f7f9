// Writes contents and scenarios as one C++ header of constexpr aggregates, with the
// plain types they use, for the firmware test images (no Eigen, nothing to construct).
#pragma once

#include <string>
#include <vector>

#include "scenario.hpp"

namespace pvg::fwdata {

std::string emit_header(const std::vector<Content>& contents, const std::vector<Scenario>& scenarios,
                        const std::string& generated_by);

}  // namespace pvg::fwdata
