// Test support: guides trained from the bundled demonstrations (the pipeline of `pvg
// train`, with 8 Gaussians: cheaper to fit than BIC's 15–16 and as good in these
// episodes, docs/training.md), packed with the bundled URDF into flash
// images (both guides, or one) as `pvg pack` would, and a SimConfig that runs them.
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "pvg/host/guide_set.hpp"
#include "pvg/host/image_writer.hpp"
#include "pvg/host/sim_session.hpp"
#include "pvg/host/train/csv_reader.hpp"
#include "pvg/host/train/trainer.hpp"
#include "data_dir.hpp"

namespace pvg::test {

inline std::string bundled_urdf() { return pvg::test::data_path("robots/panda_like.urdf"); }

inline const host::GuideSet& trained_guides() {
  static const host::GuideSet set = [] {
    const auto demos = host::train::read_demonstrations({pvg::test::data_path("demos")});
    host::train::TrainOptions o;
    o.selection.fixed_gaussians = 8;
    o.threads = 1;
    host::GuideSet out = host::train::train_guides(demos, o).guides;
    EXPECT_EQ(out.guides.size(), 2u);
    return out;
  }();
  return set;
}

// guide < 0: every guide of the set; else only that one.
inline std::vector<std::uint8_t> bundled_image(int guide = -1) {
  host::GuideSet set = trained_guides();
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
