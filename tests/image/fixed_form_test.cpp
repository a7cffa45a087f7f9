// The fixed-point form of an image (image/fixed_form.hpp): its words are the fixed-point
// loader's (fixed/load.hpp) to the bit, a fixed-point engine configured from them ticks
// exactly as one configured by converting the float values, a hot swap's guide loads from
// it, and a board that needs it refuses an image without it. The validator's refusals of
// a bad form are cases of image_reasons_test.cpp.
#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <vector>

#include "image_test_util.hpp"
#include "pvg/fixed/load.hpp"
#include "pvg/image/fixed_form.hpp"
#include "pvg/image/index.hpp"
#include "pvg/image/validate.hpp"
#include "support/synthetic_image.hpp"

namespace pvg::test {
namespace {

using L = DefaultLimits;

struct Loaded {
  std::vector<std::uint8_t> plain;  // the same image without the form
  std::vector<std::uint8_t> bytes;
  std::unique_ptr<image::ImageModel<L>> model = std::make_unique<image::ImageModel<L>>();
  image::ImageIndex<L> index;
};

Loaded load(const SyntheticSpec& spec) {
  Loaded l;
  SyntheticImage img = make_synthetic(spec);
  l.plain = img.encode();
  add_fixed_form(img);
  EXPECT_FALSE(img.fixed_form.empty());
  l.bytes = img.encode();
  EXPECT_TRUE(image::load_image<L>(l.bytes, *l.model).ok());
  const image::ImageCheck c = image::load_image<L>(image::SpanSource(l.bytes), l.index);
  EXPECT_TRUE(c.ok()) << image::name(c.error.reason) << " at " << c.error.offset;
  return l;
}

template <wire::Record R>
std::vector<std::uint8_t> record_bytes(const R& r) {
  std::vector<std::uint8_t> out(wire::size_of<R>());
  EXPECT_TRUE(wire::encode(r, std::span<std::uint8_t>(out)));
  return out;
}

TEST(FixedForm, FollowsTheGuidesAndLeavesTheFloatImageAsItWas) {
  const Loaded l = load({.guides = 3, .gaussians = 4, .dof = 7});
  const image::Header& h = l.index.header;
  EXPECT_EQ(h.flags, image::kFlagFixedForm);
  EXPECT_EQ(l.bytes.size(), l.plain.size() + image::fixed_setup_bytes(7) + 3 * image::fixed_guide_bytes(4));
  const image::SectionEntry& guides = h.sections[static_cast<std::size_t>(image::Section::guides)];
  EXPECT_EQ(l.index.fixed_form_offset, guides.offset + guides.size);
  // Every float section is the plain image's, byte for byte.
  const std::size_t end = guides.offset + guides.size;
  EXPECT_TRUE(std::equal(l.bytes.begin() + image::kHeaderBytes, l.bytes.begin() + static_cast<std::ptrdiff_t>(end),
                         l.plain.begin() + image::kHeaderBytes));
  EXPECT_TRUE(image::check_image<L>(l.plain).ok());
}

TEST(FixedForm, HoldsTheLoadersWordsBitForBit) {
  const Loaded l = load({.guides = 3, .gaussians = 5, .dof = 7});
  const image::SpanSource src(l.bytes);
  fixed::Params p;
  fixed::Chain<L::kMaxDof> c;
  ASSERT_TRUE(image::read_fixed_setup(src, l.index, p, c));

  const ControllerParams<double> pd = convert_params<double>(l.model->params);
  fixed::Params want_p;
  ASSERT_EQ(fixed::to_fixed_params(pd, want_p), fixed::LoadError::ok);
  EXPECT_EQ(record_bytes(image::fixed_params_record(p)), record_bytes(image::fixed_params_record(want_p)));
  EXPECT_EQ(p.tick_rate_hz, want_p.tick_rate_hz);
  EXPECT_EQ(p.default_mode, want_p.default_mode);
  fixed::Chain<L::kMaxDof> want_c;
  ASSERT_EQ(fixed::to_fixed_chain(convert_chain<double>(l.model->chain), want_c), fixed::LoadError::ok);
  EXPECT_EQ(c.dof, 7);
  EXPECT_EQ(record_bytes(image::fixed_chain_head_record(c.kinematics)),
            record_bytes(image::fixed_chain_head_record(want_c.kinematics)));
  EXPECT_EQ(record_bytes(image::fixed_chain_head_record(c.dynamics)),
            record_bytes(image::fixed_chain_head_record(want_c.dynamics)));
  for (int j = 0; j < 7; ++j) {
    const auto k = static_cast<std::size_t>(j);
    EXPECT_EQ(record_bytes(image::fixed_joint_record(c.kinematics.joints[k])),
              record_bytes(image::fixed_joint_record(want_c.kinematics.joints[k])))
        << "joint " << j;
    EXPECT_EQ(record_bytes(image::fixed_joint_record(c.dynamics.joints[k])),
              record_bytes(image::fixed_joint_record(want_c.dynamics.joints[k])))
        << "joint " << j;
  }
  for (int n = 0; n < 3; ++n) {
    fixed::GuideModel<L::kMaxGaussians> got, want;
    ASSERT_TRUE(image::read_fixed_guide(src, l.index, n, got));
    ASSERT_EQ(fixed::to_fixed_model(convert_model<double>(l.model->guides[static_cast<std::size_t>(n)].gmr),
                                    pd.cov_floor_m2, want),
              fixed::LoadError::ok);
    EXPECT_EQ(got.count, want.count);
    EXPECT_EQ(got.cov_scale, want.cov_scale);
    for (int e = 0; e < want.count; ++e) {
      const auto k = static_cast<std::size_t>(e);
      EXPECT_EQ(record_bytes(image::fixed_gaussian_record(got.components[k])),
                record_bytes(image::fixed_gaussian_record(want.components[k])))
          << "guide " << n << ", Gaussian " << e;
    }
  }
  // Out of range, or a form whose head no longer names the guide.
  fixed::GuideModel<L::kMaxGaussians> g;
  EXPECT_FALSE(image::read_fixed_guide(src, l.index, 3, g));
  std::vector<std::uint8_t> changed = l.bytes;
  changed[l.index.guides[1].fixed_record_offset] ^= 0x01;
  EXPECT_FALSE(image::read_fixed_guide(image::SpanSource(changed), l.index, 1, g));
}

TEST(FixedForm, AFixedPointEngineFromItTicksAsOneFromTheConversion) {
  const Loaded l = load({.guides = 4, .gaussians = 6, .dof = 7});
  auto from_form = std::make_unique<GuideEngine<fixed::Scalar, L>>();
  auto converted = std::make_unique<GuideEngine<fixed::Scalar, L>>();
  ASSERT_EQ(l.index.configure(*from_form, image::SpanSource(l.bytes)), Status::ok);
  ASSERT_EQ(l.model->configure(*converted), Status::ok);  // the whole model converts its floats
  ASSERT_EQ(from_form->guide_count(), 4);
  expect_same_ticks(*from_form, *converted);
  // A float engine takes the floats, form or not.
  image::ImageIndex<L> plain_index;
  ASSERT_TRUE(image::load_image<L>(image::SpanSource(l.plain), plain_index).ok());
  auto with_form = std::make_unique<GuideEngine<float, L>>();
  auto without = std::make_unique<GuideEngine<float, L>>();
  ASSERT_EQ(l.index.configure(*with_form, image::SpanSource(l.bytes)), Status::ok);
  ASSERT_EQ(plain_index.configure(*without, image::SpanSource(l.plain)), Status::ok);
  expect_same_ticks(*with_form, *without);
  // A form whose guide head changed after validation does not configure.
  std::vector<std::uint8_t> changed = l.bytes;
  changed[l.index.guides[2].fixed_record_offset + 2] ^= 0x01;  // its Gaussian count
  EXPECT_EQ(l.index.configure(*from_form, image::SpanSource(changed)), Status::model_unreadable);
}

TEST(FixedForm, AHotSwapsGuideLoadsFromItAsFromTheConversion) {
  const Loaded l = load({.guides = 2, .gaussians = 3, .dof = 7});
  for (int n = 0; n < 2; ++n) {
    using Model = GuideEngine<fixed::Scalar, L>::Model;
    Model from_form, converted;
    ASSERT_EQ((image::load_engine_guide<fixed::Scalar, L>(image::SpanSource(l.bytes), l.index, n, from_form)), Status::ok);
    ASSERT_EQ((image::compile_guide<fixed::Scalar, L>(l.model->guides[static_cast<std::size_t>(n)].gmr, l.model->params,
                                                       converted)),
              Status::ok);
    ASSERT_EQ(from_form.count, converted.count);
    EXPECT_EQ(from_form.cov_scale, converted.cov_scale);
    for (int e = 0; e < converted.count; ++e) {
      const auto k = static_cast<std::size_t>(e);
      EXPECT_EQ(record_bytes(image::fixed_gaussian_record(from_form.components[k])),
                record_bytes(image::fixed_gaussian_record(converted.components[k])));
    }
  }
}

TEST(FixedForm, ABoardThatNeedsItRefusesAnImageWithoutIt) {
  const Loaded l = load({.guides = 2, .gaussians = 3, .dof = 7});
  image::ImagePolicy needs;
  needs.require_fixed_form = true;
  const image::ImageCheck without = image::check_image<L>(l.plain, image::LengthRule::exact, needs);
  EXPECT_EQ(without.error.reason, image::Reason::fixed_form_missing);
  EXPECT_EQ(without.error.offset, wire::offset_of(&image::Header::flags));
  EXPECT_TRUE(image::check_image<L>(l.bytes, image::LengthRule::exact, needs).ok());
  // A firmware from before the flag would refuse the form as an unknown flag; this one
  // refuses any other bit still.
  std::vector<std::uint8_t> other = l.bytes;
  other[wire::offset_of(&image::Header::flags)] |= 0x02;
  reseal(other);
  EXPECT_EQ(image::check_image<L>(other).error.reason, image::Reason::unknown_flags);
}

// A float board's build (PVG_FIXED_FORM_CHECK=0, the M4F) checks where the form is, not its
// words, and keeps no offset of it: nothing there reads it.
TEST(FixedForm, AFloatBoardsValidatorChecksOnlyWhereTheFormIs) {
  const Loaded l = load({.guides = 2, .gaussians = 3, .dof = 7});
  using Unchecked = image::detail::Validator<L, image::SpanSource, false>;
  const image::ImagePolicy policy;
  std::vector<std::uint8_t> wrong = l.bytes;  // a word of guide 0's first Gaussian off
  wrong[l.index.guides[0].fixed_record_offset + image::kFixedGuideHeadBytes + 16] ^= 0x40;
  reseal(wrong);
  EXPECT_EQ(image::check_image<L>(wrong).error.reason, image::Reason::fixed_form_mismatch);
  image::ImageIndex<L> index;
  const image::SpanSource wrong_src(wrong);
  const image::ImageCheck c = Unchecked(wrong_src, image::LengthRule::exact, &index, policy).run();
  EXPECT_TRUE(c.ok()) << image::name(c.error.reason);
  EXPECT_FALSE(index.has_fixed_form());  // so a fixed-point engine there converts the floats
  EXPECT_EQ(index.guides[0].fixed_record_offset, 0u);
  // Where it is stays checked: a form cut short.
  SyntheticImage img = make_synthetic({.guides = 2, .gaussians = 3, .dof = 7});
  add_fixed_form(img);
  img.fixed_form.resize(img.fixed_form.size() - 4);
  const std::vector<std::uint8_t> cut = img.encode();
  const image::SpanSource cut_src(cut);
  EXPECT_EQ(Unchecked(cut_src, image::LengthRule::exact, nullptr, policy).run().error.reason,
            image::Reason::fixed_form_layout);
}

// An index loaded again (the boot's storage, reused by an update's commit) keeps nothing
// of the form of the image it held before.
TEST(FixedForm, AnIndexLoadedAgainKeepsNoFormOfThePreviousImage) {
  Loaded l = load({.guides = 2, .gaussians = 3, .dof = 7});
  ASSERT_TRUE(l.index.has_fixed_form());
  ASSERT_TRUE(image::load_image<L>(image::SpanSource(l.plain), l.index).ok());
  EXPECT_FALSE(l.index.has_fixed_form());
  for (const auto& g : l.index.guides) EXPECT_EQ(g.fixed_record_offset, 0u);
}

TEST(FixedForm, ALargestImageFitsTheLimitsWithIt) {
  const Loaded l = load({.guides = L::kMaxGuides, .gaussians = L::kMaxGaussians, .dof = L::kMaxDof});
  EXPECT_EQ(l.bytes.size(), image::max_image_bytes<L>(image::kFormatVersion, image::kFlagFixedForm));
}

}  // namespace
}  // namespace pvg::test
