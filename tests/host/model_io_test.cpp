// Guide-set JSON, the GMR precompute checks and the URDF loader: good input loads,
// bad input is refused with a message naming the place, and nothing is lost.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "pvg/host/atomic_write.hpp"
#include "pvg/host/guide_set.hpp"
#include "pvg/host/urdf_chain.hpp"
#include "random_gmm.hpp"
#include "data_dir.hpp"

namespace pvg::host {
namespace {

namespace fs = std::filesystem;

class TempDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("pvg_model_io_" + std::to_string(::getpid()) + "_" +
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  std::string file(const std::string& name, const std::string& text) const {
    const auto p = (dir / name).string();
    std::ofstream(p) << text;
    return p;
  }
  fs::path dir;
};

using GuideSetIo = TempDir;

TEST_F(GuideSetIo, RoundTripKeepsEveryValue) {
  std::mt19937_64 rng(11);
  GuideSet set;
  for (int n = 0; n < 3; ++n) set.guides.push_back({n + 1, "guide " + std::to_string(n), test::random_gmm(rng, 2 + n)});
  const auto path = (dir / "set.json").string();
  ASSERT_EQ(write_guide_set(path, set), "");
  GuideSet back;
  ASSERT_EQ(read_guide_set(path, back), "");
  ASSERT_EQ(back.guides.size(), set.guides.size());
  for (std::size_t n = 0; n < set.guides.size(); ++n) {
    EXPECT_EQ(back.guides[n].id, set.guides[n].id);
    EXPECT_EQ(back.guides[n].name, set.guides[n].name);
    ASSERT_EQ(back.guides[n].gmm.components.size(), set.guides[n].gmm.components.size());
    for (std::size_t e = 0; e < set.guides[n].gmm.components.size(); ++e) {
      EXPECT_EQ(back.guides[n].gmm.components[e].prior, set.guides[n].gmm.components[e].prior);
      EXPECT_EQ(back.guides[n].gmm.components[e].mean, set.guides[n].gmm.components[e].mean);
      EXPECT_EQ(back.guides[n].gmm.components[e].covariance, set.guides[n].gmm.components[e].covariance);
    }
  }
}

TEST_F(GuideSetIo, BadFieldsAreNamedByTheirPath) {
  const std::string head = R"({"format": "pvg-guide-set", "version": 1, "guides": [{"id": 1, "gaussians": [)";
  const std::string good_cov = R"([[0.01,0,0,0],[0,0.0001,0,0],[0,0,0.0001,0],[0,0,0,0.0001]])";
  const auto gauss = [&](const std::string& prior, const std::string& mean, const std::string& cov) {
    return R"({"prior": )" + prior + R"(, "mean": )" + mean + R"(, "covariance": )" + cov + "}";
  };
  struct Case {
    std::string text, expected;
  };
  const std::vector<Case> cases = {
      {"{", "not valid JSON"},
      {R"({"format": "other", "version": 1, "guides": []})", "/format: expected"},
      {R"({"format": "pvg-guide-set", "version": 9, "guides": []})", "/version: this pvg reads version 1"},
      {head + gauss("\"x\"", "[0,0,0,0]", good_cov) + "]}]}", "/guides/0/gaussians/0/prior: expected a number"},
      {head + gauss("1", "[0,0,0]", good_cov) + "]}]}", "/guides/0/gaussians/0/mean: expected an array of 4"},
      {head + gauss("1", "[0,0,0,0]", "[[1]]") + "]}]}", "/guides/0/gaussians/0/covariance: expected 4 rows"},
      {head + gauss("0.5", "[0,0,0,0]", good_cov) + "]}]}", "/guides/0: priors sum to 0.5"},
      {head + gauss("1", "[0,0,0,0]", R"([[0.01,0,0,0],[0,-1,0,0],[0,0,0.0001,0],[0,0,0,0.0001]])") + "]}]}",
       "/guides/0: Gaussian 0: conditional covariance is not positive definite"},
      // What nlohmann::json throws on or takes silently (issue 15): named by JSON pointer.
      {head + gauss("1e400", "[0,0,0,0]", good_cov) + "]}]}",
       "/guides/0/gaussians/0/prior: not valid JSON (byte 92): number overflow parsing '1e400'"},
      {R"({"format": 7, "version": 1, "guides": []})", "in.json: /format: expected a string"},
      {R"({"format": "pvg-guide-set", "version": 4294967297, "guides": []})",
       "/version: this pvg reads version 1, not 4294967297"},
      {R"({"format": "pvg-guide-set", "version": 1, "guides": [{"id": 4294967303, "gaussians": []}]})",
       "/guides/0/id: 4294967303 is outside 0..65535"},
      {R"({"format": "pvg-guide-set", "version": 1, "guides": [{"id": 1.5, "gaussians": []}]})",
       "/guides/0/id: 1.5 is not a whole number in 0..65535"},
      {R"({"format": "pvg-guide-set", "format": "pvg-guide-set", "version": 1, "guides": []})",
       "/format: key \"format\" appears twice"},
      {R"({"format": "pvg-guide-set", "version": 1, "guides": [], "extra": 1})", "/extra: unknown field"},
      {R"({"format": "pvg-guide-set", "version": 1, "guides": [{"id": 1, "name": "\xff", "gaussians": []}]})",
       "not valid JSON"},
      {std::string(100, '[') + std::string(100, ']'), "/0/0/0/0"},
      {head + gauss("1", "[0,0,0,0]", R"([[0.01,0,0,0],[0,1,0,0],[0,0,1e-8,0],[0,0,0,1]])") + "]}]}",
       "condition number"},
  };
  for (const auto& c : cases) {
    GuideSet out;
    const std::string err = parse_guide_set(c.text, "in.json", out);
    EXPECT_NE(err.find(c.expected), std::string::npos) << "got: " << err;
    EXPECT_EQ(err.rfind("in.json: ", 0), 0u) << err;
  }
}

TEST_F(GuideSetIo, TooManyGaussiansForTheCoreIsRefusedNamingTheLimit) {
  std::mt19937_64 rng(12);
  CoreGmr m;
  const std::string err = precompute_gmr(test::random_gmm(rng, config::kMaxGaussians + 1), m);
  EXPECT_NE(err.find("PVG_MAX_GAUSSIANS"), std::string::npos) << err;
}

TEST_F(GuideSetIo, AFailedWriteLeavesThePreviousFileWhole) {
  const auto path = (dir / "set.json").string();
  ASSERT_EQ(write_file_atomically(path, "previous"), "");
  fs::permissions(dir, fs::perms::owner_read | fs::perms::owner_exec);  // no new files here
  const bool root = ::geteuid() == 0;  // root ignores directory permissions
  const std::string err = write_file_atomically(path, "next");
  fs::permissions(dir, fs::perms::owner_all);
  if (!root) {
    EXPECT_NE(err, "");
  }
  std::string text, read_err;
  ASSERT_TRUE(read_file(path, text, read_err));
  EXPECT_TRUE(text == "previous" || (root && text == "next"));
  // A target that is a directory cannot be replaced: the error names it, nothing changes.
  fs::create_directories(dir / "taken");
  EXPECT_NE(write_file_atomically((dir / "taken").string(), "x").find("taken"), std::string::npos);
  EXPECT_TRUE(fs::is_directory(dir / "taken"));
  for (const auto& entry : fs::directory_iterator(dir)) {
    EXPECT_EQ(entry.path().string().find(".pvg-tmp"), std::string::npos) << "temporary left behind";
  }
}

using UrdfLoad = TempDir;

TEST_F(UrdfLoad, BundledArmHasSevenJointsAndTheToolPoint) {
  UrdfChain c;
  UrdfError e;
  ASSERT_TRUE(load_urdf_chain(pvg::test::data_path("robots/panda_like.urdf"), "panda_link0", "panda_tcp", c, e))
      << e.message;
  EXPECT_EQ(c.chain.dof, 7);
  EXPECT_NEAR(c.chain.tool_point_m.z(), 0.107 + 0.1034, 1e-12);
  ASSERT_EQ(c.joints.size(), 7u);
  EXPECT_EQ(c.joints[3].name, "panda_joint4");
  // The hand's mass is carried by link 7.
  EXPECT_NEAR(c.chain.joints[6].link_mass_kg, 0.735522 + 0.73, 1e-9);
}

TEST_F(UrdfLoad, ErrorsNameTheFileAndTheElement) {
  UrdfChain c;
  UrdfError e;
  EXPECT_FALSE(load_urdf_chain((dir / "missing.urdf").string(), "a", "b", c, e));
  EXPECT_NE(e.message.find("missing.urdf"), std::string::npos);
  const std::string arm = pvg::test::data_path("robots/panda_like.urdf");
  EXPECT_FALSE(load_urdf_chain(arm, "panda_link0", "no_such_link", c, e));
  EXPECT_NE(e.message.find("no_such_link"), std::string::npos);
  EXPECT_FALSE(load_urdf_chain(arm, "panda_link3", "panda_link1", c, e));
  EXPECT_NE(e.message.find("does not descend"), std::string::npos);
  const auto prismatic = file("p.urdf", R"(<robot name="r"><link name="a"/><link name="b"/>
    <joint name="slide" type="prismatic"><parent link="a"/><child link="b"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="1" effort="1" velocity="1"/></joint></robot>)");
  EXPECT_FALSE(load_urdf_chain(prismatic, "a", "b", c, e));
  EXPECT_NE(e.message.find("'slide' is neither revolute nor fixed"), std::string::npos) << e.message;
}

}  // namespace
}  // namespace pvg::host
