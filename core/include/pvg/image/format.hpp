// The guide image: the one definition of its bytes, used by the host writer
// (host/image) and the firmware validator (validate.hpp). Described byte by byte in
// docs/image-format.md; the static_asserts at the end pin that description.
//
//   version 2 (unsigned):
//   [Header 64 B][chain section][params section][guides section][Trailer 32 B]
//   version 3 (signed):
//   [Header 64 B][chain section][params section][guides section][Signature 108 B][Trailer 32 B]
//   either, with the header flag kFlagFixedForm: the fixed-point form (image/fixed_form.hpp)
//   directly after the guides section.
//
// Little-endian, no padding, every record a multiple of 4 bytes so every float sits on
// a 4-byte boundary. Stored values are IEEE 754 binary32 (the M4F runs float).
// The trailer is the SHA-256 of every byte before it. A signed image's Ed25519 signature
// covers every byte before the signature section (header and all sections).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "pvg/wire/wire_io.hpp"
#include "pvg/limits.hpp"

namespace pvg::image {

inline constexpr std::uint32_t kMagic = 0x49475650u;  // the bytes "PVGI" read as a LE u32
// Version 2 added the joint limits and the joint's drive to the Joint record; version 1
// images are refused (unsupported_version): repack them with this pvg.
inline constexpr std::uint16_t kFormatVersion = 2;
// Version 3 = version 2 + the signature section and the header's security version. Only
// signed images carry it, so every image packed without a key stays a version-2 image,
// byte for byte as before (docs/image-format.md, "Signed images").
inline constexpr std::uint16_t kSignedFormatVersion = 3;
inline constexpr std::size_t kNameBytes = 32;  // guide name field [bytes, UTF-8, zero padded]
// The image carries the fixed-point form of its parameters, chain and guides after the
// guides section (image/fixed_form.hpp), for boards without an FPU. Firmware older than
// the flag refuses such an image (unknown_flags); without it, images are as before.
inline constexpr std::uint32_t kFlagFixedForm = 1u << 0;
inline constexpr std::uint32_t kKnownFlags = kFlagFixedForm;  // any other set bit is refused

enum class ScalarFormat : std::uint8_t {
  binary32 = 1,  // IEEE 754 single precision, little-endian
};

// Sections appear in this order, back to back, between header and trailer.
enum class Section : std::uint8_t { chain = 0, params = 1, guides = 2 };
inline constexpr std::size_t kSectionCount = 3;

struct SectionEntry {
  using IsWireRecord = void;
  std::uint32_t offset = 0;  // from the start of the image [bytes]
  std::uint32_t size = 0;    // [bytes]
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.offset);
    io(r.size);
  }
};

struct Header {
  using IsWireRecord = void;
  std::uint32_t magic = kMagic;
  std::uint16_t format_version = kFormatVersion;
  std::uint16_t header_size = 0;  // = kHeaderBytes; lets a reader skip a longer future header
  std::uint32_t total_size = 0;   // header + sections + trailer [bytes]
  std::uint32_t flags = 0;        // bit set; see kKnownFlags
  std::uint8_t scalar_format = static_cast<std::uint8_t>(ScalarFormat::binary32);
  // What the content needs from the firmware's compile-time Limits.
  std::uint8_t guide_count = 0;
  std::uint8_t max_gaussians = 0;  // the most Gaussians in any one guide
  std::uint8_t dof = 0;            // revolute joints in the chain
  std::uint32_t sequence = 0;      // larger = newer; boot runs the valid image with the largest
  std::uint64_t created_unix_s = 0;  // creation time [s since 1970-01-01 UTC]
  std::array<SectionEntry, kSectionCount> sections{};  // indexed by Section
  // Anti-rollback (version 3): the app refuses the image while the board's security
  // counter is above it, and raises the counter to it when the image is confirmed. In a
  // version-2 image these bytes are reserved and zero: its security version is 0.
  std::uint32_t security_version = 0;
  std::array<std::uint8_t, 4> reserved{};  // zero
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.magic);
    io(r.format_version);
    io(r.header_size);
    io(r.total_size);
    io(r.flags);
    io(r.scalar_format);
    io(r.guide_count);
    io(r.max_gaussians);
    io(r.dof);
    io(r.sequence);
    io(r.created_unix_s);
    io(r.sections);
    io(r.security_version);
    io(r.reserved);
  }
};

// Chain section = ChainHead, then `dof` Joint records (base to tip).
struct ChainHead {
  using IsWireRecord = void;
  std::uint8_t dof = 0;
  std::array<std::uint8_t, 3> reserved{};    // zero
  std::array<float, 3> tool_point_m{};       // guided point in the last joint's frame [m]
  std::array<float, 9> tool_rotation{};      // tool frame in the last joint's frame, row-major
  std::array<float, 3> gravity_mps2{};       // in the base frame [m/s²]
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.dof);
    io(r.reserved);
    io(r.tool_point_m);
    io(r.tool_rotation);
    io(r.gravity_mps2);
  }
};

struct Joint {
  using IsWireRecord = void;
  std::array<float, 9> origin_rotation{};  // parent link → joint frame, row-major
  std::array<float, 3> origin_position{};  // [m], parent link frame
  std::array<float, 3> axis{};             // unit, joint frame
  float link_mass_kg = 0;
  std::array<float, 3> link_com_m{};       // [m], joint frame
  // The joint's limits (URDF <limit>, robot/joint_limits.hpp), enforced by the app.
  float lower_rad = 0;
  float upper_rad = 0;
  float velocity_radps = 0;
  float effort_nm = 0;
  // The joint's drive (robot/drive_spec.hpp; all zero: none named).
  std::uint32_t drive_vendor_id = 0;
  std::uint32_t drive_product_code = 0;
  std::uint32_t drive_flags = 0;
  std::uint32_t drive_counts_per_rev = 0;
  std::uint16_t drive_gear_num = 0;
  std::uint16_t drive_gear_den = 0;
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.origin_rotation);
    io(r.origin_position);
    io(r.axis);
    io(r.link_mass_kg);
    io(r.link_com_m);
    io(r.lower_rad);
    io(r.upper_rad);
    io(r.velocity_radps);
    io(r.effort_nm);
    io(r.drive_vendor_id);
    io(r.drive_product_code);
    io(r.drive_flags);
    io(r.drive_counts_per_rev);
    io(r.drive_gear_num);
    io(r.drive_gear_den);
  }
};

// Params section = one Params record (pvg/guide/params.hpp ControllerParams).
struct Params {
  using IsWireRecord = void;
  std::array<float, 9> stiffness_n_per_m{};  // K, row-major [N/m]
  std::array<float, 9> damping_ns_per_m{};   // B, row-major [N s/m]
  float cov_floor_m2 = 0;                    // [m²]
  float force_cap_n = 0;                     // [N]
  float torque_step_cap_nm = 0;              // [Nm per tick]
  float phase_regularisation_ns = 0;         // λ [N s]
  float max_phase_rate_per_s = 0;            // [1/s]
  std::uint32_t tick_rate_hz = 0;            // [Hz]
  std::uint8_t default_mode = 0;             // GuideMode: 0 zero, 1 soft, 2 hard
  std::uint8_t loss_window_cycles = 0;       // M of the intermittent-loss window; 0 with N 0: the board's
  std::uint8_t loss_window_missing = 0;      // N: more than N missing in M latches
  std::array<std::uint8_t, 1> reserved{};    // zero
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.stiffness_n_per_m);
    io(r.damping_ns_per_m);
    io(r.cov_floor_m2);
    io(r.force_cap_n);
    io(r.torque_step_cap_nm);
    io(r.phase_regularisation_ns);
    io(r.max_phase_rate_per_s);
    io(r.tick_rate_hz);
    io(r.default_mode);
    io(r.loss_window_cycles);
    io(r.loss_window_missing);
    io(r.reserved);
  }
};

// Guides section = for each guide: GuideHead, then `gaussian_count` Gaussian records.
struct GuideHead {
  using IsWireRecord = void;
  std::uint16_t id = 0;  // unique within the image
  std::uint8_t gaussian_count = 0;
  std::uint8_t name_length = 0;                // bytes of `name` in use, ≤ kNameBytes
  std::array<std::uint8_t, kNameBytes> name{};  // UTF-8, no control bytes, zero padded
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.id);
    io(r.gaussian_count);
    io(r.name_length);
    io(r.name);
  }
};

// One Gaussian in regression form (pvg/gmr/model.hpp GmrComponent).
struct Gaussian {
  using IsWireRecord = void;
  float log_prior = 0;   // log π_e
  float mean_s = 0;      // μ_S [phase]
  float inv_var_s = 0;   // 1/σ_S² [1/phase²]
  float log_norm_s = 0;  // −½ log(2π σ_S²)
  std::array<float, 3> mean_x{};    // μ_X [m]
  std::array<float, 3> slope{};     // Σ_XS/σ_S² [m/phase]
  std::array<float, 9> cond_cov{};  // C_e, row-major [m²]
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.log_prior);
    io(r.mean_s);
    io(r.inv_var_s);
    io(r.log_norm_s);
    io(r.mean_x);
    io(r.slope);
    io(r.cond_cov);
  }
};

// The signature section of a version-3 image, directly before the trailer.
enum class SignatureAlgorithm : std::uint8_t {
  ed25519 = 1,  // RFC 8032 Ed25519 (pure: the message is the signed bytes themselves)
};
inline constexpr std::size_t kKeyIdBytes = 8;

struct SignatureSection {
  using IsWireRecord = void;
  std::uint8_t algorithm = static_cast<std::uint8_t>(SignatureAlgorithm::ed25519);
  std::array<std::uint8_t, 3> reserved{};  // zero
  // The first 8 bytes of SHA-256(public_key): names the signer in logs and tools.
  std::array<std::uint8_t, kKeyIdBytes> key_id{};
  // The signer's Ed25519 public key. A board with keys provisioned uses its own copy of
  // the key and requires this one to equal it; without keys it only makes the signature
  // checkable at all (self-consistent, not trusted).
  std::array<std::uint8_t, 32> public_key{};
  // Ed25519 over bytes [0, offset of this section): the header and every section.
  std::array<std::uint8_t, 64> signature{};
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.algorithm);
    io(r.reserved);
    io(r.key_id);
    io(r.public_key);
    io(r.signature);
  }
};

struct Trailer {
  using IsWireRecord = void;
  std::array<std::uint8_t, 32> sha256{};  // over bytes [0, total_size − 32)
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.sha256);
  }
};

// ---- Sizes [bytes] ----
inline constexpr std::size_t kHeaderBytes = wire::size_of<Header>();
inline constexpr std::size_t kChainHeadBytes = wire::size_of<ChainHead>();
inline constexpr std::size_t kJointBytes = wire::size_of<Joint>();
inline constexpr std::size_t kParamsBytes = wire::size_of<Params>();
inline constexpr std::size_t kGuideHeadBytes = wire::size_of<GuideHead>();
inline constexpr std::size_t kGaussianBytes = wire::size_of<Gaussian>();
inline constexpr std::size_t kTrailerBytes = wire::size_of<Trailer>();
inline constexpr std::size_t kSignatureBytes = wire::size_of<SignatureSection>();
inline constexpr std::size_t kMinImageBytes = kHeaderBytes + kTrailerBytes;

// Bytes after the guides section: the trailer, and in a signed image the signature.
constexpr std::size_t tail_bytes(std::uint16_t format_version) noexcept {
  return kTrailerBytes + (format_version == kSignedFormatVersion ? kSignatureBytes : 0);
}

constexpr std::size_t chain_section_bytes(std::size_t dof) noexcept {
  return kChainHeadBytes + dof * kJointBytes;
}
constexpr std::size_t guide_record_bytes(std::size_t gaussians) noexcept {
  return kGuideHeadBytes + gaussians * kGaussianBytes;
}

// The fixed-point form's records [bytes] (image/fixed_form.hpp defines them and pins these).
inline constexpr std::size_t kFixedFormHeadBytes = 8;
inline constexpr std::size_t kFixedParamsBytes = 100;
inline constexpr std::size_t kFixedChainHeadBytes = 60;
inline constexpr std::size_t kFixedJointBytes = 76;
inline constexpr std::size_t kFixedGuideHeadBytes = 4;
inline constexpr std::size_t kFixedGaussianBytes = 64;
// One chain copy (head + joints); the form's head, parameters and both chain copies; one guide.
constexpr std::size_t fixed_chain_bytes(std::size_t dof) noexcept { return kFixedChainHeadBytes + dof * kFixedJointBytes; }
constexpr std::size_t fixed_setup_bytes(std::size_t dof) noexcept {
  return kFixedFormHeadBytes + kFixedParamsBytes + 2 * fixed_chain_bytes(dof);
}
constexpr std::size_t fixed_guide_bytes(std::size_t gaussians) noexcept {
  return kFixedGuideHeadBytes + gaussians * kFixedGaussianBytes;
}
// The largest fixed-point form at the Limits L.
template <typename L>
constexpr std::size_t max_fixed_form_bytes() noexcept {
  return fixed_setup_bytes(static_cast<std::size_t>(L::kMaxDof)) +
         static_cast<std::size_t>(L::kMaxGuides) * fixed_guide_bytes(static_cast<std::size_t>(L::kMaxGaussians));
}

// The largest image of a format version (and flags) a firmware built with Limits L can accept.
template <typename L>
constexpr std::size_t max_image_bytes(std::uint16_t format_version, std::uint32_t flags = 0) noexcept {
  return kHeaderBytes + chain_section_bytes(L::kMaxDof) + kParamsBytes +
         static_cast<std::size_t>(L::kMaxGuides) * guide_record_bytes(L::kMaxGaussians) + tail_bytes(format_version) +
         ((flags & kFlagFixedForm) != 0 ? max_fixed_form_bytes<L>() : 0);
}
// The largest image of any version and flags (signed, with the fixed-point form): what a
// reader must be ready for.
template <typename L>
constexpr std::size_t max_image_bytes() noexcept {
  return max_image_bytes<L>(kSignedFormatVersion, kFlagFixedForm);
}

// ---- The layout, pinned (docs/image-format.md gives the same numbers) ----
static_assert(kHeaderBytes == 64 && kChainHeadBytes == 64 && kJointBytes == 112 && kParamsBytes == 100 &&
              kGuideHeadBytes == 36 && kGaussianBytes == 76 && kTrailerBytes == 32);
static_assert(wire::offset_of(&Header::magic) == 0 && wire::offset_of(&Header::format_version) == 4 &&
              wire::offset_of(&Header::header_size) == 6 && wire::offset_of(&Header::total_size) == 8 &&
              wire::offset_of(&Header::flags) == 12 && wire::offset_of(&Header::scalar_format) == 16 &&
              wire::offset_of(&Header::guide_count) == 17 && wire::offset_of(&Header::max_gaussians) == 18 &&
              wire::offset_of(&Header::dof) == 19 && wire::offset_of(&Header::sequence) == 20 &&
              wire::offset_of(&Header::created_unix_s) == 24 && wire::offset_of(&Header::sections) == 32 &&
              wire::offset_of(&Header::security_version) == 56 && wire::offset_of(&Header::reserved) == 60);
static_assert(kSignatureBytes == 108 && wire::offset_of(&SignatureSection::key_id) == 4 &&
              wire::offset_of(&SignatureSection::public_key) == 12 &&
              wire::offset_of(&SignatureSection::signature) == 44);
static_assert(wire::offset_of(&SectionEntry::offset) == 0 && wire::offset_of(&SectionEntry::size) == 4 &&
              wire::size_of<SectionEntry>() == 8);
static_assert(wire::offset_of(&ChainHead::dof) == 0 && wire::offset_of(&ChainHead::tool_point_m) == 4 &&
              wire::offset_of(&ChainHead::tool_rotation) == 16 && wire::offset_of(&ChainHead::gravity_mps2) == 52);
static_assert(wire::offset_of(&Joint::origin_rotation) == 0 && wire::offset_of(&Joint::origin_position) == 36 &&
              wire::offset_of(&Joint::axis) == 48 && wire::offset_of(&Joint::link_mass_kg) == 60 &&
              wire::offset_of(&Joint::link_com_m) == 64 && wire::offset_of(&Joint::lower_rad) == 76 &&
              wire::offset_of(&Joint::upper_rad) == 80 && wire::offset_of(&Joint::velocity_radps) == 84 &&
              wire::offset_of(&Joint::effort_nm) == 88 && wire::offset_of(&Joint::drive_vendor_id) == 92 &&
              wire::offset_of(&Joint::drive_flags) == 100 && wire::offset_of(&Joint::drive_gear_num) == 108);
static_assert(wire::offset_of(&Params::stiffness_n_per_m) == 0 && wire::offset_of(&Params::damping_ns_per_m) == 36 &&
              wire::offset_of(&Params::cov_floor_m2) == 72 && wire::offset_of(&Params::force_cap_n) == 76 &&
              wire::offset_of(&Params::torque_step_cap_nm) == 80 &&
              wire::offset_of(&Params::phase_regularisation_ns) == 84 &&
              wire::offset_of(&Params::max_phase_rate_per_s) == 88 && wire::offset_of(&Params::tick_rate_hz) == 92 &&
              wire::offset_of(&Params::default_mode) == 96);
static_assert(wire::offset_of(&GuideHead::id) == 0 && wire::offset_of(&GuideHead::gaussian_count) == 2 &&
              wire::offset_of(&GuideHead::name_length) == 3 && wire::offset_of(&GuideHead::name) == 4);
static_assert(wire::offset_of(&Gaussian::log_prior) == 0 && wire::offset_of(&Gaussian::mean_s) == 4 &&
              wire::offset_of(&Gaussian::inv_var_s) == 8 && wire::offset_of(&Gaussian::log_norm_s) == 12 &&
              wire::offset_of(&Gaussian::mean_x) == 16 && wire::offset_of(&Gaussian::slope) == 28 &&
              wire::offset_of(&Gaussian::cond_cov) == 40);
// Every record keeps the next one 4-byte aligned, so all floats are aligned.
static_assert(kHeaderBytes % 4 == 0 && kChainHeadBytes % 4 == 0 && kJointBytes % 4 == 0 && kParamsBytes % 4 == 0 &&
              kGuideHeadBytes % 4 == 0 && kGaussianBytes % 4 == 0 && kTrailerBytes % 4 == 0);
// Counts are single bytes on the wire.
static_assert(DefaultLimits::kMaxGuides <= 255 && DefaultLimits::kMaxGaussians <= 255 && DefaultLimits::kMaxDof <= 255);
// The default limits give an image of 11168 bytes at most (8 guides × 16 Gaussians, 7
// joints, signed; 11060 unsigned), and 9516 more with the fixed-point form.
static_assert(max_image_bytes<Limits<8, 16, 7>>(kSignedFormatVersion) == 11168 &&
              max_image_bytes<Limits<8, 16, 7>>(kFormatVersion) == 11060 &&
              max_fixed_form_bytes<Limits<8, 16, 7>>() == 9516 && max_image_bytes<Limits<8, 16, 7>>() == 20684);

}  // namespace pvg::image
