// Test support: flash images packed from the bundled guide set (both guides, or one)
// with the bundled URDF, as `pvg pack` would, and a SimConfig that runs them.
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "pvg/host/guide_set.hpp"
#include "pvg/host/image_writer.hpp"
#include "pvg/host/sim_session.hpp"

namespace pvg::test {

inline std::string bundled_urdf() { return std::string(PVG_DATA_DIR) + "/robots/panda_like.urdf"; }

// guide < 0: every guide of the set; else only that one.
inline std::vector<std::uint8_t> bundled_image(int guide = -1) {
  host::GuideSet set;
  EXPECT_EQ(host::read_guide_set(std::string(PVG_DATA_DIR) + "/guides/two_guides.json", set), "");
  if (guide >= 0) set.guides = {set.guides[static_cast<std::size_t>(guide)]};
  host::PackOptions o;
  o.sequence = 1;
  o.created_unix_s = 1'700'000'000;
  std::vector<std::uint8_t> img;
  EXPECT_EQ(host::build_image(set, host::RobotSource{bundled_urdf()}, o, img), "");
  return img;
}

inline host::SimConfig sim_config(GuideMode mode, int guide = -1) {
  host::SimConfig c;
  c.urdf_path = bundled_urdf();
  c.image = bundled_image(guide);
  c.mode = mode;
  return c;
}

}  // namespace pvg::test
