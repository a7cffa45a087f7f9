#include "pvg/host/image_writer.hpp"

#include <cstdio>
#include <ctime>
#include <memory>
#include <span>
#include <set>

#include "pvg/host/atomic_write.hpp"
#include "pvg/host/image_inspect.hpp"
#include "pvg/host/read_file.hpp"
#include "pvg/host/params_json.hpp"
#include "pvg/host/urdf_chain.hpp"
#include "pvg/app/image_rules.hpp"
#include "pvg/image/convert.hpp"
#include "pvg/image/encode.hpp"
#include "pvg/image/fixed_form_pack.hpp"
#include "pvg/image/validate.hpp"

namespace pvg::host {
namespace {

std::string guide_label(const std::string& source, const Guide& g, std::size_t index) {
  return (source.empty() ? "" : source + ": ") + "guides[" + std::to_string(index) + "] '" + g.name + "' (id " +
         std::to_string(g.id) + ")";
}

std::string check_limits(const PackLimits& l) {
  const auto one = [](const char* name, int v, int build_max, const char* option) -> std::string {
    if (v < 1) return std::string(name) + " must be at least 1";
    if (v > build_max) {
      return std::string(name) + " " + std::to_string(v) + " is above this build's limit " +
             std::to_string(build_max) + " (" + option + ")";
    }
    return {};
  };
  if (auto e = one("max_guides", l.max_guides, config::kMaxGuides, "PVG_MAX_GUIDES"); !e.empty()) return e;
  if (auto e = one("max_gaussians", l.max_gaussians, config::kMaxGaussians, "PVG_MAX_GAUSSIANS"); !e.empty()) return e;
  return one("max_dof", l.max_dof, config::kMaxDof, "PVG_MAX_DOF");
}

// The joints' limits for the image, or an error naming the joint and field.
std::string joint_limits(const UrdfChain& robot, const std::vector<JointLimitOverride>& overrides,
                         std::vector<JointLimit>& out) {
  const int dof = robot.chain.dof;
  out.clear();
  for (int j = 0; j < dof; ++j) {
    const host::JointLimits& l = j < static_cast<int>(robot.joints.size()) ? robot.joints[static_cast<std::size_t>(j)]
                                                                          : host::JointLimits{};
    out.push_back({static_cast<float>(l.lower_rad), static_cast<float>(l.upper_rad), static_cast<float>(l.velocity_radps),
                   static_cast<float>(l.effort_nm)});
  }
  for (const JointLimitOverride& o : overrides) {
    if (o.joint < 0 || o.joint >= dof) {
      return "--joint-limit: joint " + std::to_string(o.joint + 1) + " is not one of the chain's " + std::to_string(dof);
    }
    JointLimit& l = out[static_cast<std::size_t>(o.joint)];
    const auto v = static_cast<float>(o.value);
    if (o.field == "lower") l.lower_rad = v;
    else if (o.field == "upper") l.upper_rad = v;
    else if (o.field == "velocity") l.velocity_radps = v;
    else if (o.field == "effort") l.effort_nm = v;
    else return "--joint-limit: unknown field '" + o.field + "' (lower, upper, velocity or effort)";
  }
  for (int j = 0; j < dof; ++j) {
    const JointLimit& l = out[static_cast<std::size_t>(j)];
    if (!is_valid(l)) {
      const std::string name = j < static_cast<int>(robot.joints.size()) ? robot.joints[static_cast<std::size_t>(j)].name : "";
      char text[200];
      std::snprintf(text, sizeof text, "lower %g, upper %g [rad], velocity %g [rad/s], effort %g [N m]",
                    static_cast<double>(l.lower_rad), static_cast<double>(l.upper_rad),
                    static_cast<double>(l.velocity_radps), static_cast<double>(l.effort_nm));
      return "joint " + std::to_string(j + 1) + " '" + name + "': limits " + text +
             ": lower must be below upper and velocity and effort positive (URDF <limit>, or --joint-limit " +
             std::to_string(j + 1) + ":FIELD=VALUE)";
    }
  }
  return {};
}

}  // namespace

std::uint32_t default_sequence(std::chrono::system_clock::time_point now) {
  const auto tenths = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() / 100 -
                      kSequenceEpochUnixS * 10;
  if (tenths < 1) return 1;  // a clock before 2025
  if (tenths >= kReservedSequence) return kReservedSequence - 1;
  return static_cast<std::uint32_t>(tenths);
}

std::string sequence_after(std::uint32_t previous, std::uint32_t& next) {
  if (previous >= kReservedSequence - 1) {
    return "the previous image's sequence " + std::to_string(previous) + " has no successor (4294967295 is reserved)";
  }
  next = previous + 1;
  return {};
}

std::string sequence_after_file(const std::string& path, std::uint32_t& next) {
  std::string bytes, error;
  if (!read_file(path, bytes, error, image::max_image_bytes<DefaultLimits>())) return error;
  const ImageReport r = inspect_image({reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()});
  if (!r.verdict.ok()) {
    return path + ": not a valid image (" + std::string(image::to_string(r.verdict.error.reason)) + " at byte " +
           std::to_string(r.verdict.error.offset) + ")";
  }
  if (std::string e = sequence_after(r.header.sequence, next); !e.empty()) return path + ": " + e;
  return {};
}

namespace {

// The fixed-point form of `plain` (a valid image without one), converted from its float32
// values by the loader an FPU-less board would run (image/fixed_form_pack.hpp).
std::string fixed_form_of(std::span<const std::uint8_t> plain, std::vector<std::uint8_t>& out) {
  const auto model = std::make_unique<image::ImageModel<DefaultLimits>>();
  if (!image::load_image<DefaultLimits>(plain, *model).ok()) return "the image does not load back";
  out.assign(image::max_fixed_form_bytes<DefaultLimits>(), 0);
  const image::FixedFormResult r = image::make_fixed_form(*model, out);
  if (r.error != fixed::LoadError::ok) {
    const std::string what = r.guide >= 0
        ? "guide " + std::to_string(model->guides[static_cast<std::size_t>(r.guide)].id) + " (" +
              model->guides[static_cast<std::size_t>(r.guide)].name.data() + ")"
        : (r.chain ? "the robot chain" : "the controller parameters");
    return what + ": " + fixed::to_string(r.error);
  }
  if (!r.ok()) return "the fixed-point form cannot be encoded";
  out.resize(r.size);
  return {};
}

}  // namespace

std::string build_image(const GuideSet& set, const UrdfChain& robot, const PackOptions& options,
                        std::vector<std::uint8_t>& image) {
  const HostChain& chain = robot.chain;
  const PackLimits& limits = options.limits;
  if (std::string e = check_limits(limits); !e.empty()) return "pack limits: " + e;
  if (std::string e = check_params(options.params); !e.empty()) return "controller parameters: " + e;
  const std::string set_label = options.guides_source.empty() ? "the guide set" : options.guides_source;
  if (set.guides.empty()) return set_label + ": no guides";
  if (static_cast<int>(set.guides.size()) > limits.max_guides) {
    return set_label + ": " + std::to_string(set.guides.size()) + " guides; the image is packed for at most " +
           std::to_string(limits.max_guides) + " (max_guides)";
  }
  if (chain.dof < 1) return "the robot chain has no joints";
  if (chain.dof > limits.max_dof) {
    return "the robot chain has " + std::to_string(chain.dof) + " joints; the image is packed for at most " +
           std::to_string(limits.max_dof) + " (max_dof)";
  }

  // Guides: regression form in double, then float32 once.
  std::vector<image::GuideHead> heads;
  std::vector<std::vector<image::Gaussian>> gaussians;
  std::set<int> ids;
  for (std::size_t i = 0; i < set.guides.size(); ++i) {
    const Guide& g = set.guides[i];
    const std::string label = guide_label(options.guides_source, g, i);
    const auto n = static_cast<int>(g.gmm.components.size());
    if (n > limits.max_gaussians) {
      return label + " has " + std::to_string(n) + " Gaussians; the image is packed for at most " +
             std::to_string(limits.max_gaussians) + " per guide (max_gaussians)";
    }
    if (g.id < 0 || g.id > 0xFFFF) return label + ": the id must be in 0..65535";
    if (!ids.insert(g.id).second) return label + ": another guide has the same id";
    if (g.name.size() > image::kNameBytes) {
      return label + ": the name is " + std::to_string(g.name.size()) + " bytes; an image holds at most " +
             std::to_string(image::kNameBytes);
    }
    CoreGmr gmr;
    if (std::string e = precompute_gmr(g.gmm, gmr); !e.empty()) return label + ": " + e;
    const GmrModel<float, config::kMaxGaussians> f = convert_model<float>(gmr);
    image::GuideHead head;
    head.id = static_cast<std::uint16_t>(g.id);
    head.name_length = static_cast<std::uint8_t>(g.name.size());
    for (std::size_t k = 0; k < g.name.size(); ++k) head.name[k] = static_cast<std::uint8_t>(g.name[k]);
    heads.push_back(head);
    std::vector<image::Gaussian> rows;
    for (int e = 0; e < f.count; ++e) rows.push_back(image::gaussian_record(f.components[static_cast<std::size_t>(e)]));
    gaussians.push_back(std::move(rows));
  }

  std::vector<JointLimit> limits_f;
  if (std::string e = joint_limits(robot, options.joint_limits, limits_f); !e.empty()) return e;
  const ChainModel<float, config::kMaxDof> chain_f = convert_chain<float>(chain);
  std::vector<image::Joint> joints;
  if (!options.drives.empty() && static_cast<int>(options.drives.size()) != chain_f.dof) {
    return "drives: " + std::to_string(options.drives.size()) + " for " + std::to_string(chain_f.dof) + " joints";
  }
  for (int j = 0; j < chain_f.dof; ++j) {
    const auto jj = static_cast<std::size_t>(j);
    const DriveSpec drive = options.drives.empty() ? DriveSpec{} : options.drives[jj];
    if (!is_valid(drive)) return "joint " + std::to_string(j + 1) + ": the drive's settings are not valid";
    joints.push_back(image::joint_record(chain_f.joints[jj], limits_f[jj], drive));
  }

  std::vector<image::GuideRecords> guides;
  for (std::size_t i = 0; i < heads.size(); ++i) guides.push_back({heads[i], gaussians[i]});
  image::ImageRecords in;
  in.created_unix_s = options.created_unix_s.value_or(static_cast<std::uint64_t>(std::time(nullptr)));
  in.sequence = options.sequence.value_or(default_sequence(std::chrono::system_clock::now()));
  if (in.sequence == kReservedSequence) {
    return "sequence 4294967295 (0xFFFFFFFF) is reserved: no image could ever replace it; use a smaller one";
  }
  if (options.security_version != 0 && !options.signer) {
    return "security version " + std::to_string(options.security_version) +
           ": only a signed image carries one (--sign KEY); an unsigned image's is 0";
  }
  if (options.signer) {
    in.signed_image = true;
    in.security_version = options.security_version;
    in.signer = options.signer->public_key;
  }
  in.chain_head = image::chain_head_record(chain_f);
  in.joints = joints;
  in.params = image::params_record(convert_params<float>(options.params));
  in.guides = guides;

  std::vector<std::uint8_t> fixed_form;
  if (options.fixed_form) {
    // Converted from the float32 values as packed (an unsigned copy of the image, loaded
    // back), then laid after the guides.
    image::ImageRecords plain = in;
    plain.signed_image = false;
    plain.security_version = 0;
    std::vector<std::uint8_t> plain_bytes(image::encoded_size(plain));
    if (image::encode_image(plain, plain_bytes).status != image::EncodeStatus::ok) return "the content cannot be encoded";
    if (std::string e = fixed_form_of(plain_bytes, fixed_form); !e.empty()) {
      return "the fixed-point form (--fixed-form): " + e;
    }
    in.fixed_form = fixed_form;
  }
  std::vector<std::uint8_t> bytes(image::encoded_size(in));
  if (const image::EncodeResult r = image::encode_image(in, bytes); r.status != image::EncodeStatus::ok) {
    return "the content cannot be encoded";
  }
  if (options.signer) {
    std::array<std::uint8_t, 64> signature{};
    const std::span<const std::uint8_t> message(bytes.data(), image::signed_bytes(bytes));
    if (std::string e = sign_message(*options.signer, message, signature); !e.empty()) return e;
    if (!image::sign_image(bytes, signature)) return "the signed image has no signature section";
  }
  // The firmware's own verdict, in float32, before anything leaves the host.
  const image::ImageCheck check = image::check_image<DefaultLimits>(bytes);
  if (!check.ok()) {
    return "the firmware validator refuses the packed image: " + describe_image_error(check.error, bytes);
  }
  if (options.board_check) {
    if (const image::ImageError e = board_verdict(bytes); !e.ok()) {
      return "the app would refuse the packed image on " + default_board_text(chain_f.dof) + ": " +
             describe_image_error(e, bytes);
    }
  }
  image = std::move(bytes);
  return {};
}

std::string build_image(const GuideSet& set, const RobotSource& robot, const PackOptions& options,
                        std::vector<std::uint8_t>& image) {
  UrdfChain urdf;
  UrdfError error;
  if (!load_urdf_chain(robot.urdf_path, robot.root_link, robot.tip_link, urdf, error)) return error.message;
  if (urdf.chain.dof > options.limits.max_dof) {
    return robot.urdf_path + ": the chain " + robot.root_link + " → " + robot.tip_link + " has " +
           std::to_string(urdf.chain.dof) + " joints; the image is packed for at most " +
           std::to_string(options.limits.max_dof) + " (max_dof)";
  }
  return build_image(set, urdf, options, image);
}

std::string write_image_file(const std::string& path, const GuideSet& set, const RobotSource& robot,
                             const PackOptions& options) {
  std::vector<std::uint8_t> image;
  if (std::string e = build_image(set, robot, options, image); !e.empty()) return e;
  return write_file_atomically(path, std::string_view(reinterpret_cast<const char*>(image.data()), image.size()));
}

}  // namespace pvg::host
