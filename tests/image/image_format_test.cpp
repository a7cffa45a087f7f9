// The image bytes as documented, and core-level round trips: records → encode → load →
// the same floats, bit for bit; the loaded model re-encodes to the same bytes and
// configures a GuideEngine.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include "image_test_util.hpp"
#include "pvg/crypto/sha256.hpp"
#include "pvg/image/convert.hpp"
#include "pvg/image/encode.hpp"
#include "pvg/image/validate.hpp"
#include "support/synthetic_image.hpp"

namespace pvg::test {
namespace {

using image::Reason;

TEST(ImageFormat, HeaderBytesAreTheDocumentedOnes) {
  const SyntheticImage img = make_synthetic({.guides = 2, .gaussians = 3, .dof = 7, .sequence = 0x01020304,
                                             .created_unix_s = 0x1122334455667788ull});
  const std::vector<std::uint8_t> bytes = img.encode();
  ASSERT_FALSE(bytes.empty());
  const std::span<const std::uint8_t> b(bytes);
  EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + 4), "PVGI");
  EXPECT_EQ(get_le<std::uint16_t>(b, 4), 2);   // format version
  EXPECT_EQ(get_le<std::uint16_t>(b, 6), 64);  // header size
  EXPECT_EQ(get_le<std::uint32_t>(b, 8), bytes.size());
  EXPECT_EQ(get_le<std::uint32_t>(b, 12), 0u);  // flags
  EXPECT_EQ(bytes[16], 1);                       // binary32
  EXPECT_EQ(bytes[17], 2);                       // guides
  EXPECT_EQ(bytes[18], 3);                       // most Gaussians
  EXPECT_EQ(bytes[19], 7);                       // joints
  EXPECT_EQ(bytes[20], 0x04);                    // sequence, little-endian
  EXPECT_EQ(bytes[23], 0x01);
  EXPECT_EQ(get_le<std::uint64_t>(b, 24), 0x1122334455667788ull);
  // Section table: chain right after the header, params after it, guides up to the trailer.
  const std::uint32_t chain_size = 64 + 7 * 112;
  EXPECT_EQ(get_le<std::uint32_t>(b, 32), 64u);
  EXPECT_EQ(get_le<std::uint32_t>(b, 36), chain_size);
  EXPECT_EQ(get_le<std::uint32_t>(b, 40), 64u + chain_size);
  EXPECT_EQ(get_le<std::uint32_t>(b, 44), 100u);
  EXPECT_EQ(get_le<std::uint32_t>(b, 48), 64u + chain_size + 100u);
  EXPECT_EQ(get_le<std::uint32_t>(b, 52), 2u * (36 + 3 * 76));
  EXPECT_EQ(bytes.size(), 64u + chain_size + 100u + 2u * (36 + 3 * 76) + 32u);
  // Trailer: SHA-256 of everything before it.
  const crypto::Sha256Digest digest = crypto::sha256(b.first(bytes.size() - 32));
  EXPECT_TRUE(std::equal(digest.begin(), digest.end(), bytes.end() - 32));
  // A float field, little-endian binary32: the first joint's mass at chain + 64 + 60.
  EXPECT_EQ(get_le<std::uint32_t>(b, 64 + 64 + 60), float_bits(img.joints[0].link_mass_kg));
}

TEST(ImageFormat, RoundTripIsBitForBit) {
  const SyntheticImage img = make_synthetic();
  const std::vector<std::uint8_t> bytes = img.encode();
  image::ImageModel<DefaultLimits> model;
  const image::ImageCheck check = image::load_image<DefaultLimits>(bytes, model);
  ASSERT_TRUE(check.ok()) << describe(check.error);

  ASSERT_EQ(model.chain.dof, 7);
  const image::ChainHead head_back = image::chain_head_record(model.chain);
  EXPECT_EQ(std::memcmp(&head_back, &img.chain_head, sizeof head_back), 0);
  EXPECT_NE(model.chain.tool_rotation, Mat3<float>::Identity()) << "the synthetic tool frame is turned";
  for (int j = 0; j < 7; ++j) {
    const image::Joint back = image::joint_record(model.chain.joints[static_cast<std::size_t>(j)],
                                                  model.joint_limits.joints[static_cast<std::size_t>(j)]);
    EXPECT_EQ(std::memcmp(&back, &img.joints[static_cast<std::size_t>(j)], sizeof back), 0) << "joint " << j;
  }
  const image::Params params_back = image::params_record(model.params);
  EXPECT_EQ(std::memcmp(&params_back, &img.params, sizeof params_back), 0);
  ASSERT_EQ(model.guide_count, 2);
  for (int g = 0; g < 2; ++g) {
    const auto& guide = model.guides[static_cast<std::size_t>(g)];
    EXPECT_EQ(guide.id, img.heads[static_cast<std::size_t>(g)].id);
    EXPECT_STREQ(guide.name.data(), ("guide " + std::to_string(g + 1)).c_str());
    ASSERT_EQ(guide.gmr.count, 3);
    for (int e = 0; e < 3; ++e) {
      const image::Gaussian back = image::gaussian_record(guide.gmr.components[static_cast<std::size_t>(e)]);
      EXPECT_EQ(std::memcmp(&back, &img.gaussians[static_cast<std::size_t>(g)][static_cast<std::size_t>(e)],
                            sizeof back),
                0)
          << "guide " << g << " Gaussian " << e;
    }
  }
  EXPECT_EQ(model.header.sequence, img.sequence);
  EXPECT_EQ(model.header.created_unix_s, img.created_unix_s);
  EXPECT_EQ(check.digest, crypto::sha256(std::span<const std::uint8_t>(bytes).first(bytes.size() - 32)));
}

TEST(ImageFormat, LoadedModelReencodesToTheSameBytes) {
  const std::vector<std::uint8_t> bytes = make_synthetic({.guides = 3, .gaussians = 4, .dof = 7}).encode();
  image::ImageModel<DefaultLimits> model;
  ASSERT_TRUE(image::load_image<DefaultLimits>(bytes, model).ok());

  const SyntheticImage again = records_of(model);
  EXPECT_EQ(again.encode(), bytes);
}

TEST(ImageFormat, LoadedModelConfiguresTheEngineLikeTheModelsItCameFrom) {
  const SyntheticImage img = make_synthetic();
  const std::vector<std::uint8_t> bytes = img.encode();
  image::ImageModel<DefaultLimits> model;
  ASSERT_TRUE(image::load_image<DefaultLimits>(bytes, model).ok());

  GuideEngine<float, DefaultLimits> from_image;
  ASSERT_EQ(model.configure(from_image), Status::ok);
  EXPECT_EQ(from_image.guide_count(), 2);
  EXPECT_EQ(from_image.mode(), GuideMode::hard);

  // The same content handed to the engine straight from the records.
  GuideEngine<float, DefaultLimits> direct;
  ChainModel<float, DefaultLimits::kMaxDof> chain;
  chain.dof = 7;
  chain.tool_point_m = Vec3<float>(img.chain_head.tool_point_m[0], img.chain_head.tool_point_m[1],
                                   img.chain_head.tool_point_m[2]);
  chain.tool_rotation = image::detail::to_mat(img.chain_head.tool_rotation);
  chain.gravity_mps2 = Vec3<float>(img.chain_head.gravity_mps2[0], img.chain_head.gravity_mps2[1],
                                   img.chain_head.gravity_mps2[2]);
  for (int j = 0; j < 7; ++j) {
    chain.joints[static_cast<std::size_t>(j)] = image::joint_from_record(img.joints[static_cast<std::size_t>(j)]);
  }
  ASSERT_EQ(direct.configure(image::params_from_record(img.params), chain), Status::ok);
  for (const auto& rows : img.gaussians) {
    GmrModel<float, DefaultLimits::kMaxGaussians> m;
    m.count = static_cast<int>(rows.size());
    for (std::size_t e = 0; e < rows.size(); ++e) m.components[e] = image::gaussian_from_record(rows[e]);
    ASSERT_EQ(direct.add_guide(m), Status::ok);
  }

  GuideEngine<float, DefaultLimits>::JointVector q, qd;
  q << 0.1f, -0.4f, 0.05f, -2.2f, 0.0f, 1.9f, 0.8f;
  qd << 0.2f, 0.1f, -0.1f, 0.3f, 0.0f, -0.2f, 0.1f;
  for (int k = 0; k < 50; ++k) {
    const auto& a = from_image.tick(q, qd);
    const auto& b = direct.tick(q, qd);
    for (int i = 0; i < 7; ++i) ASSERT_EQ(float_bits(a.torque_nm(i)), float_bits(b.torque_nm(i))) << "tick " << k;
  }
  // And in double, converted once at load.
  GuideEngine<double, DefaultLimits> wide;
  ASSERT_EQ(model.configure(wide), Status::ok);
  EXPECT_EQ(wide.guide_count(), 2);
}

TEST(ImageFormat, AnImageAtTheLimitsIsExactlyTheLargestAccepted) {
  using L = DefaultLimits;
  const std::vector<std::uint8_t> full =
      make_synthetic({.guides = L::kMaxGuides, .gaussians = L::kMaxGaussians, .dof = L::kMaxDof}).encode();
  EXPECT_EQ(full.size(), image::max_image_bytes<L>(image::kFormatVersion));  // signed: tests/trust
  EXPECT_EQ(reason_of(full), Reason::ok);
}

TEST(ImageFormat, SmallerLimitsRefuseWhatTheDefaultsAccept) {
  const std::vector<std::uint8_t> bytes = make_synthetic({.guides = 3, .gaussians = 5, .dof = 7}).encode();
  using TwoGuides = Limits<2, 16, 7>;
  using FourGaussians = Limits<8, 4, 7>;
  using SixJoints = Limits<8, 16, 6>;
  using JustEnough = Limits<3, 5, 7>;
  EXPECT_EQ(image::check_image<TwoGuides>(bytes).error.reason, Reason::too_many_guides);
  EXPECT_EQ(image::check_image<FourGaussians>(bytes).error.reason, Reason::too_many_gaussians);
  EXPECT_EQ(image::check_image<SixJoints>(bytes).error.reason, Reason::too_many_joints);
  EXPECT_EQ(image::check_image<JustEnough>(bytes).error.reason, Reason::ok);
}

TEST(ImageReasons, NamesAreUniqueAndEveryCodeHasText) {
  std::set<std::string> names;
  std::set<int> codes;
  for (const Reason r : image::kAllReasons) {
    EXPECT_TRUE(names.insert(image::name(r)).second) << image::name(r);
    EXPECT_TRUE(codes.insert(static_cast<int>(r)).second) << image::name(r);
    EXPECT_STRNE(image::name(r), "unknown");
    EXPECT_STRNE(image::to_string(r), "unknown reason");
  }
}

TEST(ImageReasons, EveryCodeIsDocumentedWithItsNumber) {
  std::ifstream in(std::string(PVG_DOCS_DIR) + "/image-format.md");
  ASSERT_TRUE(in) << "docs/image-format.md missing";
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string doc = ss.str();
  for (const Reason r : image::kAllReasons) {
    // The reason table has rows "| <code> | `<name>` | ...".
    const std::string row = "| " + std::to_string(static_cast<int>(r)) + " | `" + image::name(r) + "` |";
    EXPECT_NE(doc.find(row), std::string::npos) << "no row " << row;
  }
}

// The condition-number test rests on these eigenvalues: compare with Eigen in double.
TEST(ImageRanges, JacobiEigenvaluesInFloatMatchEigenInDouble) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 500; ++trial) {
    // Random rotation (QR of a random matrix) times a spectrum with condition up to 1e6.
    Eigen::Matrix3d m;
    for (int i = 0; i < 9; ++i) m(i / 3, i % 3) = u(rng);
    const Eigen::Matrix3d rot = Eigen::HouseholderQR<Eigen::Matrix3d>(m).householderQ();
    const double scale = 1e-4 * std::pow(10.0, u(rng));
    const double kappa = std::pow(10.0, 3.0 * (u(rng) + 1.0));  // 1 .. 1e6
    const Eigen::Vector3d spectrum(scale, scale * std::sqrt(kappa), scale * kappa);
    Eigen::Matrix3d a = rot * spectrum.asDiagonal() * rot.transpose();
    a = 0.5 * (a + a.transpose()).eval();
    Mat3<float> f = a.cast<float>();
    f(1, 0) = f(0, 1);
    f(2, 0) = f(0, 2);
    f(2, 1) = f(1, 2);
    const auto lam = image::symmetric_eigenvalues(f);
    const Eigen::Vector3d ref = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(f.cast<double>()).eigenvalues();
    std::array<double, 3> got = {lam[0], lam[1], lam[2]};
    std::sort(got.begin(), got.end());
    // The largest to float precision; the smallest to what κ·eps allows.
    EXPECT_NEAR(got[2], ref(2), 1e-5 * ref(2)) << "trial " << trial;
    EXPECT_NEAR(got[0], ref(0), 4e-7 * ref(2) + 1e-4 * std::abs(ref(0))) << "trial " << trial;
  }
}

}  // namespace
}  // namespace pvg::test
