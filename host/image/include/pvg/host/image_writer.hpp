// Packs trained guides, a robot chain and controller parameters into a flash image
// (docs/image-format.md). The layout is core's; the result is run through the firmware
// validator before it is handed out, so the writer never produces an image the board
// would refuse for its content. Content beyond the limits the image is packed for is
// refused, naming the limit.
//
// From `pvg train -o guides.img`:
//   host::RobotSource robot{urdf_path};              // root/tip default to the Panda's
//   host::PackOptions options;                       // defaults: ControllerParams, now
//   if (auto err = host::write_image_file("guides.img", set, robot, options); !err.empty()) ...
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pvg/guide/params.hpp"
#include "pvg/host/guide_set.hpp"
#include "pvg/host/signing.hpp"
#include "pvg/host/urdf_chain.hpp"
#include "pvg/limits.hpp"
#include "pvg/robot/chain.hpp"
#include "pvg/robot/drive_spec.hpp"

namespace pvg::host {

// The limits of the firmware the image is for (at most this build's: PVG_MAX_*).
struct PackLimits {
  int max_guides = config::kMaxGuides;
  int max_gaussians = config::kMaxGaussians;  // per guide
  int max_dof = config::kMaxDof;
};

struct RobotSource {
  std::string urdf_path;
  std::string root_link = "panda_link0";
  std::string tip_link = "panda_tcp";
};

// `pvg pack --joint-limit J:FIELD=VALUE`: one value of one joint's limits replaced.
struct JointLimitOverride {
  int joint = 0;        // 0-based, chain order
  std::string field;    // lower | upper | velocity | effort  [rad, rad/s, N m]
  double value = 0;
};

struct PackOptions {
  ControllerParams<double> params{};
  PackLimits limits{};
  std::optional<std::uint64_t> created_unix_s;  // default: now
  std::optional<std::uint32_t> sequence;        // default: default_sequence() at pack time; never kReservedSequence
  std::string guides_source;                    // names the guide set in messages (its file), if set
  std::vector<JointLimitOverride> joint_limits;  // applied over the URDF's <limit> values
  std::vector<DriveSpec> drives;                 // per joint (`pvg pack --drive-eds`); empty: none named
  // Refuse what the app would refuse at boot on the default board (app/image_rules.hpp:
  // `pvg app` with no options), with the board_* reason. Off only to make such an image
  // on purpose (tests of the app's own refusal).
  bool board_check = true;
  // Sign with this key (`--sign`): a version-3 image with its signature section; without
  // one the image is version 2, byte for byte as before signatures existed.
  std::optional<SigningKey> signer;
  std::uint32_t security_version = 0;  // `--security-version`; needs a signer (version 2 has none)
  // Carry the fixed-point form (`--fixed-form`, image/fixed_form.hpp): the fixed-point
  // engine's words, converted here from the image's float32 values as a board's loader
  // would, for boards without an FPU built without that loader (PVG_FIXED_FORM_ONLY).
  // Without it the image is byte for byte as before the form existed.
  bool fixed_form = false;
};

using HostChain = ChainModel<double, config::kMaxDof>;

// Sequence numbers (the image header's `sequence`: boot and update take the larger as the
// newer). 0xFFFFFFFF is refused: nothing could ever follow it. The default is a timestamp
// with sub-second resolution, tenths of a second since 2025-01-01 00:00 UTC (2^32 of them
// last until 2038-08), so two packs more than 0.1 s apart are ordered; `pvg pack
// --previous IMAGE` takes that image's sequence + 1 instead, for chains packed faster.
inline constexpr std::uint32_t kReservedSequence = 0xFFFFFFFF;
inline constexpr std::int64_t kSequenceEpochUnixS = 1'735'689'600;  // 2025-01-01 00:00:00 UTC
std::uint32_t default_sequence(std::chrono::system_clock::time_point now);
// The sequence after `previous`, or an error when there is none (previous + 1 reserved).
std::string sequence_after(std::uint32_t previous, std::uint32_t& next);
// The same after the image in file `path` (`pvg pack/train --previous`), which must be a
// valid image; the error names the file.
std::string sequence_after_file(const std::string& path, std::uint32_t& next);

// Image bytes, or an error naming the guide, field or limit at fault ("" on success). The
// joints' limits are the URDF's <limit> (UrdfChain::joints) with options.joint_limits over them.
std::string build_image(const GuideSet& guides, const UrdfChain& robot, const PackOptions& options,
                        std::vector<std::uint8_t>& image);
// The same with the chain loaded from a URDF.
std::string build_image(const GuideSet& guides, const RobotSource& robot, const PackOptions& options,
                        std::vector<std::uint8_t>& image);
// build_image, then write_file_atomically: on any failure an existing file stays whole.
std::string write_image_file(const std::string& path, const GuideSet& guides, const RobotSource& robot,
                             const PackOptions& options);

}  // namespace pvg::host
