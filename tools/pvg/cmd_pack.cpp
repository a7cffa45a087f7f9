// `pvg pack`: a trained guide set + the robot's URDF + controller parameters → a flash
// image (docs/image-format.md). Parameters: ControllerParams' defaults, then a params
// JSON file (--params), then the options given here.
#include <cstdio>
#include <optional>
#include <string>

#include "bundled_data.hpp"
#include "pvg/eds/read.hpp"
#include "pvg/eds/standard_profile.hpp"
#include "cli_support.hpp"
#include "commands.hpp"
#include "pvg/host/atomic_write.hpp"
#include "pvg/host/guide_set.hpp"
#include "pvg/host/image_inspect.hpp"
#include "pvg/host/image_writer.hpp"
#include "pvg/host/params_json.hpp"

namespace pvg::cli {

namespace {
struct PackArgs {
  std::string guides_path;
  std::string output_path;
  std::string params_path;
  host::RobotSource robot;
  host::PackLimits limits;
  std::optional<double> stiffness, damping, cov_floor, force_cap, torque_step, phase_reg, phase_rate;
  std::optional<std::uint32_t> tick_rate, sequence;
  std::string previous;  // --previous IMAGE: sequence = its + 1
  std::optional<std::uint64_t> created;
  std::string mode;
  std::vector<std::string> joint_limits;  // J:FIELD=VALUE
  std::vector<std::string> drive_eds;     // FILE or J=FILE
  std::vector<std::string> encoders;      // [J=]COUNTS[,gear=NUM/DEN][,si]
  std::string bus = "fd";
  bool e2e = false;
  bool no_board_check = false;
  bool fixed_form = false;              // --fixed-form
  std::string sign_key;                 // --sign KEY
  std::uint32_t security_version = 0;   // --security-version N
};

// --drive-eds: every joint's drive must be able to run the standard profile as the image's
// app will configure it (node j+1, the bus, E2E, the shared command on fd); all reasons of
// every file are reported.
std::vector<DriveSpec> check_drive_eds(const PackArgs& a, int dof) {
  const std::vector<std::string> eds_of = per_joint_files("pack", "--drive-eds", a.drive_eds, dof);
  std::string problems;
  std::vector<DriveSpec> specs(static_cast<std::size_t>(dof));
  for (int j = 0; j < dof; ++j) {
    const std::string& path = eds_of[static_cast<std::size_t>(j)];
    if (path.empty()) continue;
    const eds::EdsReadResult r = eds::read_eds_file(path);
    std::vector<eds::Diagnostic> found = r.errors;
    if (found.empty()) {
      eds::ProfileOptions o;
      o.bus = a.bus == "classic" ? can::BusProfile::classic : can::BusProfile::fd;
      o.e2e = a.e2e;
      o.node = static_cast<std::uint8_t>(j + 1);
      found = eds::check_standard_profile(r.description, o);
      DriveSpec& s = specs[static_cast<std::size_t>(j)];
      s.vendor_id = r.description.device.vendor_number;
      s.product_code = r.description.device.product_number;
      s.flags = drive_flag::kCheckIdentity | (a.e2e ? drive_flag::kE2e : 0u);
    }
    for (const eds::Diagnostic& d : found) problems += "\n  joint " + std::to_string(j + 1) + ": " + eds::to_string(d);
  }
  if (!problems.empty()) cli::fail("pack", "the standard CiA 402 profile cannot be configured on a drive:" + problems);
  return specs;
}

// One --encoder value: "[J=]COUNTS[,gear=NUM/DEN][,si]" (J from 1; none: every joint).
struct EncoderSetting {
  int joint = -1;  // -1: every joint
  std::uint32_t counts_per_rev = 0;
  std::uint16_t gear_num = 1, gear_den = 1;
  bool si = false;
};

std::string parse_encoder(const std::string& text, int dof, EncoderSetting& out) {
  const std::string usage = "--encoder '" + text +
                            "': expected [J=]COUNTS[,gear=NUM/DEN][,si], e.g. 5=4096,gear=100/1 (J from 1 to " +
                            std::to_string(dof) + "; COUNTS per motor revolution, 1..2147483647; NUM, DEN 1..65535)";
  const auto whole = [](const std::string& t, std::uint64_t max, std::uint64_t& v) {
    if (t.empty() || t.size() > 10 || t.find_first_not_of("0123456789") != std::string::npos) return false;
    v = std::stoull(t);
    return v >= 1 && v <= max;
  };
  std::vector<std::string> parts;
  for (std::size_t from = 0;;) {
    const auto comma = text.find(',', from);
    parts.push_back(text.substr(from, comma - from));
    if (comma == std::string::npos) break;
    from = comma + 1;
  }
  std::uint64_t v = 0;
  if (const auto eq = parts[0].find('='); eq != std::string::npos) {
    if (!whole(parts[0].substr(0, eq), static_cast<std::uint64_t>(dof), v)) return usage;
    out.joint = static_cast<int>(v) - 1;
    parts[0] = parts[0].substr(eq + 1);
  }
  if (!whole(parts[0], 0x7FFFFFFF, v)) return usage;
  out.counts_per_rev = static_cast<std::uint32_t>(v);
  for (std::size_t k = 1; k < parts.size(); ++k) {
    if (parts[k] == "si") {
      out.si = true;
    } else if (parts[k].rfind("gear=", 0) == 0) {
      const std::string ratio = parts[k].substr(5);
      const auto slash = ratio.find('/');
      std::uint64_t num = 0, den = 0;
      if (slash == std::string::npos || !whole(ratio.substr(0, slash), 0xFFFF, num) ||
          !whole(ratio.substr(slash + 1), 0xFFFF, den)) {
        return usage;
      }
      out.gear_num = static_cast<std::uint16_t>(num);
      out.gear_den = static_cast<std::uint16_t>(den);
    } else {
      return usage;
    }
  }
  // The app converts counts itself unless the drive does: a joint revolution must then be
  // a whole number of counts (app/config.hpp joint_counts_per_rev).
  const std::uint64_t per_joint = std::uint64_t{out.counts_per_rev} * out.gear_num;
  if (!out.si && (per_joint % out.gear_den != 0 || per_joint / out.gear_den > 0x7FFFFFFF)) {
    return "--encoder '" + text + "': " + std::to_string(out.counts_per_rev) + " counts x " + std::to_string(out.gear_num) +
           "/" + std::to_string(out.gear_den) + " is not a whole number of counts per joint revolution below 2^31 (use ,si if the drive converts)";
  }
  return {};
}

// The image's drive fields: --drive-eds's identity and E2E, then --encoder's settings
// (later values for the same joint replace earlier ones).
std::vector<DriveSpec> drive_specs(const PackArgs& a, int dof) {
  std::vector<DriveSpec> specs = a.drive_eds.empty() ? std::vector<DriveSpec>(static_cast<std::size_t>(dof))
                                                     : check_drive_eds(a, dof);
  for (const std::string& text : a.encoders) {
    EncoderSetting e;
    if (std::string why = parse_encoder(text, dof, e); !why.empty()) cli::fail("pack", why);
    for (int j = 0; j < dof; ++j) {
      if (e.joint >= 0 && e.joint != j) continue;
      DriveSpec& s = specs[static_cast<std::size_t>(j)];
      s.counts_per_rev = e.counts_per_rev;
      s.gear_num = e.gear_num;
      s.gear_den = e.gear_den;
      s.flags = e.si ? (s.flags | drive_flag::kSiUnits) : (s.flags & ~drive_flag::kSiUnits);
    }
  }
  return specs;
}

// "J:FIELD=VALUE" (J from 1) as an override of one joint limit value, or an error.
std::string parse_joint_limit(const std::string& text, host::JointLimitOverride& out) {
  const std::string usage = "--joint-limit '" + text + "': expected J:FIELD=VALUE, e.g. 5:effort=10 (J from 1; FIELD lower, upper [rad], velocity [rad/s] or effort [N m])";
  const auto colon = text.find(':'), eq = text.find('=');
  if (colon == std::string::npos || eq == std::string::npos || eq < colon) return usage;
  try {
    std::size_t used = 0;
    const int joint = std::stoi(text.substr(0, colon), &used);
    if (used != colon || joint < 1) return usage;
    const std::string value = text.substr(eq + 1);
    out.value = std::stod(value, &used);
    if (used != value.size()) return usage;
    out.joint = joint - 1;
    out.field = text.substr(colon + 1, eq - colon - 1);
  } catch (const std::exception&) {
    return usage;
  }
  return {};
}

[[noreturn]] void fail(const std::string& message) { cli::fail("pack", message); }

// The latest creation time an image may claim: 9999-12-31 23:59:59 UTC [s since 1970].
constexpr std::uint64_t kMaxCreatedUnixS = 253402300799;
}  // namespace

void add_pack_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("pack", "Pack a guide set, a robot URDF and controller parameters into a flash image");
  static PackArgs a;
  a.robot.urdf_path = cli::bundled_data("robots/panda_like.urdf");
  cmd->add_option("--guides", a.guides_path, "Trained guide set (JSON)")->required()->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", a.output_path, "Image file to write (replaced atomically)")->required();
  cmd->add_option("--urdf", a.robot.urdf_path, "Robot description")->check(CLI::ExistingFile)->capture_default_str();
  cmd->add_option("--root", a.robot.root_link, "First link of the chain")->capture_default_str();
  cmd->add_option("--tip", a.robot.tip_link, "Link carrying the guided point")->capture_default_str();
  cmd->add_option("--params", a.params_path, "Controller parameters (JSON); options below override it")
      ->check(CLI::ExistingFile);
  cmd->add_option("--stiffness", a.stiffness, "K, isotropic [N/m]");
  cmd->add_option("--damping", a.damping, "B, isotropic [N s/m]");
  cmd->add_option("--cov-floor", a.cov_floor, "Covariance floor added to every guide [m^2]");
  cmd->add_option("--force-cap", a.force_cap, "Largest guide force at the hand [N]");
  cmd->add_option("--torque-step", a.torque_step, "Largest torque change per joint per tick [Nm]");
  cmd->add_option("--phase-regularisation", a.phase_reg, "Phase dynamics regularisation lambda [N s]");
  cmd->add_option("--max-phase-rate", a.phase_rate, "Largest phase speed [1/s]");
  cmd->add_option("--tick-rate", a.tick_rate, "Controller tick rate [Hz]")
      ->transform(whole_number(ParamRanges::kMinTickRate, ParamRanges::kMaxTickRate));
  cmd->add_option("--mode", a.mode, "Mode at start")->check(CLI::IsMember({"zero", "soft", "hard"}));
  cmd->add_option("--drive-eds", a.drive_eds,
                  "Check that the standard CiA 402 profile can be configured on the joints' drives: their EDS, FILE "
                  "for every joint or J=FILE (repeatable)");
  cmd->add_option("--bus", a.bus, "--drive-eds: the bus the drives run")->check(CLI::IsMember({"fd", "classic"}))
      ->capture_default_str();
  cmd->add_flag("--e2e", a.e2e, "--drive-eds: the drives map pvg's E2E header");
  cmd->add_option("--encoder", a.encoders,
                  "A joint drive's encoder: [J=]COUNTS[,gear=NUM/DEN][,si] (COUNTS per motor revolution; NUM motor "
                  "revolutions per DEN joint revolutions; si: the drive converts, 0x608F/0x6091 written at start-up); "
                  "without J every joint; repeatable");
  cmd->add_option("--joint-limit", a.joint_limits,
                  "Replace one joint limit of the URDF: J:FIELD=VALUE (J from 1; FIELD lower, upper [rad], velocity "
                  "[rad/s], effort [N m]); repeatable");
  auto* sequence = cmd->add_option("--sequence", a.sequence,
                                   "Sequence number, 0..4294967294 (default: tenths of a second since 2025, or --previous's + 1)")
                       ->transform(whole_number(0, UINT32_MAX));
  cmd->add_option("--previous", a.previous, "The image this one replaces: the sequence becomes its + 1")
      ->check(CLI::ExistingFile)
      ->excludes(sequence);
  cmd->add_option("--created", a.created, "Creation time [s since 1970 UTC] (default: now)")
      ->transform(whole_number(0, kMaxCreatedUnixS));
  cmd->add_flag("--no-board-check", a.no_board_check,
                "Do not refuse what the app would refuse on the default board (one drive per joint, CAN FD, standard "
                "profile: docs/image-format.md, \"The board's rules\"); for another board");
  cmd->add_option("--sign", a.sign_key,
                  "Sign with this Ed25519 private key (pvg keygen): a format-3 image with a signature section");
  cmd->add_flag("--fixed-form", a.fixed_form,
                "Also carry the fixed-point form of the parameters, chain and guides, for boards without an FPU "
                "(docs/image-format.md, \"Fixed-point form\")");
  cmd->add_option("--security-version", a.security_version,
                  "Anti-rollback: the board refuses the image below its security counter and raises the counter to "
                  "it when the image is confirmed (needs --sign; default 0)")
      ->transform(whole_number(0, UINT32_MAX));
  cmd->add_option("--max-guides", a.limits.max_guides, "Guides the target firmware holds")
      ->transform(whole_number(1, config::kMaxGuides))
      ->capture_default_str();
  cmd->add_option("--max-gaussians", a.limits.max_gaussians, "Gaussians per guide the target firmware holds")
      ->transform(whole_number(1, config::kMaxGaussians))
      ->capture_default_str();
  cmd->add_option("--max-dof", a.limits.max_dof, "Joints the target firmware holds")
      ->transform(whole_number(1, config::kMaxDof))
      ->capture_default_str();
  cmd->callback([] {
    std::vector<host::NamedFile> inputs = {{"--guides", a.guides_path}, {"--urdf", a.robot.urdf_path}};
    if (!a.params_path.empty()) inputs.push_back({"--params", a.params_path});
    if (!a.sign_key.empty()) inputs.push_back({"--sign", a.sign_key});
    check_outputs("pack", inputs, {{"-o", a.output_path}});
    host::PackOptions options;
    options.limits = a.limits;
    options.sequence = a.sequence;
    if (!a.previous.empty()) {
      std::uint32_t next = 0;
      if (std::string e = host::sequence_after_file(a.previous, next); !e.empty()) fail("--previous " + e);
      options.sequence = next;
    }
    options.created_unix_s = a.created;
    options.guides_source = a.guides_path;
    options.board_check = !a.no_board_check;
    options.fixed_form = a.fixed_form;
    if (a.security_version != 0 && a.sign_key.empty()) {
      fail("--security-version " + std::to_string(a.security_version) +
           ": only a signed image carries a security version (add --sign KEY)");
    }
    if (!a.sign_key.empty()) {
      host::SigningKey key;
      if (std::string e = host::read_signing_key(a.sign_key, key); !e.empty()) fail("--sign " + e);
      options.signer = key;
      options.security_version = a.security_version;
    }
    for (const std::string& text : a.joint_limits) {
      host::JointLimitOverride o;
      if (std::string e = parse_joint_limit(text, o); !e.empty()) fail(e);
      options.joint_limits.push_back(o);
    }
    ControllerParams<double>& p = options.params;
    if (!a.params_path.empty()) {
      if (std::string e = host::read_params_json(a.params_path, p); !e.empty()) fail(e);
    }
    if (a.stiffness) p.stiffness_n_per_m = Mat3<double>::Identity() * *a.stiffness;
    if (a.damping) p.damping_ns_per_m = Mat3<double>::Identity() * *a.damping;
    if (a.cov_floor) p.cov_floor_m2 = *a.cov_floor;
    if (a.force_cap) p.force_cap_n = *a.force_cap;
    if (a.torque_step) p.torque_step_cap_nm = *a.torque_step;
    if (a.phase_reg) p.phase_regularisation_ns = *a.phase_reg;
    if (a.phase_rate) p.max_phase_rate_per_s = *a.phase_rate;
    if (a.tick_rate) p.tick_rate_hz = *a.tick_rate;
    if (a.mode == "zero") p.default_mode = GuideMode::zero;
    if (a.mode == "soft") p.default_mode = GuideMode::soft;
    if (a.mode == "hard") p.default_mode = GuideMode::hard;

    host::GuideSet set;
    if (std::string e = host::read_guide_set(a.guides_path, set); !e.empty()) fail(e);
    std::vector<std::uint8_t> image;
    if (std::string e = host::build_image(set, a.robot, options, image); !e.empty()) fail(e);
    if (!a.drive_eds.empty() || !a.encoders.empty()) {  // the drives' identity, E2E and encoders into the image
      options.drives = drive_specs(a, host::inspect_image(image).chain_head.dof);
      if (std::string e = host::build_image(set, a.robot, options, image); !e.empty()) fail(e);
    }
    const std::string_view bytes(reinterpret_cast<const char*>(image.data()), image.size());
    if (std::string e = host::write_file_atomically(a.output_path, bytes); !e.empty()) fail(e);

    const host::ImageReport report = host::inspect_image(image);
    std::printf("wrote %s: %zu bytes, sequence %u, %zu guides, %d joints\n", a.output_path.c_str(), image.size(),
                report.header.sequence, report.guides.size(), report.chain_head.dof);
    for (const host::InspectedGuide& g : report.guides) {
      std::printf("  id %u '%s': %d Gaussians\n", static_cast<unsigned>(g.id), g.name.c_str(), g.gaussians);
    }
    if (report.signed_image) {
      std::printf("  signed: Ed25519, key id %s, security version %u\n",
                  host::key_id_hex(report.signature.key_id).c_str(), report.header.security_version);
    }
  });
}

}  // namespace pvg::cli
