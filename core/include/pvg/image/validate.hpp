// The firmware's image validator and loader. It trusts no field:
//
//  1. framing, in order: header present, magic, version (2 unsigned, 3 signed), header
//     size, total size (against the Limits' largest image and the bytes available), then
//     the SHA-256 trailer over everything before it. Nothing else is read before the
//     hash matches;
//  1b. trust (trust.hpp, the board's policy): a signed image's signature section and its
//     Ed25519 signature over every byte before that section; an unsigned image where the
//     board requires a signature; the security version against the board's counter.
//     Nothing else is believed before the signature verifies;
//  2. header content: flags, scalar format, reserved bytes, counts against the
//     compile-time Limits, the section table (back to back, exact sizes);
//  3. each section's values: finite, inside ImageRanges / ParamRanges, priors summing
//     to 1, conditional covariances symmetric positive definite with condition number
//     ≤ 1e6 (in float32), unique guide ids, clean names;
//  4. with the header flag kFlagFixedForm, the fixed-point form (fixed_form.hpp): its
//     layout against the float form's, every word inside the fixed-point engine's ranges
//     and equal to its float value within one unit of its Q format (fixed_form_check.hpp).
//
// The first failed check is returned with its reason and place. No heap, no exceptions;
// the one-shot forms hold the stepped Validator below on the stack (≈ 3.9 KB with the
// Ed25519 verifier's state, signed image or not) and one record (≤ 112 bytes) at a time;
// the work is bounded by the Limits' largest image. See docs/image-format.md.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "pvg/crypto/ed25519.hpp"
#include "pvg/crypto/sha256.hpp"
#include "pvg/image/convert.hpp"
#include "pvg/image/fixed_form_check.hpp"
#include "pvg/image/format.hpp"
#include "pvg/image/index.hpp"
#include "pvg/image/model.hpp"
#include "pvg/image/ranges.hpp"
#include "pvg/image/reason.hpp"
#include "pvg/image/source.hpp"
#include "pvg/image/trust.hpp"

namespace pvg::image {

// A board that reads only the fixed-point form must check its words.
static_assert(fixed_check::kChecksFixedForm || !kFixedFormOnly,
              "PVG_FIXED_FORM_ONLY needs PVG_FIXED_FORM_CHECK: the words a board copies are checked first");

// exact: the source must hold exactly total_size bytes (a file).
// at_most: the image may be followed by other bytes (a flash slot).
enum class LengthRule : std::uint8_t { exact, at_most };

struct ImageCheck {
  ImageError error{};
  Header header{};                  // as read; meaningful when header_read
  bool header_read = false;
  crypto::Sha256Digest digest{};    // SHA-256 computed over the image (set once it was hashed)
  // A version-3 image: its signature section as read (meaningful once the hash matched).
  bool signed_image = false;
  SignatureSection signature{};
  bool ok() const noexcept { return error.ok(); }
};

namespace detail {

inline constexpr std::size_t kMaxRecordBytes = 112;  // the largest record: Joint
static_assert(kHeaderBytes <= kMaxRecordBytes && kChainHeadBytes <= kMaxRecordBytes &&
              kJointBytes <= kMaxRecordBytes && kParamsBytes <= kMaxRecordBytes &&
              kGuideHeadBytes <= kMaxRecordBytes && kGaussianBytes <= kMaxRecordBytes &&
              kFixedFormHeadBytes <= kMaxRecordBytes && kFixedParamsBytes <= kMaxRecordBytes &&
              kFixedChainHeadBytes <= kMaxRecordBytes && kFixedJointBytes <= kMaxRecordBytes &&
              kFixedGuideHeadBytes <= kMaxRecordBytes && kFixedGaussianBytes <= kMaxRecordBytes);
inline constexpr std::size_t kHashChunkBytes = 64;
// The bytes one step of the validator hashes (SHA-256, or the signature's SHA-512).
// 384: three SHA-512 blocks (≈ 31 000 instructions on the M4F), below the largest
// Ed25519 step (docs/timing.md, "A signed commit in steps").
inline constexpr std::uint32_t kValidateStepBytes = 384;

template <std::size_t N>
bool all_finite(const std::array<float, N>& a) noexcept {
  return std::all_of(a.begin(), a.end(), [](float v) { return math::is_finite(v); });
}
template <std::size_t N>
bool all_within(const std::array<float, N>& a, double bound) noexcept {
  const float b = math::cst<float>(bound);
  return std::all_of(a.begin(), a.end(), [b](float v) { return !(math::abs(v) > b); });
}
template <std::size_t N>
bool all_zero(const std::array<std::uint8_t, N>& a) noexcept {
  return std::all_of(a.begin(), a.end(), [](std::uint8_t v) { return v == 0; });
}

// Name bytes [0, length): well-formed UTF-8 (no overlong forms, no surrogates, nothing
// beyond U+10FFFF) without control characters; the bytes after the name are zero.
inline bool name_is_clean(const GuideHead& h) noexcept {
  if (h.name_length > kNameBytes) return false;
  const std::size_t len = h.name_length;
  std::size_t i = 0;
  while (i < len) {
    const std::uint8_t b = h.name[i];
    if (b < 0x20 || b == 0x7F) return false;
    std::size_t extra = 0;
    std::uint8_t lo = 0x80, hi = 0xBF;  // allowed range of the first continuation byte
    if (b < 0x80) {
      extra = 0;
    } else if (b >= 0xC2 && b <= 0xDF) {
      extra = 1;
    } else if (b >= 0xE0 && b <= 0xEF) {
      extra = 2;
      if (b == 0xE0) lo = 0xA0;  // overlong
      if (b == 0xED) hi = 0x9F;  // UTF-16 surrogates
    } else if (b >= 0xF0 && b <= 0xF4) {
      extra = 3;
      if (b == 0xF0) lo = 0x90;  // overlong
      if (b == 0xF4) hi = 0x8F;  // beyond U+10FFFF
    } else {
      return false;  // a continuation byte first, C0/C1 (overlong) or F5..FF
    }
    if (i + extra >= len && extra > 0) return false;  // cut off by the length
    for (std::size_t k = 1; k <= extra; ++k) {
      const std::uint8_t c = h.name[i + k];
      if (k == 1 ? (c < lo || c > hi) : (c & 0xC0) != 0x80) return false;
    }
    i += 1 + extra;
  }
  for (std::size_t k = len; k < kNameBytes; ++k) {
    if (h.name[k] != 0) return false;
  }
  return true;
}

// The validator as a job of bounded steps, so that an update's commit can run it in a
// control loop's idle time (ImageSlots::start_seal, the app's UpdateSession): step()
// does one of
//   - the framing checks (header, sizes);
//   - kValidateStepBytes (384) of the SHA-256 (then the trailer's compare);
//   - the signature section's checks and the verifier's begin;
//   - kValidateStepBytes of the signed bytes into the verifier's SHA-512;
//   - one Ed25519Verifier::step (a bounded part of the signature equation);
//   - the header content and section table; the chain; the params;
//   - one guide (its Gaussians checked and loaded);
//   - the fixed-point form's head, parameters and chain; one guide of it;
// and returns true once the verdict is in result(). run() — check_image, load_image, boot,
// `pvg inspect`, `pvg pack` — is the same steps run to the end: one definition of the
// rules. The job reads the source through a pointer and keeps it and the policy by
// address: both must outlive it. State: sizeof(Validator), dominated by the verifier
// (3.6 KB, crypto/ed25519.hpp); image::SealJob, the validator with its flash window and
// policy, is 4 016 bytes on the M4F.
// CheckFixedForm: whether a fixed-point form's words are checked, or only where it is (a
// float board's build: fixed_form_check.hpp).
template <typename L, ByteSource Src, bool CheckFixedForm = fixed_check::kChecksFixedForm>
class Validator {
 public:
  Validator() noexcept = default;
  // Loads what it checked into `out` on the way: a whole model (ImageModel), a board's
  // index (ImageIndex: the Gaussians left in the image), or nothing (nullptr).
  template <typename Out>
  Validator(const Src& src, LengthRule rule, Out* out, const ImagePolicy& policy) noexcept {
    reset(src, rule, out, policy);
  }
  Validator(const Src& src, LengthRule rule, std::nullptr_t, const ImagePolicy& policy) noexcept {
    reset(src, rule, nullptr, policy);
  }
  Validator(const Validator&) = delete;
  Validator& operator=(const Validator&) = delete;

  void reset(const Src& src, LengthRule rule, ImageModel<L>* out, const ImagePolicy& policy) noexcept {
    start(src, rule, out, nullptr, policy);
  }
  void reset(const Src& src, LengthRule rule, ImageIndex<L>* out, const ImagePolicy& policy) noexcept {
    start(src, rule, nullptr, out, policy);
  }
  void reset(const Src& src, LengthRule rule, std::nullptr_t, const ImagePolicy& policy) noexcept {
    start(src, rule, nullptr, nullptr, policy);
  }

  // One bounded step; true once the verdict is in result() (further calls do nothing).
  bool step() noexcept {
    switch (stage_) {
      case Stage::framing: next_if(framing(), Stage::hashing); break;
      case Stage::hashing: step_hash(); break;
      case Stage::trust:
        if (trust()) stage_ = result_.signed_image ? Stage::signed_bytes : Stage::content;
        break;
      case Stage::signed_bytes: step_signed_bytes(); break;
      case Stage::signature: step_signature(); break;
      case Stage::content: next_if(header_content(), Stage::chain); break;
      case Stage::chain: next_if(chain(), Stage::params); break;
      case Stage::params:
        if (next_if(params(), Stage::guides)) start_guides();
        break;
      case Stage::guides: step_guide(); break;
      case Stage::fixed_setup: next_if(fixed_setup(), Stage::fixed_guides); break;
      case Stage::fixed_guides: step_fixed_guide(); break;
      case Stage::done: break;
    }
    return stage_ == Stage::done;
  }

  bool done() const noexcept { return stage_ == Stage::done; }
  const ImageCheck& result() const noexcept { return result_; }

  ImageCheck run() noexcept {
    while (!step()) {
    }
    return result_;
  }

 private:
  enum class Stage : std::uint8_t {
    framing, hashing, trust, signed_bytes, signature, content, chain, params, guides, fixed_setup, fixed_guides, done
  };

  void start(const Src& src, LengthRule rule, ImageModel<L>* model, ImageIndex<L>* index,
             const ImagePolicy& policy) noexcept {
    src_ = &src;
    rule_ = rule;
    model_ = model;
    index_ = index;
    if (index_ != nullptr) {  // a reused index must not keep another image's form
      index_->fixed_form_offset = 0;
      for (auto& guide : index_->guides) guide.fixed_record_offset = 0;
    }
    policy_ = &policy;
    result_ = {};
    stage_ = Stage::framing;
  }

  // `store(out)` on each output there is (the model and the index share these members).
  template <typename Store>
  void to_outputs(Store&& store) noexcept {
    if (model_ != nullptr) store(*model_);
    if (index_ != nullptr) store(*index_);
  }

  bool next_if(bool passed, Stage next) noexcept {
    if (passed) stage_ = next;
    return passed;
  }

  bool fail(Reason r, std::uint64_t offset, int guide = -1, int item = -1) noexcept {
    result_.error = {r, static_cast<std::uint32_t>(offset), static_cast<std::int16_t>(guide),
                     static_cast<std::int16_t>(item)};
    stage_ = Stage::done;
    return false;
  }

  template <wire::Record R>
  bool read_record(std::uint64_t offset, R& r) noexcept {
    constexpr std::size_t n = wire::size_of<R>();
    std::array<std::uint8_t, kMaxRecordBytes> buf{};
    if (!src_->read(static_cast<std::uint32_t>(offset), std::span<std::uint8_t>(buf.data(), n))) {
      return fail(Reason::read_failed, offset);
    }
    wire::decode(std::span<const std::uint8_t>(buf.data(), n), r);
    return true;
  }

  // Feeds [at_, end) to `sink` by 64-byte chunks, at most kValidateStepBytes per call;
  // false on a read failure (failed), else whether it reached `end`.
  template <typename Sink>
  bool feed(std::uint32_t end, Sink&& sink, bool& finished) noexcept {
    std::array<std::uint8_t, kHashChunkBytes> chunk{};
    const std::uint32_t stop = end - at_ > kValidateStepBytes ? at_ + kValidateStepBytes : end;
    while (at_ < stop) {
      const std::uint32_t n = std::min<std::uint32_t>(static_cast<std::uint32_t>(chunk.size()), stop - at_);
      const std::span<std::uint8_t> part(chunk.data(), n);
      if (!src_->read(at_, part)) return fail(Reason::read_failed, at_);
      sink(std::span<const std::uint8_t>(part));
      at_ += n;
    }
    finished = at_ == end;
    return true;
  }

  // ---- 1. framing and hash ----
  bool framing() noexcept {
    Header& h = result_.header;
    if (src_->size() < kHeaderBytes) return fail(Reason::truncated_header, src_->size());
    if (!read_record(0, h)) return false;
    result_.header_read = true;
    if (h.magic != kMagic) return fail(Reason::bad_magic, wire::offset_of(&Header::magic));
    if (h.format_version != kFormatVersion && h.format_version != kSignedFormatVersion) {
      return fail(Reason::unsupported_version, wire::offset_of(&Header::format_version));
    }
    if (h.header_size != kHeaderBytes) return fail(Reason::bad_header_size, wire::offset_of(&Header::header_size));
    constexpr auto total_at = wire::offset_of(&Header::total_size);
    if (h.total_size < kHeaderBytes + tail_bytes(h.format_version)) return fail(Reason::total_size_too_small, total_at);
    if (h.total_size > max_image_bytes<L>(h.format_version, h.flags)) return fail(Reason::image_too_large, total_at);
    if (h.total_size > src_->size()) return fail(Reason::truncated, src_->size());
    if (rule_ == LengthRule::exact && h.total_size < src_->size()) {
      return fail(Reason::trailing_bytes, h.total_size);
    }
    sha_.reset();
    at_ = 0;
    return true;
  }

  void step_hash() noexcept {
    const std::uint32_t hashed = result_.header.total_size - static_cast<std::uint32_t>(kTrailerBytes);
    bool finished = false;
    if (!feed(hashed, [this](std::span<const std::uint8_t> part) { sha_.update(part); }, finished) || !finished) return;
    result_.digest = sha_.finish();
    Trailer trailer;
    if (!read_record(hashed, trailer)) return;
    if (trailer.sha256 != result_.digest) {
      fail(Reason::hash_mismatch, hashed);
      return;
    }
    stage_ = Stage::trust;
  }

  // ---- 1b. trust: signature and security version ----
  bool trust() noexcept {
    const Header& h = result_.header;
    constexpr auto version_at = wire::offset_of(&Header::format_version);
    if (h.format_version != kSignedFormatVersion) {
      if (policy_->require_signature()) return fail(Reason::unsigned_image, version_at);
      return security_version();
    }
    return begin_signature();
  }

  // A version-2 image's security version bytes are reserved: zero, checked with the header.
  bool security_version() noexcept {
    const Header& h = result_.header;
    const std::uint32_t version = h.format_version == kSignedFormatVersion ? h.security_version : 0;
    if (version < policy_->min_security_version) {
      return fail(Reason::security_version_too_low, wire::offset_of(&Header::security_version));
    }
    return true;
  }

  std::uint32_t signature_at() const noexcept {
    return result_.header.total_size - static_cast<std::uint32_t>(kTrailerBytes + kSignatureBytes);
  }
  std::uint64_t signature_bytes_at() const noexcept {
    return signature_at() + wire::offset_of(&SignatureSection::signature);
  }

  bool begin_signature() noexcept {
    const std::uint32_t at = signature_at();
    SignatureSection& sig = result_.signature;
    if (!read_record(at, sig)) return false;
    result_.signed_image = true;
    if (sig.algorithm != static_cast<std::uint8_t>(SignatureAlgorithm::ed25519)) {
      return fail(Reason::bad_signature_section, at + wire::offset_of(&SignatureSection::algorithm));
    }
    if (!all_zero(sig.reserved)) return fail(Reason::reserved_not_zero, at + wire::offset_of(&SignatureSection::reserved));
    if (keys::key_id(sig.public_key) != sig.key_id) {
      return fail(Reason::bad_signature_section, at + wire::offset_of(&SignatureSection::key_id));
    }
    // The board's own copy of the key when it has keys; else the image's (self-consistency).
    const keys::PublicKey* key = &sig.public_key;
    if (policy_->require_signature()) {
      key = policy_->keys->find(sig.public_key);
      if (key == nullptr) return fail(Reason::unknown_signing_key, at + wire::offset_of(&SignatureSection::key_id));
    }
    if (verifier_.begin(*key, sig.signature) != crypto::Ed25519Status::ok) {
      return fail(Reason::bad_signature, signature_bytes_at());
    }
    at_ = 0;
    return true;
  }

  void step_signed_bytes() noexcept {
    bool finished = false;
    if (!feed(signature_at(), [this](std::span<const std::uint8_t> part) { verifier_.update(part); }, finished)) return;
    if (finished) stage_ = Stage::signature;
  }

  void step_signature() noexcept {
    const crypto::Ed25519Status s = verifier_.step();
    if (s == crypto::Ed25519Status::pending) return;
    if (s != crypto::Ed25519Status::ok) {
      fail(Reason::bad_signature, signature_bytes_at());
      return;
    }
    if (security_version()) stage_ = Stage::content;
  }

  // ---- 2. header content and section table ----
  bool header_content() noexcept {
    const Header& h = result_.header;
    if ((h.flags & ~kKnownFlags) != 0) return fail(Reason::unknown_flags, wire::offset_of(&Header::flags));
    if (policy_->require_fixed_form && !has_fixed_form()) {
      return fail(Reason::fixed_form_missing, wire::offset_of(&Header::flags));
    }
    if (h.scalar_format != static_cast<std::uint8_t>(ScalarFormat::binary32)) {
      return fail(Reason::unsupported_scalar_format, wire::offset_of(&Header::scalar_format));
    }
    if (!all_zero(h.reserved)) return fail(Reason::reserved_not_zero, wire::offset_of(&Header::reserved));
    if (h.format_version != kSignedFormatVersion && h.security_version != 0) {
      return fail(Reason::reserved_not_zero, wire::offset_of(&Header::security_version));
    }
    constexpr auto guides_at = wire::offset_of(&Header::guide_count);
    constexpr auto gaussians_at = wire::offset_of(&Header::max_gaussians);
    constexpr auto dof_at = wire::offset_of(&Header::dof);
    if (h.guide_count == 0) return fail(Reason::no_guides, guides_at);
    if (h.guide_count > L::kMaxGuides) return fail(Reason::too_many_guides, guides_at);
    if (h.max_gaussians == 0) return fail(Reason::no_gaussians, gaussians_at);
    if (h.max_gaussians > L::kMaxGaussians) return fail(Reason::too_many_gaussians, gaussians_at);
    if (h.dof == 0) return fail(Reason::no_joints, dof_at);
    if (h.dof > L::kMaxDof) return fail(Reason::too_many_joints, dof_at);

    constexpr auto table_at = wire::offset_of(&Header::sections);
    constexpr std::size_t entry = wire::size_of<SectionEntry>();
    const std::array<std::uint64_t, 2> fixed_sizes = {chain_section_bytes(h.dof), kParamsBytes};
    std::uint64_t cursor = kHeaderBytes;
    for (std::size_t i = 0; i < 2; ++i) {
      const SectionEntry& s = h.sections[i];
      if (s.offset != cursor) return fail(Reason::bad_section_layout, table_at + i * entry);
      if (s.size != fixed_sizes[i]) return fail(Reason::section_size_mismatch, table_at + i * entry + 4);
      cursor += s.size;
    }
    const SectionEntry& g = h.sections[static_cast<std::size_t>(Section::guides)];
    if (g.offset != cursor) return fail(Reason::bad_section_layout, table_at + 2 * entry);
    // The guides end at the tail, or where the fixed-point form begins (its size is known
    // once the guides are read: fixed_setup checks that it ends at the tail).
    const std::uint64_t guides_end = std::uint64_t{g.offset} + g.size;
    const std::uint64_t tail_at = std::uint64_t{h.total_size} - tail_bytes(h.format_version);
    if (has_fixed_form() ? guides_end + fixed_setup_bytes(h.dof) > tail_at : guides_end != tail_at) {
      return fail(Reason::section_size_mismatch, table_at + 2 * entry + 4);
    }
    return true;
  }

  bool has_fixed_form() const noexcept { return (result_.header.flags & kFlagFixedForm) != 0; }

  // ---- 3a. chain ----
  bool chain() noexcept {
    const Header& h = result_.header;
    const std::uint64_t at = h.sections[static_cast<std::size_t>(Section::chain)].offset;
    ChainHead head;
    if (!read_record(at, head)) return false;
    if (!all_zero(head.reserved)) return fail(Reason::reserved_not_zero, at + wire::offset_of(&ChainHead::reserved));
    if (head.dof != h.dof) return fail(Reason::chain_dof_mismatch, at);
    if (!all_finite(head.tool_point_m) || !all_finite(head.tool_rotation) || !all_finite(head.gravity_mps2)) {
      return fail(Reason::chain_non_finite, at);
    }
    if (!is_rotation(head.tool_rotation)) return fail(Reason::chain_rotation_not_orthonormal, at);
    const Vec3<float> gravity = to_vec3(head.gravity_mps2);
    const float max_g = math::cst<float>(ImageRanges::kMaxGravityMps2);
    if (!all_within(head.tool_point_m, ImageRanges::kMaxLengthM) || gravity.squaredNorm() > max_g * max_g) {
      return fail(Reason::chain_value_out_of_range, at);
    }
    for (int j = 0; j < h.dof; ++j) {
      const std::uint64_t joint_at = at + kChainHeadBytes + static_cast<std::uint64_t>(j) * kJointBytes;
      Joint rec;
      if (!read_record(joint_at, rec)) return false;
      if (const Reason r = check_joint(rec); r != Reason::ok) return fail(r, joint_at, -1, j);
      to_outputs([&](auto& out) noexcept {
        out.chain.joints[static_cast<std::size_t>(j)] = joint_from_record(rec);
        out.joint_limits.joints[static_cast<std::size_t>(j)] = joint_limit_from_record(rec);
        out.drives.drives[static_cast<std::size_t>(j)] = drive_spec_from_record(rec);
      });
    }
    to_outputs([&](auto& out) noexcept {
      out.chain.dof = h.dof;
      out.joint_limits.dof = h.dof;
      out.drives.dof = h.dof;
      out.chain.tool_point_m = to_vec3(head.tool_point_m);
      out.chain.tool_rotation = to_mat(head.tool_rotation);
      out.chain.gravity_mps2 = gravity;
    });
    return true;
  }

  static Vec3<float> to_vec3(const std::array<float, 3>& a) noexcept { return {a[0], a[1], a[2]}; }

  // RᵀR = I and det R = +1, each within ImageRanges::kUnitTolerance (a proper rotation).
  static bool is_rotation(const std::array<float, 9>& rows) noexcept {
    const Mat3<float> r = to_mat(rows);
    const float tol = math::cst<float>(ImageRanges::kUnitTolerance);
    const Mat3<float> gram = r.transpose() * r - Mat3<float>::Identity();
    const float det = Vec3<float>(r.col(0)).dot(cross(Vec3<float>(r.col(1)), Vec3<float>(r.col(2))));
    return gram.cwiseAbs().maxCoeff() <= tol && math::abs(det - 1.0f) <= tol;
  }

  static Reason check_joint(const Joint& j) noexcept {
    if (!all_finite(j.origin_rotation) || !all_finite(j.origin_position) || !all_finite(j.axis) ||
        !math::is_finite(j.link_mass_kg) || !all_finite(j.link_com_m)) {
      return Reason::chain_non_finite;
    }
    const float tol = math::cst<float>(ImageRanges::kUnitTolerance);
    if (!(math::abs(to_vec3(j.axis).squaredNorm() - 1.0f) <= tol)) return Reason::chain_axis_not_unit;
    if (!is_rotation(j.origin_rotation)) return Reason::chain_rotation_not_orthonormal;
    const float max_mass = math::cst<float>(ImageRanges::kMaxLinkMassKg);
    if (!(j.link_mass_kg >= 0.0f) || j.link_mass_kg > max_mass ||
        !all_within(j.origin_position, ImageRanges::kMaxLengthM) ||
        !all_within(j.link_com_m, ImageRanges::kMaxLengthM)) {
      return Reason::chain_value_out_of_range;
    }
    if (!is_valid(joint_limit_from_record(j))) return Reason::bad_joint_limit;
    if (!is_valid(drive_spec_from_record(j))) return Reason::bad_drive_spec;
    return Reason::ok;
  }

  // ---- 3b. controller parameters ----
  bool params() noexcept {
    const std::uint64_t at = result_.header.sections[static_cast<std::size_t>(Section::params)].offset;
    Params rec;
    if (!read_record(at, rec)) return false;
    const auto field = [at](auto Params::*m) { return at + wire::offset_of(m); };
    if (!all_zero(rec.reserved)) return fail(Reason::reserved_not_zero, field(&Params::reserved));
    if (rec.default_mode > static_cast<std::uint8_t>(GuideMode::hard)) {
      return fail(Reason::bad_default_mode, field(&Params::default_mode));
    }
    const bool no_window = rec.loss_window_cycles == 0 && rec.loss_window_missing == 0;
    if (!no_window && !(rec.loss_window_missing >= 1 && rec.loss_window_missing < rec.loss_window_cycles)) {
      return fail(Reason::bad_loss_window, field(&Params::loss_window_cycles));
    }
    const ControllerParams<float> p = params_from_record(rec);
    using pvg::detail::in_open_closed;
    using pvg::detail::symmetric_with_positive_diagonal;
    // Bounds folded to float at compile time: no double arithmetic on the board.
    const auto c = [](double v) { return math::cst<float>(v); };
    if (!symmetric_with_positive_diagonal(p.stiffness_n_per_m, c(ParamRanges::kMaxStiffness))) {
      return fail(Reason::stiffness_out_of_range, field(&Params::stiffness_n_per_m));
    }
    if (!symmetric_with_positive_diagonal(p.damping_ns_per_m, c(ParamRanges::kMaxDamping))) {
      return fail(Reason::damping_out_of_range, field(&Params::damping_ns_per_m));
    }
    if (!in_open_closed(p.cov_floor_m2, c(ParamRanges::kMinCovFloor), c(ParamRanges::kMaxCovFloor))) {
      return fail(Reason::cov_floor_out_of_range, field(&Params::cov_floor_m2));
    }
    if (!in_open_closed(p.force_cap_n, c(0.0), c(ParamRanges::kMaxForceCap))) {
      return fail(Reason::force_cap_out_of_range, field(&Params::force_cap_n));
    }
    if (!in_open_closed(p.torque_step_cap_nm, c(0.0), c(ParamRanges::kMaxTorqueStep))) {
      return fail(Reason::torque_step_out_of_range, field(&Params::torque_step_cap_nm));
    }
    // (0, 1e3]: the bounds validate_params() applies to these two.
    if (!in_open_closed(p.phase_regularisation_ns, c(0.0), c(1e3))) {
      return fail(Reason::phase_regularisation_out_of_range, field(&Params::phase_regularisation_ns));
    }
    if (!in_open_closed(p.max_phase_rate_per_s, c(0.0), c(1e3))) {
      return fail(Reason::phase_rate_out_of_range, field(&Params::max_phase_rate_per_s));
    }
    if (p.tick_rate_hz < ParamRanges::kMinTickRate || p.tick_rate_hz > ParamRanges::kMaxTickRate) {
      return fail(Reason::tick_rate_out_of_range, field(&Params::tick_rate_hz));
    }
    // The core's own check has the last word, should the two ever drift apart.
    if (validate_params(p) != Status::ok) return fail(Reason::params_rejected_by_core, at);
    to_outputs([&](auto& out) noexcept { out.params = p; });
    return true;
  }

  // ---- 3c. guides, one per step ----
  void start_guides() noexcept {
    const SectionEntry& section = result_.header.sections[static_cast<std::size_t>(Section::guides)];
    cursor_ = section.offset;
    guide_ = 0;
    most_gaussians_ = 0;
  }

  void step_guide() noexcept {
    const Header& h = result_.header;
    if (guide_ < h.guide_count) {
      if (guide()) ++guide_;
      return;
    }
    const SectionEntry& section = h.sections[static_cast<std::size_t>(Section::guides)];
    const std::uint64_t end = std::uint64_t{section.offset} + section.size;
    if (cursor_ != end) {
      fail(Reason::section_size_mismatch, cursor_);
      return;
    }
    if (most_gaussians_ != h.max_gaussians) {
      fail(Reason::max_gaussians_mismatch, wire::offset_of(&Header::max_gaussians));
      return;
    }
    if (has_fixed_form()) {
      stage_ = Stage::fixed_setup;
      return;
    }
    finish();
  }

  void finish() noexcept {
    const Header& h = result_.header;
    to_outputs([&](auto& out) noexcept {
      out.guide_count = h.guide_count;
      out.header = h;
    });
    stage_ = Stage::done;
  }

  // Guide number guide_ at cursor_.
  bool guide() noexcept {
    const Header& h = result_.header;
    const SectionEntry& section = h.sections[static_cast<std::size_t>(Section::guides)];
    const std::uint64_t end = std::uint64_t{section.offset} + section.size;
    const std::uint64_t cursor = cursor_;
    const int g = guide_;
    if (cursor + kGuideHeadBytes > end) return fail(Reason::guide_overruns_section, cursor, g);
    GuideHead head;
    if (!read_record(cursor, head)) return false;
    const int n = head.gaussian_count;
    if (n == 0) return fail(Reason::empty_guide, cursor + wire::offset_of(&GuideHead::gaussian_count), g);
    if (n > h.max_gaussians) {
      return fail(Reason::gaussian_count_over_header, cursor + wire::offset_of(&GuideHead::gaussian_count), g);
    }
    if (!name_is_clean(head)) return fail(Reason::bad_guide_name, cursor + wire::offset_of(&GuideHead::name_length), g);
    for (int k = 0; k < g; ++k) {
      if (ids_[static_cast<std::size_t>(k)] == head.id) return fail(Reason::duplicate_guide_id, cursor, g);
    }
    ids_[static_cast<std::size_t>(g)] = head.id;
    counts_[static_cast<std::size_t>(g)] = head.gaussian_count;
    guide_at_[static_cast<std::size_t>(g)] = static_cast<std::uint32_t>(cursor);
    if (cursor + guide_record_bytes(static_cast<std::size_t>(n)) > end) {
      return fail(Reason::guide_overruns_section, cursor, g);
    }

    float prior_sum = 0.0f;
    for (int e = 0; e < n; ++e) {
      const std::uint64_t at = cursor + kGuideHeadBytes + static_cast<std::uint64_t>(e) * kGaussianBytes;
      Gaussian rec;
      if (!read_record(at, rec)) return false;
      if (const Reason r = check_gaussian(rec); r != Reason::ok) return fail(r, at, g, e);
      prior_sum += math::exp(rec.log_prior);
      if (model_ != nullptr) {
        model_->guides[static_cast<std::size_t>(g)].gmr.components[static_cast<std::size_t>(e)] = gaussian_from_record(rec);
      }
    }
    if (!(math::abs(prior_sum - 1.0f) <= math::cst<float>(ImageRanges::kPriorSumTolerance))) {
      return fail(Reason::priors_do_not_sum_to_one, cursor, g);
    }
    most_gaussians_ = std::max(most_gaussians_, n);
    if (model_ != nullptr) {
      auto& guide = model_->guides[static_cast<std::size_t>(g)];
      guide.id = head.id;
      guide.name.fill('\0');
      for (std::size_t k = 0; k < head.name_length; ++k) guide.name[k] = static_cast<char>(head.name[k]);
      guide.gmr.count = n;
    }
    if (index_ != nullptr) {
      auto& guide = index_->guides[static_cast<std::size_t>(g)];
      guide.id = head.id;
      guide.gaussian_count = head.gaussian_count;
      guide.record_offset = static_cast<std::uint32_t>(cursor);
    }
    cursor_ = cursor + guide_record_bytes(static_cast<std::size_t>(n));
    return true;
  }

  static Reason check_gaussian(const Gaussian& g) noexcept {
    if (!math::is_finite(g.log_prior) || !math::is_finite(g.mean_s) || !math::is_finite(g.inv_var_s) ||
        !math::is_finite(g.log_norm_s) || !all_finite(g.mean_x) || !all_finite(g.slope) || !all_finite(g.cond_cov)) {
      return Reason::gaussian_non_finite;
    }
    if (!(g.inv_var_s > 0.0f) || g.inv_var_s > math::cst<float>(ImageRanges::kMaxInvPhaseVariance)) {
      return Reason::phase_variance_out_of_range;
    }
    // log_norm_s = −½ log(2π σ_S²) = ½ (log(1/σ_S²) − log 2π).
    const float expected = 0.5f * (math::log(g.inv_var_s) - math::cst<float>(1.8378770664093453));
    if (!(math::abs(g.log_norm_s - expected) <= math::cst<float>(ImageRanges::kNormaliserTolerance))) {
      return Reason::normaliser_inconsistent;
    }
    if (g.log_prior > 0.0f) return Reason::prior_out_of_range;
    if (g.mean_s < math::cst<float>(ImageRanges::kMinMeanPhase) ||
        g.mean_s > math::cst<float>(ImageRanges::kMaxMeanPhase) || !all_within(g.mean_x, ImageRanges::kMaxLengthM) ||
        !all_within(g.slope, ImageRanges::kMaxSlope) || !all_within(g.cond_cov, ImageRanges::kMaxCovarianceM2)) {
      return Reason::gaussian_value_out_of_range;
    }
    const Mat3<float> c = to_mat(g.cond_cov);
    if (!(c(0, 1) == c(1, 0) && c(0, 2) == c(2, 0) && c(1, 2) == c(2, 1))) return Reason::covariance_not_symmetric;
    const std::array<float, 3> lambda = symmetric_eigenvalues(c);
    const float lo = std::min({lambda[0], lambda[1], lambda[2]});
    const float hi = std::max({lambda[0], lambda[1], lambda[2]});
    // Both tests: the eigenvalues decide, and the Cholesky factor the tick uses must exist.
    if (!(lo > 0.0f) || !Cholesky3<float>::factor(c, 0.0f).ok) return Reason::covariance_not_positive_definite;
    if (hi > math::cst<float>(ImageRanges::kMaxConditionNumber) * lo) return Reason::covariance_ill_conditioned;
    return Reason::ok;
  }

  // ---- 4. the fixed-point form: head, parameters and both chain copies in one step ----
  bool fixed_setup() noexcept {
    const Header& h = result_.header;
    const SectionEntry& guides = h.sections[static_cast<std::size_t>(Section::guides)];
    const std::uint64_t at = std::uint64_t{guides.offset} + guides.size;
    std::uint64_t size = fixed_setup_bytes(h.dof);
    for (int g = 0; g < h.guide_count; ++g) size += fixed_guide_bytes(counts_[static_cast<std::size_t>(g)]);
    if (at + size != std::uint64_t{h.total_size} - tail_bytes(h.format_version)) return fail(Reason::fixed_form_layout, at);
    if constexpr (!CheckFixedForm) {
      guide_ = h.guide_count;  // a board that never reads the words: where they are is all (fixed_form_check.hpp)
      return true;
    } else {
      return check_fixed_setup(at);
    }
  }

  bool check_fixed_setup(std::uint64_t at) noexcept {
    const Header& h = result_.header;
    FixedFormHead head;
    if (!read_record(at, head)) return false;
    if (head.formats != kFixedFormats) return fail(Reason::fixed_form_unsupported, at);
    if (!all_zero(head.reserved)) return fail(Reason::reserved_not_zero, at + wire::offset_of(&FixedFormHead::reserved));
    if (head.dof != h.dof || head.guide_count != h.guide_count) return fail(Reason::fixed_form_layout, at);

    const std::uint64_t params_at = at + kFixedFormHeadBytes;
    FixedParams fixed_params;
    Params params;
    if (!read_record(params_at, fixed_params) ||
        !read_record(h.sections[static_cast<std::size_t>(Section::params)].offset, params)) {
      return false;
    }
    if (const Reason r = fixed_check::check_params<L>(fixed_params, params); r != Reason::ok) return fail(r, params_at);
    cov_limit_m2_ = params.cov_floor_m2 * fixed_check::kMaxCovarianceToFloor * (1.0f + fixed_check::kRelativeSlack);

    const std::uint64_t chain_at = h.sections[static_cast<std::size_t>(Section::chain)].offset;
    ChainHead chain_head;
    if (!read_record(chain_at, chain_head)) return false;
    fixed_check::ChainBounds bounds;
    bounds.start(chain_head);
    std::uint64_t cursor = params_at + kFixedParamsBytes;
    for (int copy = 0; copy < 2; ++copy) {  // Pose, then Scalar
      FixedChainHead fixed_head;
      if (!read_record(cursor, fixed_head)) return false;
      const bool head_exact = copy == 0 ? fixed_check::chain_head_exact<fixed::kPoseFracBits>(fixed_head, chain_head)
                                         : fixed_check::chain_head_exact<fixed::kScalarFracBits>(fixed_head, chain_head);
      if (!head_exact) return fail(Reason::fixed_form_mismatch, cursor);
      cursor += kFixedChainHeadBytes;
      for (int j = 0; j < h.dof; ++j) {
        FixedJoint fixed_joint;
        Joint joint;
        if (!read_record(cursor, fixed_joint) ||
            !read_record(chain_at + kChainHeadBytes + static_cast<std::uint64_t>(j) * kJointBytes, joint)) {
          return false;
        }
        if (copy == 0 && !bounds.add(joint)) return fail(Reason::fixed_form_out_of_range, cursor, -1, j);
        const bool joint_exact = copy == 0 ? fixed_check::joint_exact<fixed::kPoseFracBits>(fixed_joint, joint)
                                            : fixed_check::joint_exact<fixed::kScalarFracBits>(fixed_joint, joint);
        if (!joint_exact) return fail(Reason::fixed_form_mismatch, cursor, -1, j);
        cursor += kFixedJointBytes;
      }
    }
    if (!bounds.end(chain_head)) return fail(Reason::fixed_form_out_of_range, chain_at);
    if (index_ != nullptr) index_->fixed_form_offset = static_cast<std::uint32_t>(at);
    cursor_ = cursor;
    guide_ = 0;
    return true;
  }

  // One guide of the form per step, at cursor_.
  void step_fixed_guide() noexcept {
    const Header& h = result_.header;
    if (guide_ == h.guide_count) {
      finish();
      return;
    }
    if constexpr (CheckFixedForm) check_fixed_guide();
  }

  void check_fixed_guide() noexcept {
    const auto g = static_cast<std::size_t>(guide_);
    const std::uint64_t at = cursor_;
    const auto float_at = [this, g](int e) noexcept {
      return guide_at_[g] + kGuideHeadBytes + static_cast<std::uint64_t>(e) * kGaussianBytes;
    };
    // The guide's largest covariance entry sets the scale the loader picks.
    float max_cov_m2 = 0.0f;
    for (int e = 0; e < counts_[g]; ++e) {
      Gaussian gaussian;
      if (!read_record(float_at(e), gaussian)) return;
      for (const float c : gaussian.cond_cov) max_cov_m2 = std::max(max_cov_m2, math::abs(c));
    }
    FixedGuideHead head;
    if (!read_record(at, head)) return;
    if (const Reason r = fixed_check::check_guide_head(head, ids_[g], counts_[g], max_cov_m2, cov_limit_m2_);
        r != Reason::ok) {
      fail(r, at, guide_);
      return;
    }
    const float cov_unit = fixed_check::pow2(2 * head.cov_scale);
    for (int e = 0; e < head.gaussian_count; ++e) {
      const std::uint64_t fixed_at = at + kFixedGuideHeadBytes + static_cast<std::uint64_t>(e) * kFixedGaussianBytes;
      FixedGaussian fixed_gaussian;
      Gaussian gaussian;
      if (!read_record(fixed_at, fixed_gaussian) || !read_record(float_at(e), gaussian)) return;
      if (const Reason r = fixed_check::check_gaussian(fixed_gaussian, gaussian, cov_unit); r != Reason::ok) {
        fail(r, fixed_at, guide_, e);
        return;
      }
    }
    if (index_ != nullptr) index_->guides[g].fixed_record_offset = static_cast<std::uint32_t>(at);
    cursor_ = at + fixed_guide_bytes(head.gaussian_count);
    ++guide_;
  }

  static Mat3<float> to_mat(const std::array<float, 9>& a) noexcept {
    Mat3<float> m;
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) m(r, k) = a[static_cast<std::size_t>(3 * r + k)];
    }
    return m;
  }

  const Src* src_ = nullptr;
  LengthRule rule_ = LengthRule::exact;
  ImageModel<L>* model_ = nullptr;  // loaded on the way, when given
  ImageIndex<L>* index_ = nullptr;
  const ImagePolicy* policy_ = nullptr;
  ImageCheck result_{};
  Stage stage_ = Stage::done;
  std::uint32_t at_ = 0;  // hashing: the next byte to feed
  crypto::Sha256 sha_{};
  crypto::Ed25519Verifier verifier_{};
  std::uint64_t cursor_ = 0;  // guides: the next guide record
  int guide_ = 0;
  int most_gaussians_ = 0;
  std::array<std::uint16_t, static_cast<std::size_t>(L::kMaxGuides)> ids_{};
  std::array<std::uint8_t, static_cast<std::size_t>(L::kMaxGuides)> counts_{};     // Gaussians per guide
  std::array<std::uint32_t, static_cast<std::size_t>(L::kMaxGuides)> guide_at_{};  // each GuideHead's offset
  float cov_limit_m2_ = 0;  // the fixed-point form's largest covariance entry: 1024 floors
};

}  // namespace detail

// Validates without loading anything, under the board's `policy` (default: a board
// without keys or counter).
template <typename L = DefaultLimits, ByteSource Src>
ImageCheck check_image(const Src& src, LengthRule rule = LengthRule::exact, const ImagePolicy& policy = {}) noexcept {
  return detail::Validator<L, Src>(src, rule, nullptr, policy).run();
}

// Validates and loads into `out`. On failure `out` is partly overwritten: load into a
// model that is not in use (slots.hpp does), or check_image() first.
template <typename L = DefaultLimits, ByteSource Src>
ImageCheck load_image(const Src& src, ImageModel<L>& out, LengthRule rule = LengthRule::exact,
                      const ImagePolicy& policy = {}) noexcept {
  return detail::Validator<L, Src>(src, rule, &out, policy).run();
}
// The same, into a board's index (the guides' Gaussians stay in `src`: read_guide).
template <typename L = DefaultLimits, ByteSource Src>
ImageCheck load_image(const Src& src, ImageIndex<L>& out, LengthRule rule = LengthRule::exact,
                      const ImagePolicy& policy = {}) noexcept {
  return detail::Validator<L, Src>(src, rule, &out, policy).run();
}

template <typename L = DefaultLimits>
ImageCheck check_image(std::span<const std::uint8_t> bytes, LengthRule rule = LengthRule::exact,
                       const ImagePolicy& policy = {}) noexcept {
  return check_image<L>(SpanSource(bytes), rule, policy);
}
template <typename L = DefaultLimits>
ImageCheck load_image(std::span<const std::uint8_t> bytes, ImageModel<L>& out, LengthRule rule = LengthRule::exact,
                      const ImagePolicy& policy = {}) noexcept {
  return load_image<L>(SpanSource(bytes), out, rule, policy);
}

// Compiled once, in core/src/instances/image.cpp.
extern template ImageCheck check_image<DefaultLimits, SpanSource>(const SpanSource&, LengthRule,
                                                                  const ImagePolicy&) noexcept;
extern template ImageCheck load_image<DefaultLimits, SpanSource>(const SpanSource&, ImageModel<DefaultLimits>&,
                                                                 LengthRule, const ImagePolicy&) noexcept;

}  // namespace pvg::image
