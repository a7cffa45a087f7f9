// One rule set for "would the app run this image on this board": the app's boot check
// (check_app_config, config.hpp) applied to what an image says — its chain's joints and
// drives, its tick rate, its guide count — for a given board configuration.
//
// The app runs it at boot (controller_app.hpp). The board's own settings (drive count, bus
// profile, bit rates, timings) are not in the image, so a validator off the board judges
// for a board it is given; the host tools (`pvg pack`, `pvg inspect`, the image writer)
// use default_board(): what `pvg app` runs with no options. Its verdict is an
// image::Reason (the board_* codes, docs/image-format.md) with the offset of the field
// the rule is about.
#pragma once

#include <cstdint>

#include "pvg/app/config.hpp"
#include "pvg/image/format.hpp"
#include "pvg/image/index.hpp"
#include "pvg/image/reason.hpp"
#include "pvg/robot/drive_spec.hpp"
#include "pvg/robot/joint_limits.hpp"

namespace pvg::app {

// What of an image the app's boot check depends on.
struct ImageFacts {
  int dof = 0;                    // joints of the chain
  std::uint32_t tick_rate_hz = 0; // [Hz]
  int guides = 0;
  JointLimits<config::kMaxDof> joint_limits{};
  DriveSpecs<config::kMaxDof> drives{};
};

// Of a loaded image: an image::ImageModel (host) or image::ImageIndex (board).
template <typename Image>
ImageFacts facts_of(const Image& m) noexcept {
  ImageFacts f;
  f.dof = m.chain.dof;
  f.tick_rate_hz = m.params.tick_rate_hz;
  f.guides = m.guide_count;
  f.joint_limits.dof = m.joint_limits.dof < config::kMaxDof ? m.joint_limits.dof : config::kMaxDof;
  for (int j = 0; j < f.joint_limits.dof; ++j) {
    f.joint_limits.joints[static_cast<std::size_t>(j)] = m.joint_limits.joints[static_cast<std::size_t>(j)];
  }
  f.drives.dof = m.drives.dof < config::kMaxDof ? m.drives.dof : config::kMaxDof;
  for (int j = 0; j < f.drives.dof; ++j) {
    f.drives.drives[static_cast<std::size_t>(j)] = m.drives.drives[static_cast<std::size_t>(j)];
  }
  return f;
}

// The model's joint efforts as the torque limit of every joint the board leaves at 0.
template <typename S, int MaxDof>
void take_torque_limits(AppConfig<S, MaxDof>& c, const JointLimits<config::kMaxDof>& limits) noexcept {
  for (int j = 0; j < c.drives && j < limits.dof && j < MaxDof; ++j) {
    const JointLimit& l = limits.joints[static_cast<std::size_t>(j)];
    if (!is_valid(l)) continue;
    JointDrive<S>& d = c.joints[static_cast<std::size_t>(j)];
    if (d.torque_limit_nm == S(0)) d.torque_limit_nm = JointEnvelope<S>::to_s(l.effort_nm);
  }
}

// The image's drives: the identity to check, the E2E header, the encoder setting.
template <typename S, int MaxDof>
void take_drives(AppConfig<S, MaxDof>& c, const DriveSpecs<config::kMaxDof>& specs) noexcept {
  for (int j = 0; j < c.drives && j < specs.dof && j < MaxDof; ++j) {
    const DriveSpec& s = specs.drives[static_cast<std::size_t>(j)];
    if (!is_valid(s)) continue;
    JointDrive<S>& d = c.joints[static_cast<std::size_t>(j)];
    if ((s.flags & drive_flag::kCheckIdentity) != 0) {
      d.check_identity = true;
      d.vendor_id = s.vendor_id;
      d.product_code = s.product_code;
    }
    if ((s.flags & drive_flag::kE2e) != 0) d.e2e = true;
    if (s.counts_per_rev != 0) {
      d.counts_per_rev = static_cast<std::int32_t>(s.counts_per_rev);
      d.gear_num = s.gear_num;
      d.gear_den = s.gear_den;
      d.units = (s.flags & drive_flag::kSiUnits) != 0 ? EncoderUnits::si : EncoderUnits::counts;
    }
  }
}

// The app's verdict on an image for `board`: the board's configuration with what the
// image adds, through check_app_config.
template <typename S, int MaxDof>
ConfigCheck check_image_on_board(AppConfig<S, MaxDof> board, const ImageFacts& f) noexcept {
  take_torque_limits(board, f.joint_limits);
  take_drives(board, f.drives);
  return check_app_config(board, f.dof, f.tick_rate_hz, f.guides);
}

constexpr image::Reason to_image_reason(ConfigCheck c) noexcept {
  switch (c) {
    case ConfigCheck::ok: return image::Reason::ok;
    case ConfigCheck::drive_count: return image::Reason::board_drive_count;
    case ConfigCheck::torque_limit: return image::Reason::board_torque_limit;
    case ConfigCheck::encoder: return image::Reason::board_encoder;
    case ConfigCheck::bus_load: return image::Reason::board_bus_load;
    case ConfigCheck::cycle_too_long: return image::Reason::board_cycle_too_long;
    case ConfigCheck::bad_bus: return image::Reason::board_bad_bus;
    case ConfigCheck::deadline: return image::Reason::board_deadline;
    case ConfigCheck::fault_timing: return image::Reason::board_fault_timing;
    case ConfigCheck::telemetry_rate: return image::Reason::board_telemetry_rate;
    case ConfigCheck::tick_rate: return image::Reason::board_tick_rate;
    case ConfigCheck::e2e_mixed: return image::Reason::board_e2e_mixed;
    case ConfigCheck::loss_window: return image::Reason::board_loss_window;
    case ConfigCheck::escape: return image::Reason::board_escape;
  }
  return image::Reason::board_bad_bus;
}

// The board the host tools judge with: what `pvg app` runs with no options — one drive
// per joint (`dof`), CAN FD at BitRates' defaults, the standard CiA 402 profile, the
// torque limits from the image, AppConfig's timings.
template <typename S, int MaxDof>
constexpr AppConfig<S, MaxDof> default_board(int dof) noexcept {
  AppConfig<S, MaxDof> c;
  c.drives = dof;
  c.profile = can::BusProfile::fd;
  c.cyclic = can::CyclicProfile::standard;
  return c;
}

// An image valid by its content (loaded into `m`) judged for `board`; the offset is the
// field the rule is about: the params' tick rate for the cycle's rules, the chain for
// the drives' and joints'.
template <typename Image, typename S, int MaxDof>
image::ImageError check_for_board(const Image& m, const AppConfig<S, MaxDof>& board) noexcept {
  const ConfigCheck c = check_image_on_board(board, facts_of(m));
  image::ImageError e;
  e.reason = to_image_reason(c);
  if (c == ConfigCheck::ok) return e;
  const bool about_joints = c == ConfigCheck::drive_count || c == ConfigCheck::torque_limit ||
                            c == ConfigCheck::encoder || c == ConfigCheck::e2e_mixed;
  const image::SectionEntry& s =
      m.header.sections[static_cast<std::size_t>(about_joints ? image::Section::chain : image::Section::params)];
  constexpr auto kTickRateAt = static_cast<std::uint32_t>(wire::offset_of(&image::Params::tick_rate_hz));
  e.offset = about_joints ? s.offset : s.offset + kTickRateAt;
  return e;
}

}  // namespace pvg::app
