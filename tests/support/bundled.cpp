#include "bundled.hpp"
#include "data_dir.hpp"

#include <gtest/gtest.h>

#include "pvg/host/scripted_hand.hpp"

namespace pvg::test {

const char* data_dir() noexcept { return PVG_DATA_DIR; }

std::string data_path(const std::string& relative) { return std::string(data_dir()) + "/" + relative; }

const host::UrdfChain& bundled_robot() {
  static const host::UrdfChain chain = [] {
    host::UrdfChain c;
    host::UrdfError e;
    if (!host::load_urdf_chain(data_path("robots/panda_like.urdf"), "panda_link0", "panda_tcp", c, e)) {
      ADD_FAILURE() << e.message;
    }
    return c;
  }();
  return chain;
}

const std::vector<host::CoreGmr>& bundled_guides() {
  static const std::vector<host::CoreGmr> guides = [] {
    host::GuideSet set;
    EXPECT_EQ(host::read_guide_set(data_path("guides/two_guides.json"), set), "");
    std::vector<host::CoreGmr> out;
    for (const host::Guide& g : set.guides) {
      host::CoreGmr m;
      EXPECT_EQ(host::precompute_gmr(g.gmm, m), "");
      out.push_back(m);
    }
    return out;
  }();
  return guides;
}

VecN<double, config::kMaxDof> ready_pose() { return host::panda_ready_pose(); }

}  // namespace pvg::test
