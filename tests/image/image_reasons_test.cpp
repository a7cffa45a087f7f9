// Each reason code, produced by an image that is wrong in exactly one way. Content
// faults are built from records (or patched bytes) and correctly re-hashed, so the
// validator has to find them by its own checks, not by the SHA-256.
#include <gtest/gtest.h>

#include <cstring>

#include <cmath>
#include <functional>
#include <limits>
#include <set>

#include "image_test_util.hpp"
#include "support/synthetic_image.hpp"

namespace pvg::test {
namespace {

using image::Reason;

constexpr std::size_t kChainAt = 64;
constexpr std::size_t kParamsAt = 64 + 64 + 7 * 112;
constexpr std::size_t kGuidesAt = kParamsAt + 100;

struct Case {
  std::string name;
  Reason reason;
  std::function<std::vector<std::uint8_t>()> make;
};

// An image from the default synthetic records after `edit` changed them.
std::function<std::vector<std::uint8_t>()> records(std::function<void(SyntheticImage&)> edit,
                                                   SyntheticSpec spec = {}) {
  return [edit, spec] {
    SyntheticImage img = make_synthetic(spec);
    edit(img);
    return img.encode();
  };
}

// An image whose bytes `edit` changed; resealed unless told otherwise.
std::function<std::vector<std::uint8_t>()> bytes(std::function<void(std::vector<std::uint8_t>&)> edit,
                                                 bool seal = true, SyntheticSpec spec = {}) {
  return [edit, seal, spec] {
    std::vector<std::uint8_t> b = make_synthetic(spec).encode();
    edit(b);
    if (seal) reseal(b);
    return b;
  };
}

constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

// The Gaussian the content cases edit: the last one of the last guide.
image::Gaussian& edited_gaussian(SyntheticImage& img) { return img.gaussians[1][2]; }

// R diag(l) Rᵀ for a fixed rotation R (45° about z, then 30° about x), rounded to float
// and kept exactly symmetric.
std::array<float, 9> rotated_covariance(double l0, double l1, double l2) {
  const double c = std::sqrt(0.5), cx = std::cos(0.5236), sx = std::sin(0.5236);
  const double rz[3][3] = {{c, -c, 0}, {c, c, 0}, {0, 0, 1}};
  const double rx[3][3] = {{1, 0, 0}, {0, cx, -sx}, {0, sx, cx}};
  double r[3][3] = {};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      for (int k = 0; k < 3; ++k) r[a][b] += rx[a][k] * rz[k][b];
  const double l[3] = {l0, l1, l2};
  std::array<float, 9> out{};
  for (int a = 0; a < 3; ++a) {
    for (int b = a; b < 3; ++b) {
      double v = 0;
      for (int k = 0; k < 3; ++k) v += r[a][k] * l[k] * r[b][k];
      out[static_cast<std::size_t>(3 * a + b)] = out[static_cast<std::size_t>(3 * b + a)] = static_cast<float>(v);
    }
  }
  return out;
}

std::vector<Case> cases() {
  std::vector<Case> c;
  // ---- framing ----
  c.push_back({"ShortInput", Reason::truncated_header, bytes([](auto& b) { b.resize(40); }, false)});
  c.push_back({"Magic", Reason::bad_magic, bytes([](auto& b) { b[3] = 'X'; }, false)});
  c.push_back({"Version", Reason::unsupported_version, bytes([](auto& b) { put_le<std::uint16_t>(b, 4, 1); }, false)});  // version 1: no joint limits
  c.push_back({"HeaderSize", Reason::bad_header_size, bytes([](auto& b) { put_le<std::uint16_t>(b, 6, 68); }, false)});
  c.push_back({"TotalTooSmall", Reason::total_size_too_small,
               bytes([](auto& b) { put_le<std::uint32_t>(b, 8, 95); }, false)});
  c.push_back({"TotalTooLarge", Reason::image_too_large, bytes([](auto& b) {
                 put_le<std::uint32_t>(b, 8, static_cast<std::uint32_t>(image::max_image_bytes<DefaultLimits>() + 4));
               }, false)});
  c.push_back({"Truncated", Reason::truncated, bytes([](auto& b) { b.pop_back(); }, false)});
  c.push_back({"Trailing", Reason::trailing_bytes, bytes([](auto& b) { b.push_back(0); }, false)});
  c.push_back({"Hash", Reason::hash_mismatch, bytes([](auto& b) { b[kGuidesAt + 40] ^= 0x10; }, false)});
  c.push_back({"HashTrailer", Reason::hash_mismatch, bytes([](auto& b) { b.back() ^= 0x80; }, false)});
  // ---- header content ----
  c.push_back({"Flags", Reason::unknown_flags, records([](auto& i) { i.flags = 1u << 5; })});
  c.push_back({"Scalar", Reason::unsupported_scalar_format, bytes([](auto& b) { b[16] = 2; })});
  c.push_back({"HeaderReserved", Reason::reserved_not_zero, bytes([](auto& b) { b[63] = 1; })});
  c.push_back({"ChainReserved", Reason::reserved_not_zero, bytes([](auto& b) { b[kChainAt + 2] = 1; })});
  c.push_back({"ParamsReserved", Reason::reserved_not_zero, bytes([](auto& b) { b[kParamsAt + 99] = 1; })});
  c.push_back({"NoGuides", Reason::no_guides, records([](auto&) {}, {.guides = 0})});
  c.push_back({"NineGuides", Reason::too_many_guides, records([](auto&) {}, {.guides = 9})});
  c.push_back({"ZeroMaxGaussians", Reason::no_gaussians, bytes([](auto& b) { b[18] = 0; })});
  c.push_back({"SeventeenGaussians", Reason::too_many_gaussians, records([](auto&) {}, {.guides = 1, .gaussians = 17})});
  c.push_back({"NoJoints", Reason::no_joints, records([](auto&) {}, {.dof = 0})});
  c.push_back({"EightJoints", Reason::too_many_joints, records([](auto&) {}, {.dof = 8})});
  c.push_back({"ChainOffset", Reason::bad_section_layout, bytes([](auto& b) { put_le<std::uint32_t>(b, 32, 68); })});
  c.push_back({"ParamsOffset", Reason::bad_section_layout,
               bytes([](auto& b) { put_le<std::uint32_t>(b, 40, kParamsAt + 4); })});
  c.push_back({"GuidesOffset", Reason::bad_section_layout,
               bytes([](auto& b) { put_le<std::uint32_t>(b, 48, kGuidesAt - 4); })});
  c.push_back({"ChainSize", Reason::section_size_mismatch,
               bytes([](auto& b) { put_le<std::uint32_t>(b, 36, 64 + 6 * 112); })});
  c.push_back({"ParamsSize", Reason::section_size_mismatch, bytes([](auto& b) { put_le<std::uint32_t>(b, 44, 96); })});
  c.push_back({"GuidesSize", Reason::section_size_mismatch, bytes([](auto& b) {
                 put_le<std::uint32_t>(b, 52, get_le<std::uint32_t>(b, 52) - 4);
               })});
  // Header and section table agree on a guides section with 76 bytes no guide uses.
  c.push_back({"GuidesSlack", Reason::section_size_mismatch, bytes([](auto& b) {
                 b.insert(b.end() - 32, 76, 0);
                 put_le<std::uint32_t>(b, 8, static_cast<std::uint32_t>(b.size()));
                 put_le<std::uint32_t>(b, 52, get_le<std::uint32_t>(b, 52) + 76);
               })});
  // ---- chain ----
  c.push_back({"ChainDof", Reason::chain_dof_mismatch, bytes([](auto& b) { b[kChainAt] = 6; })});
  c.push_back({"ToolNaN", Reason::chain_non_finite, records([](auto& i) { i.chain_head.tool_point_m[1] = kNan; })});
  c.push_back({"MassNaN", Reason::chain_non_finite, records([](auto& i) { i.joints[3].link_mass_kg = kNan; })});
  c.push_back({"AxisLong", Reason::chain_axis_not_unit, records([](auto& i) { i.joints[2].axis = {0, 0, 1.01f}; })});
  c.push_back({"AxisZero", Reason::chain_axis_not_unit, records([](auto& i) { i.joints[0].axis = {0, 0, 0}; })});
  c.push_back({"RotationScaled", Reason::chain_rotation_not_orthonormal,
               records([](auto& i) { i.joints[4].origin_rotation[0] *= 1.01f; })});
  c.push_back({"RotationReflected", Reason::chain_rotation_not_orthonormal, records([](auto& i) {
                 for (int k = 0; k < 3; ++k) i.joints[0].origin_rotation[static_cast<std::size_t>(k)] *= -1.0f;
               })});
  c.push_back({"ToolRotationSheared", Reason::chain_rotation_not_orthonormal,
               records([](auto& i) { i.chain_head.tool_rotation[1] = 0.1f; })});
  c.push_back({"ToolRotationNaN", Reason::chain_non_finite,
               records([](auto& i) { i.chain_head.tool_rotation[4] = kNan; })});
  c.push_back({"NegativeMass", Reason::chain_value_out_of_range,
               records([](auto& i) { i.joints[1].link_mass_kg = -0.5f; })});
  c.push_back({"HugeMass", Reason::chain_value_out_of_range,
               records([](auto& i) { i.joints[1].link_mass_kg = 150.0f; })});
  c.push_back({"FarOrigin", Reason::chain_value_out_of_range,
               records([](auto& i) { i.joints[5].origin_position[0] = 11.0f; })});
  c.push_back({"FarTool", Reason::chain_value_out_of_range,
               records([](auto& i) { i.chain_head.tool_point_m[2] = -12.0f; })});
  c.push_back({"LimitsReversed", Reason::bad_joint_limit, records([](auto& i) {
                 i.joints[2].lower_rad = 1.0f;
                 i.joints[2].upper_rad = -1.0f;
               })});
  c.push_back({"LimitNaN", Reason::bad_joint_limit, records([](auto& i) { i.joints[6].upper_rad = kNan; })});
  c.push_back({"ZeroVelocityLimit", Reason::bad_joint_limit, records([](auto& i) { i.joints[0].velocity_radps = 0; })});
  c.push_back({"NegativeEffort", Reason::bad_joint_limit, records([](auto& i) { i.joints[4].effort_nm = -12.0f; })});
  c.push_back({"UnknownDriveFlag", Reason::bad_drive_spec, records([](auto& i) { i.joints[1].drive_flags = 8; })});
  c.push_back({"CountsWithoutGear", Reason::bad_drive_spec,
               records([](auto& i) { i.joints[2].drive_counts_per_rev = 4096; })});
  c.push_back({"StrongGravity", Reason::chain_value_out_of_range,
               records([](auto& i) { i.chain_head.gravity_mps2 = {0, 0, -25.0f}; })});
  // ---- params ----
  c.push_back({"StiffnessHigh", Reason::stiffness_out_of_range,
               records([](auto& i) { i.params.stiffness_n_per_m[4] = 6000.0f; })});
  c.push_back({"StiffnessAsymmetric", Reason::stiffness_out_of_range,
               records([](auto& i) { i.params.stiffness_n_per_m[1] = 10.0f; })});
  c.push_back({"StiffnessIndefinite", Reason::stiffness_out_of_range, records([](auto& i) {
                 i.params.stiffness_n_per_m[1] = i.params.stiffness_n_per_m[3] = 500.0f;  // off-diagonal > diagonal
               })});
  c.push_back({"DampingZero", Reason::damping_out_of_range,
               records([](auto& i) { i.params.damping_ns_per_m[8] = 0.0f; })});
  c.push_back({"CovFloorZero", Reason::cov_floor_out_of_range, records([](auto& i) { i.params.cov_floor_m2 = 0; })});
  c.push_back({"ForceCapHigh", Reason::force_cap_out_of_range,
               records([](auto& i) { i.params.force_cap_n = 151.0f; })});
  c.push_back({"ForceCapNaN", Reason::force_cap_out_of_range, records([](auto& i) { i.params.force_cap_n = kNan; })});
  c.push_back({"TorqueStepHigh", Reason::torque_step_out_of_range,
               records([](auto& i) { i.params.torque_step_cap_nm = 11.0f; })});
  c.push_back({"PhaseRegZero", Reason::phase_regularisation_out_of_range,
               records([](auto& i) { i.params.phase_regularisation_ns = 0.0f; })});
  c.push_back({"PhaseRateHigh", Reason::phase_rate_out_of_range,
               records([](auto& i) { i.params.max_phase_rate_per_s = 2000.0f; })});
  c.push_back({"TickRateLow", Reason::tick_rate_out_of_range, records([](auto& i) { i.params.tick_rate_hz = 50; })});
  c.push_back({"TickRateHigh", Reason::tick_rate_out_of_range,
               records([](auto& i) { i.params.tick_rate_hz = 20000; })});
  c.push_back({"Mode", Reason::bad_default_mode, records([](auto& i) { i.params.default_mode = 3; })});
  c.push_back({"LossWindowMissingNotBelowCycles", Reason::bad_loss_window, records([](auto& i) {
                 i.params.loss_window_cycles = 50;
                 i.params.loss_window_missing = 50;
               })});
  c.push_back({"LossWindowMissingWithoutCycles", Reason::bad_loss_window,
               records([](auto& i) { i.params.loss_window_missing = 3; })});
  // ---- guides ----
  c.push_back({"GuideCountOverSection", Reason::guide_overruns_section, bytes([](auto& b) { b[17] = 3; })});
  c.push_back({"GaussiansOverSection", Reason::guide_overruns_section,
               bytes([](auto& b) { b[kGuidesAt + (36 + 3 * 76) + 2] = 4; b[18] = 4; })});
  c.push_back({"EmptyGuide", Reason::empty_guide, records([](auto& i) { i.gaussians[1].clear(); })});
  c.push_back({"CountOverHeader", Reason::gaussian_count_over_header, bytes([](auto& b) { b[18] = 2; })});
  c.push_back({"HeaderMaxNotMet", Reason::max_gaussians_mismatch, bytes([](auto& b) { b[18] = 4; })});
  c.push_back({"NameTooLong", Reason::bad_guide_name, records([](auto& i) { i.heads[0].name_length = 33; })});
  c.push_back({"NameControl", Reason::bad_guide_name, records([](auto& i) { set_name(i.heads[1], "line\nbreak"); })});
  c.push_back({"NamePadding", Reason::bad_guide_name, records([](auto& i) { i.heads[0].name[31] = 'x'; })});
  c.push_back({"NameOverlongUtf8", Reason::bad_guide_name,
               records([](auto& i) { set_name(i.heads[0], std::string("a\xC0\x80")); })});
  c.push_back({"NameCutUtf8", Reason::bad_guide_name,
               records([](auto& i) { set_name(i.heads[0], std::string("shelf \xE2\x80")); })});
  c.push_back({"NameSurrogate", Reason::bad_guide_name,
               records([](auto& i) { set_name(i.heads[0], std::string("\xED\xA0\x80")); })});
  c.push_back({"DuplicateId", Reason::duplicate_guide_id, records([](auto& i) { i.heads[1].id = i.heads[0].id; })});
  c.push_back({"MeanInf", Reason::gaussian_non_finite, records([](auto& i) { edited_gaussian(i).mean_x[1] = kInf; })});
  c.push_back({"CovNaN", Reason::gaussian_non_finite, records([](auto& i) { edited_gaussian(i).cond_cov[4] = kNan; })});
  c.push_back({"InvVarZero", Reason::phase_variance_out_of_range,
               records([](auto& i) { edited_gaussian(i).inv_var_s = 0.0f; })});
  c.push_back({"InvVarHuge", Reason::phase_variance_out_of_range, records([](auto& i) {
                 edited_gaussian(i).inv_var_s = 2e8f;
                 edited_gaussian(i).log_norm_s = 0.5f * (std::log(2e8f) - 1.837877f);
               })});
  c.push_back({"Normaliser", Reason::normaliser_inconsistent,
               records([](auto& i) { edited_gaussian(i).log_norm_s += 0.01f; })});
  c.push_back({"PriorAboveOne", Reason::prior_out_of_range,
               records([](auto& i) { edited_gaussian(i).log_prior = 0.1f; })});
  c.push_back({"PriorSum", Reason::priors_do_not_sum_to_one,
               records([](auto& i) { edited_gaussian(i).log_prior = std::log(0.3f); })});
  c.push_back({"PhaseMeanFar", Reason::gaussian_value_out_of_range,
               records([](auto& i) { edited_gaussian(i).mean_s = 2.5f; })});
  c.push_back({"MeanFar", Reason::gaussian_value_out_of_range,
               records([](auto& i) { edited_gaussian(i).mean_x[0] = -10.5f; })});
  c.push_back({"SlopeSteep", Reason::gaussian_value_out_of_range,
               records([](auto& i) { edited_gaussian(i).slope[2] = 2e3f; })});
  c.push_back({"CovHuge", Reason::gaussian_value_out_of_range,
               records([](auto& i) { edited_gaussian(i).cond_cov[0] = 1.5f; })});
  c.push_back({"CovAsymmetric", Reason::covariance_not_symmetric,
               records([](auto& i) { edited_gaussian(i).cond_cov[1] += 1e-6f; })});
  c.push_back({"CovIndefinite", Reason::covariance_not_positive_definite, records([](auto& i) {
                 edited_gaussian(i).cond_cov = {1e-4f, 0, 0, 0, -1e-4f, 0, 0, 0, 1e-4f};
               })});
  c.push_back({"CovSingular", Reason::covariance_not_positive_definite, records([](auto& i) {
                 edited_gaussian(i).cond_cov = {1e-4f, 1e-4f, 0, 1e-4f, 1e-4f, 0, 0, 0, 1e-4f};
               })});
  c.push_back({"CovIllConditionedDiagonal", Reason::covariance_ill_conditioned, records([](auto& i) {
                 edited_gaussian(i).cond_cov = {1e-4f, 0, 0, 0, 1e-4f, 0, 0, 0, 5e-11f};  // κ = 2e6
               })});
  c.push_back({"CovIllConditionedRotated", Reason::covariance_ill_conditioned, records([](auto& i) {
                 // diag(1e-4, 1e-4, 5e-11) turned so that no diagonal entry is small: κ ≈ 2e6.
                 edited_gaussian(i).cond_cov = rotated_covariance(1e-4, 1e-4, 5e-11);
               })});
  // ---- the fixed-point form (offsets within it: image/fixed_form.hpp) ----
  const std::size_t setup = image::fixed_setup_bytes(7);
  const std::size_t gaussian0 = setup + image::kFixedGuideHeadBytes;  // guide 0's first FixedGaussian
  const auto form = [](std::function<void(std::vector<std::uint8_t>&)> edit) {
    return records([edit](SyntheticImage& i) {
      add_fixed_form(i);
      edit(i.fixed_form);
    });
  };
  const auto add_to_word = [](std::vector<std::uint8_t>& f, std::size_t at, std::int32_t delta) {
    std::int32_t v = 0;
    std::memcpy(&v, f.data() + at, 4);  // little-endian host
    v += delta;
    std::memcpy(f.data() + at, &v, 4);
  };
  using FG = image::FixedGaussian;
  const std::size_t exponent_at = gaussian0 + wire::offset_of(&FG::inv_var_exponent);
  const std::size_t mean_x_at = gaussian0 + wire::offset_of(&FG::mean_x);
  const std::size_t log_coef_at = gaussian0 + wire::offset_of(&FG::log_coef);
  const std::size_t mass_at = image::kFixedFormHeadBytes + image::kFixedParamsBytes + image::kFixedChainHeadBytes +
                              wire::offset_of(&image::FixedJoint::link_mass_kg);  // joint 1, in Pose
  c.push_back({"FixedFormQFormats", Reason::fixed_form_unsupported, form([](auto& f) { f[0] ^= 1; })});
  c.push_back({"FixedFormGuideId", Reason::fixed_form_layout, form([setup](auto& f) { f[setup] ^= 1; })});
  c.push_back({"FixedFormCut", Reason::fixed_form_layout, form([](auto& f) { f.resize(f.size() - 64); })});
  c.push_back({"FixedFormExponent", Reason::fixed_form_out_of_range,
               form([=](auto& f) { add_to_word(f, exponent_at, 40); })});
  c.push_back({"FixedFormPosition", Reason::fixed_form_mismatch,
               form([=](auto& f) { add_to_word(f, mean_x_at, 1); })});  // one unit (15 nm) off: words are exact
  c.push_back({"FixedFormLogCoefficient", Reason::fixed_form_mismatch,
               form([=](auto& f) { add_to_word(f, log_coef_at, 1 << 10); })});  // 15 µ off: beyond its unit and slack
  c.push_back({"FixedFormStiffness", Reason::fixed_form_mismatch,
               form([=](auto& f) { add_to_word(f, image::kFixedFormHeadBytes, 1); })});  // K_xx one unit off
  c.push_back({"FixedFormJointMass", Reason::fixed_form_mismatch, form([=](auto& f) { add_to_word(f, mass_at, 1); })});
  c.push_back({"FixedFormCovarianceScale", Reason::fixed_form_mismatch,
               form([setup](auto& f) { f[setup + wire::offset_of(&image::FixedGuideHead::cov_scale)] -= 1; })});
  return c;
}

// Names the case in test listings instead of dumping its bytes.
void PrintTo(const Case& c, std::ostream* os) { *os << c.name << " → " << image::name(c.reason); }

class ImageReasonCase : public ::testing::TestWithParam<Case> {};

TEST_P(ImageReasonCase, IsRejectedWithItsReason) {
  const Case& c = GetParam();
  const std::vector<std::uint8_t> image = c.make();
  ASSERT_FALSE(image.empty()) << "the case's image did not encode";
  const image::ImageCheck got = image::check_image<DefaultLimits>(image);
  EXPECT_EQ(got.error.reason, c.reason) << describe(got.error) << ", expected " << image::name(c.reason);
  // Loading refuses it the same way.
  image::ImageModel<DefaultLimits> model;
  EXPECT_EQ(image::load_image<DefaultLimits>(image, model).error.reason, c.reason);
}

INSTANTIATE_TEST_SUITE_P(All, ImageReasonCase, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& param_info) { return param_info.param.name; });

TEST(ImageReasons, EveryReasonHasACase) {
  std::set<Reason> covered = {Reason::ok};
  for (const Case& c : cases()) covered.insert(c.reason);
  covered.insert(Reason::read_failed);  // ImageReasons.ReadFailure below
  // params_rejected_by_core is the defensive last word of validate_params(): the checks
  // before it apply the same ranges, so no image reaches it (see docs/image-format.md).
  covered.insert(Reason::params_rejected_by_core);
  // fixed_form_missing needs a board that requires the form: tests/image/fixed_form_test.cpp.
  covered.insert(Reason::fixed_form_missing);
  // The board's reasons come from the app's rules, not check_image: each has its case in
  // tests/app/image_rules_test.cpp.
  // The trust reasons need a signed image and a board's keys: tests/trust/signed_image_test.cpp.
  for (const Reason r : image::kAllReasons) {
    if (image::is_board_reason(r) || image::is_trust_reason(r)) covered.insert(r);
  }
  for (const Reason r : image::kAllReasons) EXPECT_TRUE(covered.count(r)) << image::name(r) << " has no test case";
}

// A source that fails the read at one offset (a flash read error).
struct FailingSource {
  std::span<const std::uint8_t> bytes;
  std::uint32_t fail_at;
  std::uint32_t size() const { return static_cast<std::uint32_t>(bytes.size()); }
  bool read(std::uint32_t offset, std::span<std::uint8_t> out) const {
    if (offset <= fail_at && fail_at < offset + out.size()) return false;
    return image::SpanSource(bytes).read(offset, out);
  }
};

TEST(ImageReasons, ReadFailure) {
  const std::vector<std::uint8_t> image = make_synthetic().encode();
  for (const std::uint32_t at : {0u, 100u, static_cast<std::uint32_t>(kGuidesAt + 50),
                                 static_cast<std::uint32_t>(image.size() - 1)}) {
    const image::ImageCheck got = image::check_image<DefaultLimits>(FailingSource{image, at});
    EXPECT_EQ(got.error.reason, Reason::read_failed) << "failing at " << at << ": " << describe(got.error);
  }
}

TEST(ImageReasons, ErrorsSayWhere) {
  SyntheticImage img = make_synthetic();
  img.gaussians[1][2].cond_cov[1] += 1e-6f;
  const image::ImageCheck got = image::check_image<DefaultLimits>(img.encode());
  EXPECT_EQ(got.error.reason, Reason::covariance_not_symmetric);
  EXPECT_EQ(got.error.guide, 1);
  EXPECT_EQ(got.error.item, 2);
  EXPECT_EQ(got.error.offset, kGuidesAt + (36 + 3 * 76) + 36 + 2 * 76);

  SyntheticImage chain = make_synthetic();
  chain.joints[4].axis = {1, 1, 0};
  const image::ImageCheck bad_joint = image::check_image<DefaultLimits>(chain.encode());
  EXPECT_EQ(bad_joint.error.reason, Reason::chain_axis_not_unit);
  EXPECT_EQ(bad_joint.error.item, 4);
  EXPECT_EQ(bad_joint.error.offset, kChainAt + 64 + 4 * 112);
}

TEST(ImageReasons, BoundaryValuesInsideTheRangesAreAccepted) {
  SyntheticImage img = make_synthetic();
  img.params.force_cap_n = 150.0f;
  img.params.torque_step_cap_nm = 10.0f;
  img.params.tick_rate_hz = 10000;
  img.params.default_mode = 0;
  img.chain_head.gravity_mps2 = {0, 0, 0};
  img.joints[0].link_mass_kg = 0.0f;
  set_name(img.heads[0], "Regal oben \xE2\x80\x93 h\xC3\xB6her \xF0\x9F\x93\xA6");  // en dash, ö, 📦
  edited_gaussian(img).cond_cov = {1e-4f, 0, 0, 0, 1e-4f, 0, 0, 0, 2e-10f};  // κ = 5e5
  const image::ImageCheck got = image::check_image<DefaultLimits>(img.encode());
  EXPECT_TRUE(got.ok()) << describe(got.error);
}

}  // namespace
}  // namespace pvg::test
