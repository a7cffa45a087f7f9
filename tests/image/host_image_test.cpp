// The host writer and inspector on the bundled data: pack → firmware loader gives the
// host's models rounded to float32, bit for bit; limits, names, ids and parameters
// outside their ranges are refused with messages that name them; files are written
// atomically; the params JSON reader and the inspector say what and where.
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "image_test_util.hpp"
#include "pvg/host/atomic_write.hpp"
#include "pvg/host/guide_set.hpp"
#include "pvg/host/image_inspect.hpp"
#include "pvg/host/image_writer.hpp"
#include "pvg/host/signing.hpp"
#include "pvg/host/params_json.hpp"
#include "pvg/host/urdf_chain.hpp"
#include "pvg/fixed/engine.hpp"
#include "pvg/image/convert.hpp"
#include "pvg/image/index.hpp"
#include "pvg/image/validate.hpp"
#include "data_dir.hpp"

namespace pvg::test {
namespace {

const std::string kData = pvg::test::data_dir();
const std::string kUrdf = kData + "/robots/panda_like.urdf";
const std::string kGuides = kData + "/guides/two_guides.json";

host::GuideSet bundled_guides() {
  host::GuideSet set;
  EXPECT_EQ(host::read_guide_set(kGuides, set), "");
  return set;
}

host::PackOptions fixed_options() {
  host::PackOptions o;
  o.created_unix_s = 1700000000;
  o.sequence = 42;
  return o;
}

std::vector<std::uint8_t> pack(const host::GuideSet& set, const host::PackOptions& o = fixed_options()) {
  std::vector<std::uint8_t> img;
  const std::string err = host::build_image(set, host::RobotSource{kUrdf}, o, img);
  EXPECT_EQ(err, "");
  return img;
}

std::string pack_error(const host::GuideSet& set, const host::PackOptions& o = fixed_options()) {
  std::vector<std::uint8_t> img;
  return host::build_image(set, host::RobotSource{kUrdf}, o, img);
}

std::string temp_path(const std::string& stem) {
  return (std::filesystem::temp_directory_path() / (stem + "." + std::to_string(::getpid()))).string();
}

TEST(HostImageWriter, RoundTripThroughTheFirmwareLoaderIsBitForBit) {
  const host::GuideSet set = bundled_guides();
  host::PackOptions options = fixed_options();
  options.params.force_cap_n = 35.5;
  options.params.default_mode = GuideMode::soft;
  const std::vector<std::uint8_t> img = pack(set, options);
  image::ImageModel<DefaultLimits> model;
  const image::ImageCheck check = image::load_image<DefaultLimits>(img, model);
  ASSERT_TRUE(check.ok()) << describe(check.error);

  // What the host has, rounded to float32 once.
  host::UrdfChain urdf;
  host::UrdfError urdf_error;
  ASSERT_TRUE(host::load_urdf_chain(kUrdf, "panda_link0", "panda_tcp", urdf, urdf_error)) << urdf_error.message;
  const auto chain = convert_chain<float>(urdf.chain);
  ASSERT_EQ(model.chain.dof, chain.dof);
  for (int j = 0; j < chain.dof; ++j) {
    const host::JointLimits& l = urdf.joints[static_cast<std::size_t>(j)];
    const JointLimit limit{static_cast<float>(l.lower_rad), static_cast<float>(l.upper_rad),
                           static_cast<float>(l.velocity_radps), static_cast<float>(l.effort_nm)};
    const auto a = image::joint_record(model.chain.joints[static_cast<std::size_t>(j)],
                                       model.joint_limits.joints[static_cast<std::size_t>(j)]);
    const auto b = image::joint_record(chain.joints[static_cast<std::size_t>(j)], limit);
    EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0) << "joint " << j << " (its limits from the URDF)";
  }
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(float_bits(model.chain.tool_point_m(k)), float_bits(chain.tool_point_m(k)));
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(float_bits(model.chain.tool_rotation(k, c)), float_bits(chain.tool_rotation(k, c)));
    }
    EXPECT_EQ(float_bits(model.chain.gravity_mps2(k)), float_bits(chain.gravity_mps2(k)));
  }
  const auto pa = image::params_record(model.params);
  const auto pb = image::params_record(convert_params<float>(options.params));
  EXPECT_EQ(std::memcmp(&pa, &pb, sizeof pa), 0);
  EXPECT_EQ(model.params.default_mode, GuideMode::soft);

  ASSERT_EQ(model.guide_count, static_cast<int>(set.guides.size()));
  for (std::size_t g = 0; g < set.guides.size(); ++g) {
    host::CoreGmr gmr;
    ASSERT_EQ(host::precompute_gmr(set.guides[g].gmm, gmr), "");
    const auto want = convert_model<float>(gmr);
    const auto& got = model.guides[g];
    EXPECT_EQ(got.id, set.guides[g].id);
    EXPECT_EQ(std::string(got.name.data()), set.guides[g].name);
    ASSERT_EQ(got.gmr.count, want.count);
    for (int e = 0; e < want.count; ++e) {
      const auto a = image::gaussian_record(got.gmr.components[static_cast<std::size_t>(e)]);
      const auto b = image::gaussian_record(want.components[static_cast<std::size_t>(e)]);
      EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0) << "guide " << g << " Gaussian " << e;
    }
  }
  EXPECT_EQ(model.header.sequence, 42u);
  EXPECT_EQ(model.header.created_unix_s, 1700000000u);
}

TEST(HostImageWriter, TheBoardsEngineRunsTheSameAsOneConfiguredOnTheHost) {
  const host::GuideSet set = bundled_guides();
  const std::vector<std::uint8_t> img = pack(set);
  image::ImageModel<DefaultLimits> model;
  ASSERT_TRUE(image::load_image<DefaultLimits>(img, model).ok());
  GuideEngine<float> board;
  ASSERT_EQ(model.configure(board), Status::ok);

  host::UrdfChain urdf;
  host::UrdfError urdf_error;
  ASSERT_TRUE(host::load_urdf_chain(kUrdf, "panda_link0", "panda_tcp", urdf, urdf_error));
  GuideEngine<float> host_side;
  ASSERT_EQ(host_side.configure(convert_params<float>(ControllerParams<double>{}), convert_chain<float>(urdf.chain)),
            Status::ok);
  for (const host::Guide& g : set.guides) {
    host::CoreGmr gmr;
    ASSERT_EQ(host::precompute_gmr(g.gmm, gmr), "");
    ASSERT_EQ(host_side.add_guide(convert_model<float>(gmr)), Status::ok);
  }
  GuideEngine<float>::JointVector q, qd;
  q << 0.0f, -0.3f, 0.0f, -2.2f, 0.0f, 2.0f, 0.8f;
  qd.setZero();
  for (int k = 0; k < 200; ++k) {
    q(0) += 1e-3f;
    qd(0) = 1.0f;
    const auto& a = board.tick(q, qd);
    const auto& b = host_side.tick(q, qd);
    for (int i = 0; i < 7; ++i) ASSERT_EQ(float_bits(a.torque_nm(i)), float_bits(b.torque_nm(i))) << "tick " << k;
  }
}

// `pvg pack --fixed-form`: the same float image with the loader's words after it, which a
// fixed-point engine takes as they are, under the signature when signed.
TEST(HostImageWriter, TheFixedPointFormIsTheLoadersAndTheSignatureCoversIt) {
  const host::GuideSet set = bundled_guides();
  const std::vector<std::uint8_t> plain = pack(set);
  host::PackOptions o = fixed_options();
  o.fixed_form = true;
  const std::vector<std::uint8_t> with = pack(set, o);
  ASSERT_EQ(with.size(), plain.size() + image::fixed_setup_bytes(7) + 2 * image::fixed_guide_bytes(5));
  EXPECT_TRUE(std::equal(plain.begin() + 16, plain.end() - 32, with.begin() + 16));  // past the header's size and flags
  image::ImageIndex<DefaultLimits> index;
  ASSERT_TRUE(image::load_image<DefaultLimits>(image::SpanSource(with), index).ok());
  ASSERT_TRUE(index.has_fixed_form());
  auto model = std::make_unique<image::ImageModel<DefaultLimits>>();
  ASSERT_TRUE(image::load_image<DefaultLimits>(plain, *model).ok());
  auto from_form = std::make_unique<GuideEngine<fixed::Scalar>>();
  auto converted = std::make_unique<GuideEngine<fixed::Scalar>>();
  ASSERT_EQ(index.configure(*from_form, image::SpanSource(with)), Status::ok);
  ASSERT_EQ(model->configure(*converted), Status::ok);
  GuideEngine<fixed::Scalar>::JointVector q, qd;
  for (int i = 0; i < 7; ++i) {
    q(i) = fixed::Scalar::from_double(std::array{0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8}[static_cast<std::size_t>(i)]);
    qd(i) = fixed::Scalar::from_double(0.1);
  }
  for (int k = 0; k < 100; ++k) {
    const auto a = from_form->tick(q, qd).torque_nm;
    const auto b = converted->tick(q, qd).torque_nm;
    for (int i = 0; i < 7; ++i) ASSERT_EQ(a(i).raw(), b(i).raw()) << "tick " << k;
  }

  std::string private_pem, public_pem;
  ASSERT_EQ(host::generate_signing_key(private_pem, public_pem), "");
  const std::string key_path = temp_path("pvg-fixed-form-key");
  { std::ofstream(key_path) << private_pem; }
  host::SigningKey key;
  ASSERT_EQ(host::read_signing_key(key_path, key), "");
  std::filesystem::remove(key_path);
  o.signer = key;
  std::vector<std::uint8_t> signed_image = pack(set, o);
  const image::ImageCheck c = image::check_image<DefaultLimits>(signed_image);
  ASSERT_TRUE(c.ok()) << image::name(c.error.reason);
  EXPECT_TRUE(c.signed_image);
  EXPECT_EQ(c.header.flags, image::kFlagFixedForm);
  // One word of the form changed and the hash resealed: the signature no longer verifies.
  signed_image[index.guides[1].fixed_record_offset + 8] ^= 0x01;
  reseal_bytes(signed_image);
  EXPECT_EQ(image::check_image<DefaultLimits>(signed_image).error.reason, image::Reason::bad_signature);
}

TEST(HostImageWriter, ContentTheFixedPointFormCannotHoldIsRefusedNamingWhy) {
  host::PackOptions o = fixed_options();
  o.fixed_form = true;
  o.params.cov_floor_m2 = 5e-7;  // valid in float (≥ 1e-8 m²), below the fixed-point engine's 1e-6
  EXPECT_EQ(pack_error(bundled_guides(), o),
            "the fixed-point form (--fixed-form): the controller parameters: a controller parameter is outside the "
            "fixed-point range");
  o.fixed_form = false;
  EXPECT_EQ(pack_error(bundled_guides(), o), "");
}

TEST(HostImageWriter, SameInputsGiveTheSameBytes) {
  EXPECT_EQ(pack(bundled_guides()), pack(bundled_guides()));
  host::PackOptions o;
  o.created_unix_s = 1234567;
  const std::uint32_t before = host::default_sequence(std::chrono::system_clock::now());
  const std::vector<std::uint8_t> img = pack(bundled_guides(), o);
  const std::uint32_t after = host::default_sequence(std::chrono::system_clock::now());
  image::ImageModel<DefaultLimits> m;
  ASSERT_TRUE(image::load_image<DefaultLimits>(img, m).ok());
  EXPECT_GE(m.header.sequence, before) << "the sequence defaults to the pack time, not --created";
  EXPECT_LE(m.header.sequence, after);
}

// The default sequence counts tenths of a second since 2025-01-01 UTC: packs 0.1 s apart
// are ordered (the old default, whole seconds, gave two packs of one second the same one).
TEST(HostImageWriter, DefaultSequenceHasSubSecondResolution) {
  using namespace std::chrono;
  const system_clock::time_point epoch{seconds(host::kSequenceEpochUnixS)};
  EXPECT_EQ(host::default_sequence(epoch + milliseconds(100)), 1u);
  EXPECT_EQ(host::default_sequence(epoch + hours(24)), 864'000u);
  EXPECT_LT(host::default_sequence(epoch + seconds(5)), host::default_sequence(epoch + milliseconds(5100)));
  EXPECT_EQ(host::default_sequence(epoch - hours(1)), 1u) << "a clock before 2025";
  EXPECT_EQ(host::default_sequence(epoch + hours(24 * 365 * 20)), host::kReservedSequence - 1) << "never the reserved one";
}

// 0xFFFFFFFF would block every later update: refused, and it has no successor.
TEST(HostImageWriter, RefusesTheReservedSequence) {
  host::PackOptions o = fixed_options();
  o.sequence = host::kReservedSequence;
  EXPECT_EQ(pack_error(bundled_guides(), o),
            "sequence 4294967295 (0xFFFFFFFF) is reserved: no image could ever replace it; use a smaller one");
  std::uint32_t next = 0;
  EXPECT_EQ(host::sequence_after(41, next), "");
  EXPECT_EQ(next, 42u);
  EXPECT_NE(host::sequence_after(host::kReservedSequence - 1, next), "");
}

TEST(HostImageWriter, RefusesContentBeyondThePackLimitsNamingThem) {
  const host::GuideSet set = bundled_guides();
  host::PackOptions o = fixed_options();
  o.limits.max_guides = 1;
  EXPECT_NE(pack_error(set, o).find("max_guides"), std::string::npos) << pack_error(set, o);
  o = fixed_options();
  o.limits.max_gaussians = 4;
  const std::string g = pack_error(set, o);
  EXPECT_NE(g.find("max_gaussians"), std::string::npos) << g;
  EXPECT_NE(g.find("'lower shelf'"), std::string::npos) << g;
  o = fixed_options();
  o.limits.max_dof = 6;
  const std::string d = pack_error(set, o);
  EXPECT_NE(d.find("max_dof"), std::string::npos) << d;
  EXPECT_NE(d.find("7 joints"), std::string::npos) << d;
  o = fixed_options();
  o.limits.max_guides = config::kMaxGuides + 1;
  EXPECT_NE(pack_error(set, o).find("PVG_MAX_GUIDES"), std::string::npos);
  // The limits exactly at the content pass, and the image says what it needs.
  o = fixed_options();
  o.limits = {2, 5, 7};
  const std::vector<std::uint8_t> img = pack(set, o);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img[17], 2);
  EXPECT_EQ(img[18], 5);
  EXPECT_EQ(img[19], 7);
}

TEST(HostImageWriter, RefusesBadIdsNamesAndGuides) {
  host::GuideSet set = bundled_guides();
  set.guides[1].id = set.guides[0].id;
  EXPECT_NE(pack_error(set).find("same id"), std::string::npos);
  set = bundled_guides();
  set.guides[0].id = 70000;
  EXPECT_NE(pack_error(set).find("0..65535"), std::string::npos);
  set = bundled_guides();
  set.guides[1].name = std::string(33, 'x');
  const std::string long_name = pack_error(set);
  EXPECT_NE(long_name.find("33 bytes"), std::string::npos) << long_name;
  set = bundled_guides();
  set.guides[1].name = "tab\there";
  const std::string control = pack_error(set);
  EXPECT_NE(control.find("bad_guide_name"), std::string::npos) << control;
  EXPECT_NE(control.find("guide 1"), std::string::npos) << control;
  set = bundled_guides();
  set.guides[0].gmm.components[0].prior = 0.5;  // priors now sum to 1.3
  const std::string priors = pack_error(set);
  EXPECT_NE(priors.find("guides[0] 'lower shelf'"), std::string::npos) << priors;
  EXPECT_NE(priors.find("priors"), std::string::npos) << priors;
  set.guides.clear();
  EXPECT_NE(pack_error(set).find("no guides"), std::string::npos);
}

TEST(HostImageWriter, RefusesParametersOutsideTheirRangesNamingTheField) {
  host::PackOptions o = fixed_options();
  o.params.force_cap_n = 200;
  EXPECT_NE(pack_error(bundled_guides(), o).find("force_cap_n"), std::string::npos);
  o = fixed_options();
  o.params.stiffness_n_per_m(0, 1) = 5;
  EXPECT_NE(pack_error(bundled_guides(), o).find("stiffness_n_per_m: not symmetric"), std::string::npos);
  o = fixed_options();
  o.params.tick_rate_hz = 50;
  EXPECT_NE(pack_error(bundled_guides(), o).find("tick_rate_hz"), std::string::npos);
}

TEST(HostImageWriter, WritesAtomicallyAndKeepsTheOldFileOnFailure) {
  const std::string path = temp_path("pvg-writer.img");
  const host::GuideSet set = bundled_guides();
  ASSERT_EQ(host::write_image_file(path, set, {kUrdf}, fixed_options()), "");
  std::string on_disk, error;
  ASSERT_TRUE(host::read_file(path, on_disk, error));
  const std::vector<std::uint8_t> expected = pack(set);
  EXPECT_EQ(std::vector<std::uint8_t>(on_disk.begin(), on_disk.end()), expected);

  host::PackOptions bad = fixed_options();
  bad.limits.max_guides = 1;
  EXPECT_NE(host::write_image_file(path, set, {kUrdf}, bad), "");
  EXPECT_NE(host::write_image_file(path, set, {kData + "/robots/missing.urdf"}, fixed_options()), "");
  std::string after;
  ASSERT_TRUE(host::read_file(path, after, error));
  EXPECT_EQ(after, on_disk) << "a failed pack leaves the previous image whole";
  std::filesystem::remove(path);

  const std::string no_dir = "/nonexistent-pvg-dir/out.img";
  EXPECT_NE(host::write_image_file(no_dir, set, {kUrdf}, fixed_options()).find(no_dir), std::string::npos);
}

// ---- params JSON ----
TEST(ParamsJson, ReadsEveryFieldInEachForm) {
  ControllerParams<double> p;
  const std::string text = R"({
    "format": "pvg-controller-params", "version": 1,
    "stiffness_n_per_m": [300, 350, 400],
    "damping_ns_per_m": [[30, 1, 0], [1, 30, 0], [0, 0, 25]],
    "cov_floor_m2": 1e-5, "force_cap_n": 40, "torque_step_cap_nm": 0.5,
    "phase_regularisation_ns": 0.002, "max_phase_rate_per_s": 3,
    "tick_rate_hz": 500, "default_mode": "soft", "loss_window_cycles": 40, "loss_window_missing": 3 })";
  ASSERT_EQ(host::parse_params_json(text, "p.json", p), "");
  EXPECT_EQ(p.loss_window_cycles, 40);
  EXPECT_EQ(p.loss_window_missing, 3);
  EXPECT_EQ(p.stiffness_n_per_m(1, 1), 350);
  EXPECT_EQ(p.stiffness_n_per_m(0, 1), 0);
  EXPECT_EQ(p.damping_ns_per_m(0, 1), 1);
  EXPECT_EQ(p.damping_ns_per_m(2, 2), 25);
  EXPECT_EQ(p.cov_floor_m2, 1e-5);
  EXPECT_EQ(p.force_cap_n, 40);
  EXPECT_EQ(p.torque_step_cap_nm, 0.5);
  EXPECT_EQ(p.phase_regularisation_ns, 0.002);
  EXPECT_EQ(p.max_phase_rate_per_s, 3);
  EXPECT_EQ(p.tick_rate_hz, 500u);
  EXPECT_EQ(p.default_mode, GuideMode::soft);

  ControllerParams<double> q;
  ASSERT_EQ(host::parse_params_json(R"({"stiffness_n_per_m": 250})", "q.json", q), "");
  EXPECT_EQ(q.stiffness_n_per_m, Mat3<double>::Identity() * 250.0);
  EXPECT_EQ(q.force_cap_n, ControllerParams<double>{}.force_cap_n) << "unset fields keep their defaults";

  // What params_to_json writes reads back the same.
  ControllerParams<double> back;
  ASSERT_EQ(host::parse_params_json(host::params_to_json(p), "round.json", back), "");
  EXPECT_EQ(back.damping_ns_per_m, p.damping_ns_per_m);
  EXPECT_EQ(back.default_mode, p.default_mode);
}

TEST(ParamsJson, ErrorsNameTheFileAndTheField) {
  const auto err = [](const std::string& text) {
    ControllerParams<double> p;
    const ControllerParams<double> before = p;
    const std::string e = host::parse_params_json(text, "my.json", p);
    EXPECT_EQ(p.force_cap_n, before.force_cap_n) << "a failed read changes nothing";
    return e;
  };
  EXPECT_EQ(err(R"({"force_cap": 40})"), "my.json: /force_cap: unknown field");
  EXPECT_EQ(err(R"({"force_cap_n": "forty"})"), "my.json: /force_cap_n: expected a number");
  EXPECT_EQ(err(R"({"force_cap_n": 151})"), "my.json: /force_cap_n: 151 is outside (0, 150] N");
  EXPECT_EQ(err(R"({"default_mode": "firm"})"), "my.json: /default_mode: expected \"zero\", \"soft\" or \"hard\"");
  EXPECT_EQ(err(R"({"tick_rate_hz": 1000.5})"), "my.json: /tick_rate_hz: 1000.5 is not a whole number in 100..10000");
  EXPECT_EQ(err(R"({"loss_window_cycles": 40, "loss_window_missing": 40})"),
            "my.json: /loss_window_missing: 40 of loss_window_cycles 40: expected both 0 (the board's window) or 1 <= "
            "missing < cycles");
  EXPECT_EQ(err(R"({"loss_window_cycles": 256})"), "my.json: /loss_window_cycles: 256 is outside 0..255");
  EXPECT_EQ(err(R"({"stiffness_n_per_m": [1, 2]})"),
            "my.json: /stiffness_n_per_m: expected a number, a diagonal [a, b, c] or 3 rows of 3 numbers");
  EXPECT_EQ(err(R"({"stiffness_n_per_m": [[1, 0, 0], [0, 1, 0], [0, "x", 1]]})"),
            "my.json: /stiffness_n_per_m/2/1: expected a number");
  EXPECT_EQ(err(R"({"damping_ns_per_m": [[30, 40, 0], [40, 30, 0], [0, 0, 30]]})"),
            "my.json: /damping_ns_per_m: not positive definite");
  EXPECT_EQ(err(R"({"format": "pvg-guide-set"})"), "my.json: /format: expected \"pvg-controller-params\"");
  EXPECT_EQ(err("{ nope"), "my.json: (top level): not valid JSON (byte 4): parse error at line 1, column 4: syntax "
                           "error while parsing object key - invalid literal; last read: '{ no'; expected string literal");
  // What nlohmann::json would throw on (an abort before issue 15) or take silently.
  EXPECT_EQ(err(R"({"force_cap_n": 1e400})"),
            "my.json: /force_cap_n: not valid JSON (byte 21): number overflow parsing '1e400'");
  EXPECT_EQ(err(R"({"format": 7})"), "my.json: /format: expected a string");
  EXPECT_EQ(err(R"({"version": 4294967297})"), "my.json: /version: this pvg reads version 1, not 4294967297");
  EXPECT_EQ(err(R"({"tick_rate_hz": 4294968296})"), "my.json: /tick_rate_hz: 4294968296 is outside 100..10000");
  EXPECT_EQ(err(R"({"tick_rate_hz": -1000})"), "my.json: /tick_rate_hz: -1000 is outside 100..10000");
  EXPECT_EQ(err(R"({"force_cap_n": 10, "force_cap_n": 1000})"), "my.json: /force_cap_n: key \"force_cap_n\" appears twice");
  ControllerParams<double> p;
  EXPECT_NE(host::read_params_json("/nonexistent/p.json", p).find("/nonexistent/p.json"), std::string::npos);
}

// ---- inspector ----
TEST(HostImageInspect, ReportsAValidImage) {
  const std::vector<std::uint8_t> img = pack(bundled_guides());
  const host::ImageReport r = host::inspect_image(img);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r.guides.size(), 2u);
  EXPECT_EQ(r.guides[0].name, "lower shelf");
  EXPECT_EQ(r.guides[1].gaussians, 5);
  ASSERT_TRUE(r.guides[1].has_rail);
  EXPECT_NEAR(r.guides[1].rail_end_m[2], 0.62, 0.02) << "the upper shelf's rail ends at the upper shelf";
  const std::string text = host::report_text(r, "g.img");
  EXPECT_NE(text.find("verdict: valid"), std::string::npos) << text;
  EXPECT_NE(text.find("'upper shelf'"), std::string::npos) << text;
  EXPECT_NE(text.find("sequence 42, created 2023-11-14T22:13:20Z"), std::string::npos) << text;

  const nlohmann::json j = nlohmann::json::parse(host::report_json(r, "g.img"));
  EXPECT_TRUE(j["valid"].get<bool>());
  EXPECT_EQ(j["verdict"]["reason"], "ok");
  EXPECT_EQ(j["header"]["total_size"].get<std::size_t>(), img.size());
  EXPECT_EQ(j["guides"].size(), 2u);
  EXPECT_EQ(j["params"]["default_mode"], "hard");
  EXPECT_EQ(j["chain"]["joints"].size(), 7u);
  EXPECT_EQ(j["sections"][2]["name"], "guides");
}

TEST(HostImageInspect, ReportsDamageWithTheValidatorsReasonAndStillShowsTheClaims) {
  std::vector<std::uint8_t> img = pack(bundled_guides());
  img[800] ^= 0x20;
  const host::ImageReport r = host::inspect_image(img);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.verdict.error.reason, image::Reason::hash_mismatch);
  EXPECT_EQ(r.guides.size(), 2u) << "the claimed guides are still listed";
  EXPECT_FALSE(r.guides[0].has_rail) << "but not evaluated";
  const nlohmann::json j = nlohmann::json::parse(host::report_json(r, "bad.img"));
  EXPECT_FALSE(j["valid"].get<bool>());
  EXPECT_EQ(j["verdict"]["reason"], "hash_mismatch");
  EXPECT_NE(host::report_text(r, "bad.img").find("INVALID"), std::string::npos);

  img.resize(30);
  const host::ImageReport tiny = host::inspect_image(img);
  EXPECT_EQ(tiny.verdict.error.reason, image::Reason::truncated_header);
  EXPECT_FALSE(tiny.header_read);
  EXPECT_NO_THROW((void)host::report_json(tiny, "tiny.img"));
}

TEST(HostImageInspect, DescribesContentErrorsWithTheGuideName) {
  std::vector<std::uint8_t> img = pack(bundled_guides());
  // Guide 1's first Gaussian: make its prior > 1, re-hash.
  const host::ImageReport r = host::inspect_image(img);
  const std::size_t at = r.guides[1].offset + image::kGuideHeadBytes;
  put_le<std::uint32_t>(img, at, float_bits(0.25f));
  reseal_bytes(img);
  const image::ImageCheck check = image::check_image<DefaultLimits>(img);
  ASSERT_EQ(check.error.reason, image::Reason::prior_out_of_range);
  const std::string text = host::describe_image_error(check.error, img);
  EXPECT_NE(text.find("'upper shelf' id 2, Gaussian 0"), std::string::npos) << text;
  EXPECT_NE(text.find("prior_out_of_range, code 73"), std::string::npos) << text;
}

}  // namespace
}  // namespace pvg::test
