// Assembles an image from its records: fills in the header's counts and section table,
// lays the sections out back to back and appends the SHA-256 trailer. The host writer
// uses this; it does not judge the content (the validator does), it only refuses what
// the format cannot express. No heap: the caller supplies the output buffer.
#pragma once

#include <cstdint>
#include <span>

#include <algorithm>
#include <array>

#include "pvg/crypto/sha256.hpp"
#include "pvg/image/format.hpp"

namespace pvg::image {

struct GuideRecords {
  GuideHead head{};                      // id, name, name_length (gaussian_count is filled in)
  std::span<const Gaussian> gaussians{};
};

struct ImageRecords {
  // A signed (version-3) image: the signature section is laid out with `signer`'s key id
  // and public key and a zero signature, for the signer to fill in (sign_image below).
  bool signed_image = false;
  std::uint32_t security_version = 0;  // signed images only (version 2 has none)
  std::array<std::uint8_t, 32> signer{};  // the signer's Ed25519 public key
  std::uint32_t flags = 0;
  std::uint32_t sequence = 0;
  std::uint64_t created_unix_s = 0;
  ChainHead chain_head{};           // tool point, gravity (dof is filled in)
  std::span<const Joint> joints{};
  Params params{};
  std::span<const GuideRecords> guides{};
  // The fixed-point form (image/fixed_form.hpp encode_fixed_form), laid after the guides
  // with the header's kFlagFixedForm set; empty: none.
  std::span<const std::uint8_t> fixed_form{};
};

enum class EncodeStatus : std::uint8_t {
  ok = 0,
  buffer_too_small,  // the output span is shorter than encoded_size()
  count_too_large,   // more than 255 guides, Gaussians in a guide or joints
  image_too_large,   // beyond 4 GiB
};

struct EncodeResult {
  EncodeStatus status = EncodeStatus::ok;
  std::size_t size = 0;  // bytes written
};

constexpr std::size_t encoded_size(const ImageRecords& in) noexcept {
  std::size_t n = kHeaderBytes + chain_section_bytes(in.joints.size()) + kParamsBytes +
                  tail_bytes(in.signed_image ? kSignedFormatVersion : kFormatVersion);
  for (const GuideRecords& g : in.guides) n += guide_record_bytes(g.gaussians.size());
  return n + in.fixed_form.size();
}

// Writes the SHA-256 of image[0, size − 32) into its last 32 bytes.
inline void seal_image(std::span<std::uint8_t> image) noexcept {
  if (image.size() < kTrailerBytes) return;
  const std::size_t hashed = image.size() - kTrailerBytes;
  const crypto::Sha256Digest d = crypto::sha256(image.first(hashed));
  for (std::size_t i = 0; i < d.size(); ++i) image[hashed + i] = d[i];
}

inline EncodeResult encode_image(const ImageRecords& in, std::span<std::uint8_t> out) noexcept {
  constexpr std::size_t kMaxCount = 255;
  if (in.guides.size() > kMaxCount || in.joints.size() > kMaxCount) return {EncodeStatus::count_too_large, 0};
  std::size_t most_gaussians = 0;
  for (const GuideRecords& g : in.guides) {
    if (g.gaussians.size() > kMaxCount) return {EncodeStatus::count_too_large, 0};
    if (g.gaussians.size() > most_gaussians) most_gaussians = g.gaussians.size();
  }
  const std::size_t total = encoded_size(in);
  if (total > 0xFFFFFFFFu) return {EncodeStatus::image_too_large, 0};
  if (out.size() < total) return {EncodeStatus::buffer_too_small, 0};

  Header h;
  h.format_version = in.signed_image ? kSignedFormatVersion : kFormatVersion;
  h.security_version = in.signed_image ? in.security_version : 0;
  h.header_size = static_cast<std::uint16_t>(kHeaderBytes);
  h.total_size = static_cast<std::uint32_t>(total);
  h.flags = in.fixed_form.empty() ? (in.flags & ~kFlagFixedForm) : (in.flags | kFlagFixedForm);  // the flag says whether the form is there
  h.guide_count = static_cast<std::uint8_t>(in.guides.size());
  h.max_gaussians = static_cast<std::uint8_t>(most_gaussians);
  h.dof = static_cast<std::uint8_t>(in.joints.size());
  h.sequence = in.sequence;
  h.created_unix_s = in.created_unix_s;
  const std::size_t chain_bytes = chain_section_bytes(in.joints.size());
  const std::size_t params_at = kHeaderBytes + chain_bytes;
  const std::size_t guides_at = params_at + kParamsBytes;
  h.sections[static_cast<std::size_t>(Section::chain)] = {static_cast<std::uint32_t>(kHeaderBytes),
                                                           static_cast<std::uint32_t>(chain_bytes)};
  h.sections[static_cast<std::size_t>(Section::params)] = {static_cast<std::uint32_t>(params_at),
                                                            static_cast<std::uint32_t>(kParamsBytes)};
  h.sections[static_cast<std::size_t>(Section::guides)] = {
      static_cast<std::uint32_t>(guides_at),
      static_cast<std::uint32_t>(total - tail_bytes(h.format_version) - in.fixed_form.size() - guides_at)};

  wire::Writer w(out.first(total));
  w(h);
  ChainHead chain_head = in.chain_head;
  chain_head.dof = h.dof;
  w(chain_head);
  for (const Joint& j : in.joints) w(j);
  w(in.params);
  for (const GuideRecords& g : in.guides) {
    GuideHead head = g.head;
    head.gaussian_count = static_cast<std::uint8_t>(g.gaussians.size());
    w(head);
    for (const Gaussian& e : g.gaussians) w(e);
  }
  for (const std::uint8_t b : in.fixed_form) w(b);
  if (in.signed_image) {
    SignatureSection sig;
    sig.public_key = in.signer;
    const crypto::Sha256Digest id = crypto::sha256(in.signer);
    std::copy_n(id.begin(), sig.key_id.size(), sig.key_id.begin());
    w(sig);
  }
  w(Trailer{});
  seal_image(out.first(total));
  return {EncodeStatus::ok, total};
}

// The bytes a signed image's signature covers: [0, the signature section) (0 for an
// image that is not version 3 or too short to be one).
inline std::size_t signed_bytes(std::span<const std::uint8_t> image) noexcept {
  if (image.size() < kHeaderBytes + kSignatureBytes + kTrailerBytes) return 0;
  if ((std::uint16_t{image[4]} | std::uint16_t(std::uint16_t{image[5]} << 8)) != kSignedFormatVersion) return 0;
  return image.size() - kSignatureBytes - kTrailerBytes;
}

// Puts `signature` (Ed25519 over image[0, signed_bytes)) into a signed image's signature
// section and seals it again. False when the image is not a signed one.
inline bool sign_image(std::span<std::uint8_t> image, std::span<const std::uint8_t, 64> signature) noexcept {
  const std::size_t at = signed_bytes(image);
  if (at == 0) return false;
  std::copy(signature.begin(), signature.end(), image.begin() + static_cast<std::ptrdiff_t>(at + wire::offset_of(&SignatureSection::signature)));
  seal_image(image);
  return true;
}

}  // namespace pvg::image
