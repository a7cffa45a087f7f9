#include "synthetic_image.hpp"

#include <cmath>
#include <memory>
#include <numbers>

#include "pvg/gmr/model.hpp"
#include "pvg/guide/params.hpp"
#include "pvg/image/convert.hpp"
#include "pvg/image/fixed_form_pack.hpp"
#include "pvg/image/validate.hpp"
#include "pvg/robot/chain.hpp"

namespace pvg::test {

namespace {

// Joint origins of a Franka-Panda-like arm (URDF xyz and roll), masses and centres of mass.
struct JointOrigin {
  double x, y, z, roll, mass, com_z;
};
constexpr JointOrigin kPanda[] = {
    {0, 0, 0.333, 0, 4.97, -0.07},      {0, 0, 0, -std::numbers::pi / 2, 0.65, 0.03},
    {0, -0.316, 0, std::numbers::pi / 2, 3.23, -0.06}, {0.0825, 0, 0, std::numbers::pi / 2, 3.59, 0.03},
    {-0.0825, 0.384, 0, -std::numbers::pi / 2, 1.23, -0.11}, {0, 0, 0, std::numbers::pi / 2, 1.67, 0.01},
    {0.088, 0, 0, std::numbers::pi / 2, 0.74, 0.08},
};

JointSpec<float> joint(int i) {
  const JointOrigin& o = kPanda[i % 7];
  JointSpec<double> j;
  j.origin_rotation = axis_rotation<double>(Vec3<double>::UnitX(), o.roll);
  j.origin_position = Vec3<double>(o.x, o.y, o.z + (i >= 7 ? 0.1 : 0.0));
  j.axis = Vec3<double>::UnitZ();
  j.link_mass_kg = o.mass;
  j.link_com_m = Vec3<double>(0.0, 0.01, o.com_z);
  const auto c = [](double v) { return static_cast<float>(v); };
  JointSpec<float> f;
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) f.origin_rotation(r, k) = c(j.origin_rotation(r, k));
    f.origin_position(r) = c(j.origin_position(r));
    f.axis(r) = c(j.axis(r));
    f.link_com_m(r) = c(j.link_com_m(r));
  }
  f.link_mass_kg = c(j.link_mass_kg);
  return f;
}

// Gaussian e of n along a straight path from `start` to `start + travel`, computed in
// double the way precompute_gmr does, then rounded to float once.
GmrComponent<float> gaussian(int e, int n, const Vec3<double>& start, const Vec3<double>& travel) {
  const double prior = 1.0 / n;
  const double mean_s = (e + 0.5) / n;
  const double var_s = 0.25 / (n * n);
  Mat3<double> cond;
  cond << 1.2e-4, 1.0e-5, -2.0e-5,  //
      1.0e-5, 0.9e-4, 0.5e-5,       //
      -2.0e-5, 0.5e-5, 1.5e-4;
  const Vec3<double> mean_x = start + mean_s * travel;
  GmrComponent<float> g;
  g.log_prior = static_cast<float>(std::log(prior));
  g.mean_s = static_cast<float>(mean_s);
  g.inv_var_s = static_cast<float>(1.0 / var_s);
  g.log_norm_s = static_cast<float>(-0.5 * std::log(2.0 * std::numbers::pi * var_s));
  for (int i = 0; i < 3; ++i) {
    g.mean_x(i) = static_cast<float>(mean_x(i));
    g.slope(i) = static_cast<float>(travel(i));
    for (int k = 0; k < 3; ++k) g.cond_cov(i, k) = static_cast<float>(cond(i, k));
  }
  return g;
}

}  // namespace

void set_name(image::GuideHead& head, const std::string& name) {
  head.name.fill(0);
  const std::size_t n = std::min(name.size(), head.name.size());
  for (std::size_t i = 0; i < n; ++i) head.name[i] = static_cast<std::uint8_t>(name[i]);
  head.name_length = static_cast<std::uint8_t>(name.size());
}

SyntheticImage make_synthetic(const SyntheticSpec& spec) {
  SyntheticImage img;
  img.sequence = spec.sequence;
  img.created_unix_s = spec.created_unix_s;
  ChainModel<float, 16> chain;
  chain.dof = spec.dof;
  chain.tool_point_m = Vec3<float>(0.0f, 0.0f, 0.2104f);
  const Mat3<double> hand = axis_rotation<double>(Vec3<double>::UnitZ(), -std::numbers::pi / 4);  // as the Panda's
  chain.tool_rotation = hand.cast<float>();
  img.chain_head = image::chain_head_record(chain);
  // The Panda's position and velocity limits shape; the efforts of its shoulder and wrist.
  for (int i = 0; i < spec.dof; ++i) {
    const JointLimit limit{-2.8f, 2.8f, 2.6f, i < 4 ? 87.0f : 12.0f};
    img.joints.push_back(image::joint_record(joint(i), limit));
  }
  img.params = image::params_record(ControllerParams<float>{});
  for (int g = 0; g < spec.guides; ++g) {
    image::GuideHead head;
    head.id = static_cast<std::uint16_t>(10 + g);
    set_name(head, "guide " + std::to_string(g + 1));
    img.heads.push_back(head);
    const Vec3<double> start(0.31 + static_cast<double>(spec.offset_m), 0.0, 0.49);
    const Vec3<double> travel(0.2, 0.1 * (g + 1), g % 2 == 0 ? -0.18 : 0.13);
    std::vector<image::Gaussian> rows;
    for (int e = 0; e < spec.gaussians; ++e) rows.push_back(image::gaussian_record(gaussian(e, spec.gaussians, start, travel)));
    img.gaussians.push_back(rows);
  }
  return img;
}

std::vector<std::uint8_t> SyntheticImage::encode() const {
  std::vector<image::GuideRecords> guides;
  for (std::size_t g = 0; g < heads.size(); ++g) guides.push_back({heads[g], gaussians[g]});
  image::ImageRecords in;
  in.signed_image = signed_image;
  in.security_version = security_version;
  in.signer = signer;
  in.flags = flags;
  in.sequence = sequence;
  in.created_unix_s = created_unix_s;
  in.chain_head = chain_head;
  in.joints = joints;
  in.params = params;
  in.guides = guides;
  in.fixed_form = fixed_form;
  std::vector<std::uint8_t> out(image::encoded_size(in));
  const image::EncodeResult r = image::encode_image(in, out);
  out.resize(r.status == image::EncodeStatus::ok ? r.size : 0);
  return out;
}

SyntheticImage records_of(const image::ImageModel<DefaultLimits>& model) {
  SyntheticImage img;
  img.flags = model.header.flags & ~image::kFlagFixedForm;  // a model keeps no fixed-point form
  img.sequence = model.header.sequence;
  img.created_unix_s = model.header.created_unix_s;
  img.chain_head = image::chain_head_record(model.chain);
  for (int j = 0; j < model.chain.dof; ++j) {
    img.joints.push_back(image::joint_record(model.chain.joints[static_cast<std::size_t>(j)],
                                             model.joint_limits.joints[static_cast<std::size_t>(j)],
                                             model.drives.drives[static_cast<std::size_t>(j)]));
  }
  img.params = image::params_record(model.params);
  for (int g = 0; g < model.guide_count; ++g) {
    const auto& guide = model.guides[static_cast<std::size_t>(g)];
    image::GuideHead head;
    head.id = guide.id;
    set_name(head, guide.name.data());
    img.heads.push_back(head);
    std::vector<image::Gaussian> rows;
    for (int e = 0; e < guide.gmr.count; ++e) {
      rows.push_back(image::gaussian_record(guide.gmr.components[static_cast<std::size_t>(e)]));
    }
    img.gaussians.push_back(rows);
  }
  return img;
}

void reseal(std::vector<std::uint8_t>& image) { image::seal_image(image); }

void add_fixed_form(SyntheticImage& img) {
  img.fixed_form.clear();
  const std::vector<std::uint8_t> plain = img.encode();
  const auto model = std::make_unique<image::ImageModel<DefaultLimits>>();
  if (!image::load_image<DefaultLimits>(plain, *model).ok()) return;
  std::vector<std::uint8_t> form(image::max_fixed_form_bytes<DefaultLimits>());
  const image::FixedFormResult r = image::make_fixed_form(*model, form);
  if (!r.ok()) return;
  form.resize(r.size);
  img.fixed_form = form;
}

}  // namespace pvg::test
