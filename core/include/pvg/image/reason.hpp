// Why the validator refused an image: one code per check, a stable name for tools and
// logs, and a sentence for people. The numbers are part of the documented interface
// (docs/image-format.md, "Reason codes"): never renumber, only add.
#pragma once

#include <array>
#include <cstdint>

namespace pvg::image {

enum class Reason : std::uint8_t {
  ok = 0,
  // Framing: checked first, in this order, before any other byte is believed.
  truncated_header = 1,       // fewer bytes than the fixed header
  bad_magic = 2,              // not "PVGI"
  unsupported_version = 3,    // format_version is not one this firmware reads
  bad_header_size = 4,        // header_size is not the header this version defines
  total_size_too_small = 5,   // total_size cannot hold a header and a trailer
  image_too_large = 6,        // total_size beyond the largest image the firmware's Limits allow
  truncated = 7,              // fewer bytes available than total_size
  trailing_bytes = 8,         // more bytes than total_size (files must be exact)
  read_failed = 9,            // the storage could not be read
  hash_mismatch = 10,         // the SHA-256 trailer does not match the bytes before it
  // Header content (from here on the bytes are the ones the writer hashed).
  unknown_flags = 20,               // a flag bit this version does not define
  unsupported_scalar_format = 21,   // stored values are not IEEE 754 binary32
  reserved_not_zero = 22,           // a reserved byte is not zero
  no_guides = 23,                   // guide_count is 0
  too_many_guides = 24,             // guide_count above Limits::kMaxGuides
  no_gaussians = 25,                // max_gaussians is 0
  too_many_gaussians = 26,          // max_gaussians above Limits::kMaxGaussians
  no_joints = 27,                   // dof is 0
  too_many_joints = 28,             // dof above Limits::kMaxDof
  bad_section_layout = 29,          // sections not back to back in order chain, params, guides
  section_size_mismatch = 30,       // a section's size is not what its content needs
  // Chain section.
  chain_dof_mismatch = 40,              // chain dof differs from the header's
  chain_non_finite = 41,                // NaN or infinity in the chain
  chain_axis_not_unit = 42,             // a joint axis is not of unit length
  chain_rotation_not_orthonormal = 43,  // a joint origin rotation is not a rotation
  chain_value_out_of_range = 44,        // a length, mass or gravity beyond ImageRanges
  bad_joint_limit = 45,                 // a joint limit not finite, lower ≥ upper, or velocity/effort ≤ 0
  bad_drive_spec = 46,                  // a joint's drive: unknown flag, or counts without a gear ratio
  // Params section (ranges: ParamRanges in pvg/guide/params.hpp).
  stiffness_out_of_range = 50,             // K not symmetric positive definite within range
  damping_out_of_range = 51,               // B not symmetric positive definite within range
  cov_floor_out_of_range = 52,             // Σ floor outside its range
  force_cap_out_of_range = 53,             // force cap outside its range
  torque_step_out_of_range = 54,           // torque-rate limit outside its range
  phase_regularisation_out_of_range = 55,  // λ outside (0, 1e3]
  phase_rate_out_of_range = 56,            // ṡ bound outside (0, 1e3]
  tick_rate_out_of_range = 57,             // tick rate outside its range
  bad_default_mode = 58,                   // not zero, soft or hard
  params_rejected_by_core = 59,            // validate_params() refused what the checks above passed
  // Guides section.
  guide_overruns_section = 60,     // a guide record runs past the end of the section
  empty_guide = 61,                // a guide with no Gaussians
  gaussian_count_over_header = 62, // a guide with more Gaussians than the header's max_gaussians
  max_gaussians_mismatch = 63,     // no guide has the header's max_gaussians Gaussians
  bad_guide_name = 64,             // name too long, control bytes, or non-zero padding
  duplicate_guide_id = 65,         // two guides share an id
  gaussian_non_finite = 70,              // NaN or infinity in a Gaussian
  phase_variance_out_of_range = 71,      // 1/σ_S² not in (0, ImageRanges::kMaxInvPhaseVariance]
  normaliser_inconsistent = 72,          // log_norm_s is not −½ log(2π σ_S²)
  prior_out_of_range = 73,               // log π_e > 0
  priors_do_not_sum_to_one = 74,         // Σ π_e differs from 1 by more than the tolerance
  gaussian_value_out_of_range = 75,      // μ_S, μ_X, slope or covariance entry beyond ImageRanges
  covariance_not_symmetric = 76,         // C_e ≠ C_eᵀ
  covariance_not_positive_definite = 77, // C_e has an eigenvalue ≤ 0
  covariance_ill_conditioned = 78,       // C_e condition number above 1e6 (in float32)
  // The board: an image the app would refuse at boot on the board it is judged for
  // (app/image_rules.hpp: the app's own configuration check on the image's content).
  board_drive_count = 80,           // the board has not one drive per joint of the chain (or more than 15)
  board_torque_limit = 81,          // a joint without a positive torque limit on the board
  board_encoder = 82,               // a drive's counts per joint revolution not a positive whole number
  board_bus_load = 83,              // worst-case bus load above 70 % at the image's tick rate
  board_cycle_too_long = 84,        // one cycle's frames do not fit the image's SYNC period
  board_bad_bus = 85,               // the board's bit rates are invalid
  board_deadline = 86,              // the feedback deadline is shorter than the worst-case feedback time
  board_fault_timing = 87,          // hold cycles at the image's tick rate last longer than the ramp
  board_telemetry_rate = 88,        // telemetry rate above the image's tick rate
  board_tick_rate = 89,             // the image's SYNC period is not a whole number of µs
  board_e2e_mixed = 90,             // a shared command frame with the E2E header on some drives only
  board_loss_window = 91,          // the board's intermittent-loss window not 1 ≤ N < M ≤ 256 cycles
  // Params section, added later (50–59 are taken).
  bad_loss_window = 92,            // the image's intermittent-loss window: not both 0, nor 1 ≤ N < M
  // Trust (image/trust.hpp: the board's key area and security counter), checked right
  // after the hash, before any content is believed.
  unsigned_image = 93,             // a version-2 (unsigned) image on a board with a key provisioned
  bad_signature_section = 94,      // signature section: unknown algorithm, reserved bytes, or key id ≠ its key's
  unknown_signing_key = 95,        // signed by a key the board's key area does not hold
  bad_signature = 96,              // the Ed25519 signature does not verify over the signed bytes
  security_version_too_low = 97,   // below the board's security counter: a rollback
  // The board's rules, added later.
  board_escape = 98,               // the board's escape thresholds not 0 < weight < rearm weight <= 1
  // The fixed-point form (header flag kFlagFixedForm, image/fixed_form.hpp), checked last.
  fixed_form_unsupported = 99,     // its Q formats are not this firmware's
  fixed_form_layout = 100,         // its size, dof, guide count, a guide's id or Gaussian count differ from the float form's
  fixed_form_out_of_range = 101,   // a word beyond the fixed-point engine's ranges (fixed::ModelBounds, the loader's chain and parameter bounds)
  fixed_form_mismatch = 102,       // a word is not the loader's of its float32 value, or a scale not the loader's
  fixed_form_missing = 103,        // the board needs the fixed-point form (ImagePolicy) and the image has none
};

// The reasons the board's rules give (app/image_rules.hpp), not the image's content check.
constexpr bool is_board_reason(Reason r) noexcept {
  return (static_cast<int>(r) >= 80 && static_cast<int>(r) <= 91) || r == Reason::board_escape;
}
// The reasons the board's trust gives (image/trust.hpp: its key area and security counter).
constexpr bool is_trust_reason(Reason r) noexcept { return static_cast<int>(r) >= 93 && static_cast<int>(r) <= 97; }

inline constexpr std::array kAllReasons = {
    Reason::ok,
    Reason::truncated_header,
    Reason::bad_magic,
    Reason::unsupported_version,
    Reason::bad_header_size,
    Reason::total_size_too_small,
    Reason::image_too_large,
    Reason::truncated,
    Reason::trailing_bytes,
    Reason::read_failed,
    Reason::hash_mismatch,
    Reason::unknown_flags,
    Reason::unsupported_scalar_format,
    Reason::reserved_not_zero,
    Reason::no_guides,
    Reason::too_many_guides,
    Reason::no_gaussians,
    Reason::too_many_gaussians,
    Reason::no_joints,
    Reason::too_many_joints,
    Reason::bad_section_layout,
    Reason::section_size_mismatch,
    Reason::chain_dof_mismatch,
    Reason::chain_non_finite,
    Reason::chain_axis_not_unit,
    Reason::chain_rotation_not_orthonormal,
    Reason::chain_value_out_of_range,
    Reason::bad_joint_limit,
    Reason::bad_drive_spec,
    Reason::stiffness_out_of_range,
    Reason::damping_out_of_range,
    Reason::cov_floor_out_of_range,
    Reason::force_cap_out_of_range,
    Reason::torque_step_out_of_range,
    Reason::phase_regularisation_out_of_range,
    Reason::phase_rate_out_of_range,
    Reason::tick_rate_out_of_range,
    Reason::bad_default_mode,
    Reason::params_rejected_by_core,
    Reason::guide_overruns_section,
    Reason::empty_guide,
    Reason::gaussian_count_over_header,
    Reason::max_gaussians_mismatch,
    Reason::bad_guide_name,
    Reason::duplicate_guide_id,
    Reason::gaussian_non_finite,
    Reason::phase_variance_out_of_range,
    Reason::normaliser_inconsistent,
    Reason::prior_out_of_range,
    Reason::priors_do_not_sum_to_one,
    Reason::gaussian_value_out_of_range,
    Reason::covariance_not_symmetric,
    Reason::covariance_not_positive_definite,
    Reason::covariance_ill_conditioned,
    Reason::board_drive_count,
    Reason::board_torque_limit,
    Reason::board_encoder,
    Reason::board_bus_load,
    Reason::board_cycle_too_long,
    Reason::board_bad_bus,
    Reason::board_deadline,
    Reason::board_fault_timing,
    Reason::board_telemetry_rate,
    Reason::board_tick_rate,
    Reason::board_e2e_mixed,
    Reason::board_loss_window,
    Reason::bad_loss_window,
    Reason::unsigned_image,
    Reason::bad_signature_section,
    Reason::unknown_signing_key,
    Reason::bad_signature,
    Reason::security_version_too_low,
    Reason::board_escape,
    Reason::fixed_form_unsupported,
    Reason::fixed_form_layout,
    Reason::fixed_form_out_of_range,
    Reason::fixed_form_mismatch,
    Reason::fixed_form_missing,
};

// Stable identifier (the enumerator's name), for logs, JSON and docs.
constexpr const char* name(Reason r) noexcept {
  switch (r) {
    case Reason::ok: return "ok";
    case Reason::truncated_header: return "truncated_header";
    case Reason::bad_magic: return "bad_magic";
    case Reason::unsupported_version: return "unsupported_version";
    case Reason::bad_header_size: return "bad_header_size";
    case Reason::total_size_too_small: return "total_size_too_small";
    case Reason::image_too_large: return "image_too_large";
    case Reason::truncated: return "truncated";
    case Reason::trailing_bytes: return "trailing_bytes";
    case Reason::read_failed: return "read_failed";
    case Reason::hash_mismatch: return "hash_mismatch";
    case Reason::unknown_flags: return "unknown_flags";
    case Reason::unsupported_scalar_format: return "unsupported_scalar_format";
    case Reason::reserved_not_zero: return "reserved_not_zero";
    case Reason::no_guides: return "no_guides";
    case Reason::too_many_guides: return "too_many_guides";
    case Reason::no_gaussians: return "no_gaussians";
    case Reason::too_many_gaussians: return "too_many_gaussians";
    case Reason::no_joints: return "no_joints";
    case Reason::too_many_joints: return "too_many_joints";
    case Reason::bad_section_layout: return "bad_section_layout";
    case Reason::section_size_mismatch: return "section_size_mismatch";
    case Reason::chain_dof_mismatch: return "chain_dof_mismatch";
    case Reason::chain_non_finite: return "chain_non_finite";
    case Reason::chain_axis_not_unit: return "chain_axis_not_unit";
    case Reason::chain_rotation_not_orthonormal: return "chain_rotation_not_orthonormal";
    case Reason::chain_value_out_of_range: return "chain_value_out_of_range";
    case Reason::bad_joint_limit: return "bad_joint_limit";
    case Reason::bad_drive_spec: return "bad_drive_spec";
    case Reason::stiffness_out_of_range: return "stiffness_out_of_range";
    case Reason::damping_out_of_range: return "damping_out_of_range";
    case Reason::cov_floor_out_of_range: return "cov_floor_out_of_range";
    case Reason::force_cap_out_of_range: return "force_cap_out_of_range";
    case Reason::torque_step_out_of_range: return "torque_step_out_of_range";
    case Reason::phase_regularisation_out_of_range: return "phase_regularisation_out_of_range";
    case Reason::phase_rate_out_of_range: return "phase_rate_out_of_range";
    case Reason::tick_rate_out_of_range: return "tick_rate_out_of_range";
    case Reason::bad_default_mode: return "bad_default_mode";
    case Reason::params_rejected_by_core: return "params_rejected_by_core";
    case Reason::guide_overruns_section: return "guide_overruns_section";
    case Reason::empty_guide: return "empty_guide";
    case Reason::gaussian_count_over_header: return "gaussian_count_over_header";
    case Reason::max_gaussians_mismatch: return "max_gaussians_mismatch";
    case Reason::bad_guide_name: return "bad_guide_name";
    case Reason::duplicate_guide_id: return "duplicate_guide_id";
    case Reason::gaussian_non_finite: return "gaussian_non_finite";
    case Reason::phase_variance_out_of_range: return "phase_variance_out_of_range";
    case Reason::normaliser_inconsistent: return "normaliser_inconsistent";
    case Reason::prior_out_of_range: return "prior_out_of_range";
    case Reason::priors_do_not_sum_to_one: return "priors_do_not_sum_to_one";
    case Reason::gaussian_value_out_of_range: return "gaussian_value_out_of_range";
    case Reason::covariance_not_symmetric: return "covariance_not_symmetric";
    case Reason::covariance_not_positive_definite: return "covariance_not_positive_definite";
    case Reason::covariance_ill_conditioned: return "covariance_ill_conditioned";
    case Reason::board_drive_count: return "board_drive_count";
    case Reason::board_torque_limit: return "board_torque_limit";
    case Reason::board_encoder: return "board_encoder";
    case Reason::board_bus_load: return "board_bus_load";
    case Reason::board_cycle_too_long: return "board_cycle_too_long";
    case Reason::board_bad_bus: return "board_bad_bus";
    case Reason::board_deadline: return "board_deadline";
    case Reason::board_fault_timing: return "board_fault_timing";
    case Reason::board_telemetry_rate: return "board_telemetry_rate";
    case Reason::board_tick_rate: return "board_tick_rate";
    case Reason::board_e2e_mixed: return "board_e2e_mixed";
    case Reason::board_loss_window: return "board_loss_window";
    case Reason::bad_loss_window: return "bad_loss_window";
    case Reason::unsigned_image: return "unsigned_image";
    case Reason::bad_signature_section: return "bad_signature_section";
    case Reason::unknown_signing_key: return "unknown_signing_key";
    case Reason::bad_signature: return "bad_signature";
    case Reason::security_version_too_low: return "security_version_too_low";
    case Reason::board_escape: return "board_escape";
    case Reason::fixed_form_unsupported: return "fixed_form_unsupported";
    case Reason::fixed_form_layout: return "fixed_form_layout";
    case Reason::fixed_form_out_of_range: return "fixed_form_out_of_range";
    case Reason::fixed_form_mismatch: return "fixed_form_mismatch";
    case Reason::fixed_form_missing: return "fixed_form_missing";
  }
  return "unknown";
}

// A sentence for people.
constexpr const char* to_string(Reason r) noexcept {
  switch (r) {
    case Reason::ok: return "the image is valid";
    case Reason::truncated_header: return "too short to hold the image header";
    case Reason::bad_magic: return "not a pvg guide image (bad magic)";
    case Reason::unsupported_version: return "image format version not supported by this firmware";
    case Reason::bad_header_size: return "header size field does not match this format version";
    case Reason::total_size_too_small: return "total size too small for a header and a trailer";
    case Reason::image_too_large: return "image larger than this firmware's limits allow";
    case Reason::truncated: return "image is truncated: fewer bytes than its total size";
    case Reason::trailing_bytes: return "extra bytes after the end of the image";
    case Reason::read_failed: return "the storage holding the image could not be read";
    case Reason::hash_mismatch: return "SHA-256 does not match: the image is corrupt";
    case Reason::unknown_flags: return "image sets a flag this firmware does not know";
    case Reason::unsupported_scalar_format: return "stored values are not in IEEE 754 binary32";
    case Reason::reserved_not_zero: return "a reserved byte is not zero";
    case Reason::no_guides: return "the image holds no guide";
    case Reason::too_many_guides: return "more guides than this firmware holds";
    case Reason::no_gaussians: return "the header claims guides without Gaussians";
    case Reason::too_many_gaussians: return "a guide with more Gaussians than this firmware holds";
    case Reason::no_joints: return "the robot chain has no joints";
    case Reason::too_many_joints: return "more joints than this firmware holds";
    case Reason::bad_section_layout: return "sections are not back to back in the order chain, params, guides";
    case Reason::section_size_mismatch: return "a section's size does not match its content";
    case Reason::chain_dof_mismatch: return "the chain's joint count differs from the header's";
    case Reason::chain_non_finite: return "a chain value is NaN or infinite";
    case Reason::chain_axis_not_unit: return "a joint axis is not a unit vector";
    case Reason::chain_rotation_not_orthonormal: return "a joint origin rotation is not a proper rotation";
    case Reason::chain_value_out_of_range: return "a chain length, mass or gravity is out of range";
    case Reason::bad_joint_limit:
      return "a joint limit is not finite, its lower bound is not below its upper, or its velocity or effort is not positive";
    case Reason::bad_drive_spec: return "a joint's drive has an unknown flag, or encoder counts without a gear ratio";
    case Reason::stiffness_out_of_range: return "stiffness K is not symmetric positive definite within range";
    case Reason::damping_out_of_range: return "damping B is not symmetric positive definite within range";
    case Reason::cov_floor_out_of_range: return "covariance floor out of range";
    case Reason::force_cap_out_of_range: return "force cap out of range";
    case Reason::torque_step_out_of_range: return "torque-rate limit out of range";
    case Reason::phase_regularisation_out_of_range: return "phase regularisation out of range";
    case Reason::phase_rate_out_of_range: return "maximum phase rate out of range";
    case Reason::tick_rate_out_of_range: return "tick rate out of range";
    case Reason::bad_default_mode: return "default mode is not zero, soft or hard";
    case Reason::params_rejected_by_core: return "controller parameters rejected by the core";
    case Reason::guide_overruns_section: return "a guide runs past the end of the guides section";
    case Reason::empty_guide: return "a guide has no Gaussians";
    case Reason::gaussian_count_over_header: return "a guide has more Gaussians than the header declares";
    case Reason::max_gaussians_mismatch: return "the header's Gaussian count matches no guide";
    case Reason::bad_guide_name: return "a guide name is too long, has control bytes or bad padding";
    case Reason::duplicate_guide_id: return "two guides share an id";
    case Reason::gaussian_non_finite: return "a Gaussian value is NaN or infinite";
    case Reason::phase_variance_out_of_range: return "a Gaussian's phase variance is out of range";
    case Reason::normaliser_inconsistent: return "a Gaussian's log-normaliser does not match its phase variance";
    case Reason::prior_out_of_range: return "a Gaussian's prior is above 1";
    case Reason::priors_do_not_sum_to_one: return "a guide's priors do not sum to 1";
    case Reason::gaussian_value_out_of_range: return "a Gaussian's mean, slope or covariance is out of range";
    case Reason::covariance_not_symmetric: return "a conditional covariance is not symmetric";
    case Reason::covariance_not_positive_definite: return "a conditional covariance is not positive definite";
    case Reason::covariance_ill_conditioned: return "a conditional covariance has condition number above 1e6";
    case Reason::board_drive_count: return "the board does not have one drive per joint of the image's chain";
    case Reason::board_torque_limit: return "a joint has no positive torque limit on this board";
    case Reason::board_encoder: return "a joint's encoder counts per joint revolution are not a positive whole number";
    case Reason::board_bus_load: return "worst-case CAN bus load above 70 % at the image's tick rate on this board";
    case Reason::board_cycle_too_long: return "one control cycle's CAN frames do not fit the image's SYNC period on this board";
    case Reason::board_bad_bus: return "the board's CAN bit rates are invalid";
    case Reason::board_deadline: return "the feedback deadline at the image's tick rate is shorter than the worst-case feedback time";
    case Reason::board_fault_timing: return "the missing-feedback hold at the image's tick rate outlasts the ramp or the latch";
    case Reason::board_telemetry_rate: return "the board's telemetry rate is above the image's tick rate";
    case Reason::board_tick_rate: return "the image's tick period is not a whole number of microseconds";
    case Reason::board_e2e_mixed: return "the image asks for the E2E header on some drives only, on a shared command frame";
    case Reason::board_loss_window: return "the board's intermittent-loss window is not 1 <= N < M <= 256 cycles";
    case Reason::bad_loss_window: return "the intermittent-loss window is neither 0 and 0 nor 1 <= N < M cycles";
    case Reason::unsigned_image: return "the image is not signed, and the board has a signing key provisioned";
    case Reason::bad_signature_section:
      return "the signature section names an unknown algorithm, has reserved bytes set, or a key id not its key's";
    case Reason::unknown_signing_key: return "the image is signed by a key the board does not trust";
    case Reason::bad_signature: return "the image's Ed25519 signature does not verify: it was altered or forged";
    case Reason::security_version_too_low:
      return "the image's security version is below the board's security counter (rollback)";
    case Reason::board_escape: return "the board's escape thresholds are not 0 < weight < rearm weight <= 1";
    case Reason::fixed_form_unsupported: return "the fixed-point form is in Q formats this firmware does not use";
    case Reason::fixed_form_layout:
      return "the fixed-point form's size, joint or guide count, or a guide's id or Gaussian count differs from the image's";
    case Reason::fixed_form_out_of_range: return "a value of the fixed-point form is beyond the fixed-point engine's range";
    case Reason::fixed_form_mismatch: return "a value of the fixed-point form is not the image's float32 value";
    case Reason::fixed_form_missing:
      return "the board needs the fixed-point form and the image has none: pack it with --fixed-form";
  }
  return "unknown reason";
}

// Where a check failed: the byte offset of the field or record at fault and, inside the
// sections, which guide and which Gaussian (or joint) it belongs to; −1 where it does not apply.
struct ImageError {
  Reason reason = Reason::ok;
  std::uint32_t offset = 0;  // [bytes from the image start]
  std::int16_t guide = -1;   // guide index (record order, not id)
  std::int16_t item = -1;    // Gaussian index within the guide, or joint index in the chain
  constexpr bool ok() const noexcept { return reason == Reason::ok; }
};

}  // namespace pvg::image
