// The board's index of an image (image/index.hpp): what the validator loads into it, the
// guides read back from the image's bytes bit for bit, refused when those bytes changed,
// and the engine configured from it exactly as from the whole model.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "image_test_util.hpp"
#include "pvg/image/convert.hpp"
#include "pvg/image/index.hpp"
#include "pvg/image/validate.hpp"
#include "support/synthetic_image.hpp"

namespace pvg::test {
namespace {

using L = DefaultLimits;

// The index is the model without its Gaussians: at the default limits (8 × 16 × 7) under a
// sixth of it.
static_assert(6 * sizeof(image::ImageIndex<L>) < sizeof(image::ImageModel<L>));

struct Loaded {
  std::vector<std::uint8_t> bytes;
  image::ImageModel<L> model;
  image::ImageIndex<L> index;
};

Loaded load(const SyntheticSpec& spec) {
  Loaded l;
  l.bytes = make_synthetic(spec).encode();
  EXPECT_TRUE(image::load_image<L>(l.bytes, l.model).ok());
  EXPECT_TRUE(image::load_image<L>(image::SpanSource(l.bytes), l.index).ok());
  return l;
}

// For types without padding (floats, Eigen's fixed-size floats).
bool same_bytes(const auto& a, const auto& b) { return std::memcmp(&a, &b, sizeof(a)) == 0; }

// A struct with padding compared by its wire record (the padding's bytes are indeterminate).
template <wire::Record R>
std::vector<std::uint8_t> record_bytes(const R& r) {
  std::vector<std::uint8_t> out(wire::size_of<R>());
  EXPECT_TRUE(wire::encode(r, std::span<std::uint8_t>(out)));
  return out;
}

TEST(ImageIndex, HoldsTheModelsHeaderRobotAndParamsAndWhereEachGuideIs) {
  const Loaded l = load({.guides = 3, .gaussians = 4, .dof = 7, .sequence = 12});
  const auto& m = l.model;
  const auto& x = l.index;
  EXPECT_EQ(x.header.sequence, 12u);
  EXPECT_EQ(x.header.total_size, m.header.total_size);
  EXPECT_EQ(x.guide_count, 3);
  EXPECT_EQ(x.chain.dof, 7);
  for (int j = 0; j < 7; ++j) {
    const auto k = static_cast<std::size_t>(j);
    EXPECT_EQ(record_bytes(image::joint_record(x.chain.joints[k], x.joint_limits.joints[k], x.drives.drives[k])),
              record_bytes(image::joint_record(m.chain.joints[k], m.joint_limits.joints[k], m.drives.drives[k])))
        << "joint " << j;
  }
  EXPECT_TRUE(same_bytes(x.chain.tool_point_m, m.chain.tool_point_m));
  EXPECT_EQ(record_bytes(image::params_record(x.params)), record_bytes(image::params_record(m.params)));
  // Each guide's record, back to back from the guides section.
  std::uint32_t at = m.header.sections[static_cast<std::size_t>(image::Section::guides)].offset;
  for (int n = 0; n < 3; ++n) {
    const auto& g = x.guides[static_cast<std::size_t>(n)];
    EXPECT_EQ(g.id, m.guides[static_cast<std::size_t>(n)].id);
    EXPECT_EQ(g.gaussian_count, 4);
    EXPECT_EQ(g.record_offset, at) << "guide " << n;
    at += static_cast<std::uint32_t>(image::guide_record_bytes(4));
    EXPECT_EQ(x.find_guide(g.id), n);
  }
  EXPECT_EQ(x.find_guide(0xBEEF), -1);
}

TEST(ImageIndex, ReadsEachGuideBackAsTheModelHoldsItBitForBit) {
  const Loaded l = load({.guides = 4, .gaussians = 5, .dof = 7});
  const image::SpanSource src(l.bytes);
  for (int n = 0; n < 4; ++n) {
    GmrModel<float, L::kMaxGaussians> g;
    ASSERT_TRUE(image::read_guide(src, l.index, n, g)) << "guide " << n;
    const auto& want = l.model.guides[static_cast<std::size_t>(n)].gmr;
    ASSERT_EQ(g.count, want.count);
    for (int e = 0; e < g.count; ++e) {
      EXPECT_TRUE(same_bytes(g.components[static_cast<std::size_t>(e)], want.components[static_cast<std::size_t>(e)]))
          << "guide " << n << ", Gaussian " << e;
    }
  }
}

TEST(ImageIndex, RefusesAGuideWhoseBytesChangedOrCannotBeRead) {
  const Loaded l = load({.guides = 2, .gaussians = 3, .dof = 7});
  GmrModel<float, L::kMaxGaussians> g;
  EXPECT_FALSE(image::read_guide(image::SpanSource(l.bytes), l.index, 2, g));   // no guide 2
  EXPECT_FALSE(image::read_guide(image::SpanSource(l.bytes), l.index, -1, g));
  const std::uint32_t head = l.index.guides[1].record_offset;
  {  // another id in guide 1's head
    std::vector<std::uint8_t> changed = l.bytes;
    changed[head] ^= 0x01;
    EXPECT_TRUE(image::read_guide(image::SpanSource(changed), l.index, 0, g));
    EXPECT_FALSE(image::read_guide(image::SpanSource(changed), l.index, 1, g));
  }
  {  // another Gaussian count
    std::vector<std::uint8_t> changed = l.bytes;
    changed[head + 2] = 2;
    EXPECT_FALSE(image::read_guide(image::SpanSource(changed), l.index, 1, g));
  }
  {  // the image cut inside guide 1's last Gaussian
    const std::span<const std::uint8_t> cut(l.bytes.data(), head + image::guide_record_bytes(3) - 1);
    EXPECT_FALSE(image::read_guide(image::SpanSource(cut), l.index, 1, g));
  }
}

template <typename S>
void expect_index_ticks_as_model(const Loaded& l) {
  GuideEngine<S, L> from_model, from_index;
  ASSERT_EQ(l.model.configure(from_model), Status::ok);
  ASSERT_EQ(l.index.configure(from_index, image::SpanSource(l.bytes)), Status::ok);
  ASSERT_EQ(from_index.guide_count(), l.model.guide_count);
  expect_same_ticks(from_model, from_index);
}

TEST(ImageIndex, ConfiguresTheEngineAsTheWholeModelDoes) {
  const Loaded l = load({.guides = 3, .gaussians = 4, .dof = 7});
  expect_index_ticks_as_model<float>(l);
  expect_index_ticks_as_model<double>(l);
  expect_index_ticks_as_model<fixed::Scalar>(l);
}

TEST(ImageIndex, AConfigureFromChangedBytesIsRefusedAsUnreadable) {
  const Loaded l = load({.guides = 2, .gaussians = 3, .dof = 7});
  std::vector<std::uint8_t> changed = l.bytes;
  changed[l.index.guides[1].record_offset] ^= 0x01;  // guide 1's id
  GuideEngine<float, L> engine;
  EXPECT_EQ(l.index.configure(engine, image::SpanSource(changed)), Status::model_unreadable);
  GuideEngine<fixed::Scalar, L> fixed_engine;
  EXPECT_EQ(l.index.configure(fixed_engine, image::SpanSource(changed)), Status::model_unreadable);
}

}  // namespace
}  // namespace pvg::test
