// Reads an image back for people and scripts: header, sections, chain, parameters and
// guides, and the firmware validator's verdict (with this build's limits). Decoding is
// best effort and bounded by the bytes given, so a damaged image still shows what it
// claims; only a valid image's values are trustworthy, and the report says which it is.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "pvg/image/format.hpp"
#include "pvg/image/validate.hpp"

namespace pvg::host {

struct InspectedGuide {
  std::uint16_t id = 0;
  std::string name;
  int gaussians = 0;
  std::uint32_t offset = 0;  // of its record [bytes]
  bool has_rail = false;     // valid images only
  std::array<double, 3> rail_start_m{};  // μ_vm(0)
  std::array<double, 3> rail_end_m{};    // μ_vm(1)
};

struct ImageReport {
  std::size_t size_bytes = 0;
  image::ImageCheck verdict{};
  bool header_read = false;
  image::Header header{};
  bool chain_read = false;
  image::ChainHead chain_head{};
  std::vector<image::Joint> joints;
  bool params_read = false;
  image::Params params{};
  std::vector<InspectedGuide> guides;
  std::array<std::uint8_t, 32> stored_sha256{};  // the trailer as found (when there is one)
  bool board_refused = false;  // the content is valid, the app's rules on the default board refuse it (verdict)
  // Trust: the signature section as found (a version-3 image), and what it was judged by.
  bool signed_image = false;
  image::SignatureSection signature{};
  bool keys_given = false;              // judged against a board's key area (`--keys`)
  keys::TrustedKeys keys{};             // that key area
  std::uint32_t min_security_version = 0;  // the board's security counter (`--security-counter`)
  bool ok() const noexcept { return verdict.ok(); }
};

// `policy`: the board's trust (its key area, its counter); default: none, so a signed image
// is only checked to be self-consistent.
ImageReport inspect_image(std::span<const std::uint8_t> bytes, const image::ImagePolicy& policy = {});

// The app's rules (app/image_rules.hpp) on a valid image, for the default board
// (app::default_board: `pvg app` with no options): ok, or the board_* reason.
image::ImageError board_verdict(std::span<const std::uint8_t> bytes);
// "the default board (pvg app: 7 drives, CAN FD 1000/5000 kbit/s, standard CiA 402 profile)".
std::string default_board_text(int dof);

// "<reason text> [<name>, code N] at byte B (guide 1 'upper' id 2, Gaussian 3)".
std::string describe_image_error(const image::ImageError& error, std::span<const std::uint8_t> bytes);

// The security version and signature lines of report_text (the signer's key id, the verdict).
std::string signature_text(const ImageReport& report);
std::string report_text(const ImageReport& report, const std::string& source);
std::string report_json(const ImageReport& report, const std::string& source);  // pretty-printed

}  // namespace pvg::host
