// Test support, compiled once (pvg_test_support): the bundled Panda-like arm, the bundled
// two-guide set precomputed for the core, and the arm's ready pose, loaded the way the
// host tools load them, once per test program.
#pragma once

#include <string>
#include <vector>

#include "data_dir.hpp"
#include "pvg/host/guide_set.hpp"
#include "pvg/host/urdf_chain.hpp"

namespace pvg::test {

const host::UrdfChain& bundled_robot();  // panda_link0 → panda_tcp
const std::vector<host::CoreGmr>& bundled_guides();  // host/data/guides/two_guides.json
VecN<double, config::kMaxDof> ready_pose();

}  // namespace pvg::test
