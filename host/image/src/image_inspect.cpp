#include "pvg/robot/drive_spec.hpp"
#include "pvg/host/image_inspect.hpp"

#include <optional>
#include <utility>

#include <cmath>
#include <memory>
#include <cstdio>
#include <ctime>
#include <nlohmann/json.hpp>

#include "pvg/app/image_rules.hpp"
#include "pvg/gmr/evaluate.hpp"
#include "pvg/guide/mode.hpp"
#include "pvg/image/model.hpp"
#include "pvg/host/signing.hpp"

namespace pvg::host {
namespace {

// Where the fixed-point form is (image/fixed_form.hpp): after the guides, up to the tail.
std::optional<std::pair<std::uint32_t, std::uint32_t>> fixed_form_extent(const image::Header& h) {
  if ((h.flags & image::kFlagFixedForm) == 0) return std::nullopt;
  const image::SectionEntry& g = h.sections[static_cast<std::size_t>(image::Section::guides)];
  const std::uint64_t at = std::uint64_t{g.offset} + g.size;
  const std::uint64_t tail = image::tail_bytes(h.format_version);
  if (std::uint64_t{h.total_size} < at + tail) return std::nullopt;
  return std::pair{static_cast<std::uint32_t>(at), static_cast<std::uint32_t>(h.total_size - tail - at)};
}

using nlohmann::json;

template <wire::Record R>
bool decode_at(std::span<const std::uint8_t> bytes, std::uint64_t offset, R& out) {
  constexpr std::size_t n = wire::size_of<R>();
  if (offset > bytes.size() || bytes.size() - offset < n) return false;
  return wire::decode(bytes.subspan(static_cast<std::size_t>(offset), n), out);
}

std::string hex(std::span<const std::uint8_t> b) {
  std::string s;
  char buf[3];
  for (const std::uint8_t v : b) {
    std::snprintf(buf, sizeof buf, "%02x", v);
    s += buf;
  }
  return s;
}

std::string utc(std::uint64_t unix_s) {
  const auto t = static_cast<std::time_t>(unix_s);
  std::tm tm{};
  if (gmtime_r(&t, &tm) == nullptr) return "?";
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// snprintf rather than string concatenation: GCC 12 at -O3 warns falsely (-Wrestrict)
// about `"(" + std::string`.
std::string vec3(const std::array<float, 3>& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.4g, %.4g, %.4g)", static_cast<double>(v[0]), static_cast<double>(v[1]),
                static_cast<double>(v[2]));
  return buf;
}
std::string vec3(const std::array<double, 3>& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.3f, %.3f, %.3f)", v[0], v[1], v[2]);
  return buf;
}

std::string mode_name(std::uint8_t m) {
  return m <= static_cast<std::uint8_t>(GuideMode::hard) ? to_string(static_cast<GuideMode>(m)) : "invalid";
}

std::string name_of(const image::GuideHead& h) {
  const std::size_t n = std::min<std::size_t>(h.name_length, h.name.size());
  return std::string(h.name.begin(), h.name.begin() + static_cast<std::ptrdiff_t>(n));
}

constexpr const char* kSectionNames[] = {"chain", "params", "guides"};

json matrix_json(const std::array<float, 9>& m) {
  json rows = json::array();
  for (int r = 0; r < 3; ++r) {
    rows.push_back({m[static_cast<std::size_t>(3 * r)], m[static_cast<std::size_t>(3 * r + 1)],
                    m[static_cast<std::size_t>(3 * r + 2)]});
  }
  return rows;
}

}  // namespace

namespace {
using BoardConfig = app::AppConfig<float, config::kMaxDof>;
}  // namespace

image::ImageError board_verdict(std::span<const std::uint8_t> bytes) {
  auto model = std::make_unique<image::ImageModel<DefaultLimits>>();
  const image::ImageCheck check = image::load_image<DefaultLimits>(bytes, *model);
  if (!check.ok()) return check.error;
  return app::check_for_board(*model, app::default_board<float, config::kMaxDof>(model->chain.dof));
}

std::string default_board_text(int dof) {
  const BoardConfig c = app::default_board<float, config::kMaxDof>(dof);
  return "the default board (pvg app: " + std::to_string(c.drives) + " drives, CAN FD " +
         std::to_string(c.rates.nominal_bps / 1000) + "/" + std::to_string(c.rates.data_bps / 1000) +
         " kbit/s, standard CiA 402 profile, telemetry " + std::to_string(c.telemetry_hz) + " Hz)";
}

ImageReport inspect_image(std::span<const std::uint8_t> bytes, const image::ImagePolicy& policy) {
  ImageReport r;
  r.size_bytes = bytes.size();
  r.keys_given = policy.keys != nullptr;
  if (policy.keys != nullptr) r.keys = *policy.keys;
  r.min_security_version = policy.min_security_version;
  auto model_storage = std::make_unique<image::ImageModel<DefaultLimits>>();
  image::ImageModel<DefaultLimits>& model = *model_storage;
  r.verdict = image::load_image<DefaultLimits>(bytes, model, image::LengthRule::exact, policy);
  r.signed_image = r.verdict.signed_image;
  r.signature = r.verdict.signature;
  if (r.verdict.ok()) {
    const image::ImageError board = app::check_for_board(model, app::default_board<float, config::kMaxDof>(model.chain.dof));
    if (!board.ok()) {
      r.verdict.error = board;
      r.board_refused = true;
    }
  }
  if (!decode_at(bytes, 0, r.header)) return r;
  r.header_read = true;
  if (r.header.total_size >= image::kTrailerBytes && r.header.total_size <= bytes.size()) {
    const auto trailer = bytes.subspan(r.header.total_size - image::kTrailerBytes, image::kTrailerBytes);
    std::copy(trailer.begin(), trailer.end(), r.stored_sha256.begin());
  }

  const auto& sections = r.header.sections;
  const std::uint64_t chain_at = sections[static_cast<std::size_t>(image::Section::chain)].offset;
  if (decode_at(bytes, chain_at, r.chain_head)) {
    r.chain_read = true;
    for (std::size_t j = 0; j < r.chain_head.dof && j < 16; ++j) {
      image::Joint joint;
      if (!decode_at(bytes, chain_at + image::kChainHeadBytes + j * image::kJointBytes, joint)) break;
      r.joints.push_back(joint);
    }
  }
  r.params_read = decode_at(bytes, sections[static_cast<std::size_t>(image::Section::params)].offset, r.params);

  std::uint64_t cursor = sections[static_cast<std::size_t>(image::Section::guides)].offset;
  for (int g = 0; g < r.header.guide_count; ++g) {
    image::GuideHead head;
    if (!decode_at(bytes, cursor, head)) break;
    InspectedGuide info;
    info.id = head.id;
    info.name = name_of(head);
    info.gaussians = head.gaussian_count;
    info.offset = static_cast<std::uint32_t>(cursor);
    if ((r.ok() || r.board_refused) && g < model.guide_count) {
      const auto& gmr = model.guides[static_cast<std::size_t>(g)].gmr;
      const Vec3<float> a = evaluate_gmr(gmr, 0.0f, 0.0f).mean;
      const Vec3<float> b = evaluate_gmr(gmr, 1.0f, 0.0f).mean;
      info.has_rail = true;
      for (int k = 0; k < 3; ++k) {
        info.rail_start_m[static_cast<std::size_t>(k)] = static_cast<double>(a(k));
        info.rail_end_m[static_cast<std::size_t>(k)] = static_cast<double>(b(k));
      }
    }
    r.guides.push_back(info);
    cursor += image::guide_record_bytes(head.gaussian_count);
  }
  return r;
}

std::string describe_image_error(const image::ImageError& e, std::span<const std::uint8_t> bytes) {
  std::string s = std::string(image::to_string(e.reason)) + " [" + image::name(e.reason) + ", code " +
                  std::to_string(static_cast<int>(e.reason)) + "] at byte " + std::to_string(e.offset);
  if (e.guide >= 0) {
    s += " (guide " + std::to_string(e.guide);
    const ImageReport r = inspect_image(bytes);
    if (static_cast<std::size_t>(e.guide) < r.guides.size()) {
      const InspectedGuide& g = r.guides[static_cast<std::size_t>(e.guide)];
      s += " '" + g.name + "' id " + std::to_string(g.id);
    }
    if (e.item >= 0) s += ", Gaussian " + std::to_string(e.item);
    s += ")";
  } else if (e.item >= 0) {
    s += " (joint " + std::to_string(e.item) + ")";
  }
  return s;
}

namespace {

// Whether the trust checks passed: the verdict is past them (ok, or a later reason).
bool trust_passed(const ImageReport& r) {
  const image::Reason reason = r.verdict.error.reason;
  if (image::is_trust_reason(reason)) return false;
  const int code = static_cast<int>(reason);
  return r.ok() || code >= static_cast<int>(image::Reason::unknown_flags);  // framing (1..10) comes before trust
}

std::string signature_verdict(const ImageReport& r) {
  const image::Reason reason = r.verdict.error.reason;
  if (image::is_trust_reason(reason) && reason != image::Reason::security_version_too_low) {
    return std::string("REFUSED: ") + image::to_string(reason) + " [" + image::name(reason) + "]";
  }
  if (!trust_passed(r)) return "not checked (the image failed an earlier check)";
  if (!r.signed_image) {
    return r.keys_given && r.keys.require_signature() ? "REFUSED" : "none needed (no key provisioned)";
  }
  if (r.keys_given && r.keys.require_signature()) return "valid, by a key the board trusts";
  return std::string("valid (self-consistent: it verifies under the key it carries; ") +
         (r.keys_given ? "the board has no key provisioned" : "no --keys given, so the signer is not checked") + ")";
}

}  // namespace

std::string signature_text(const ImageReport& r) {
  std::string out;
  if (r.header_read) {
    const bool v3 = r.header.format_version == image::kSignedFormatVersion;
    out += "security version " + std::to_string(v3 ? r.header.security_version : 0u) +
           (v3 ? "" : " (an unsigned image carries none)");
    if (r.min_security_version != 0) out += ", board counter " + std::to_string(r.min_security_version);
    if (r.verdict.error.reason == image::Reason::security_version_too_low) out += ": REFUSED (rollback)";
    out += "\n";
  }
  if (r.signed_image) {
    out += "signature: Ed25519, key id " + key_id_hex(r.signature.key_id) + ": " + signature_verdict(r) + "\n";
  } else {
    out += "signature: none (unsigned, format 2): " + signature_verdict(r) + "\n";
  }
  if (r.keys_given) {
    out += "board keys: " + std::string(keys::to_string(r.keys.state));
    if (r.keys.state == keys::KeyAreaState::provisioned) {
      out += ", " + std::to_string(r.keys.key_count) + " key(s):";
      for (std::size_t i = 0; i < r.keys.key_count; ++i) out += " " + key_id_hex(keys::key_id(r.keys.keys[i]));
    }
    out += "\n";
  }
  return out;
}

std::string report_text(const ImageReport& r, const std::string& source) {
  std::string out = source + ": " + std::to_string(r.size_bytes) + " bytes\n";
  const image::ImageError& e = r.verdict.error;
  if (r.ok()) {
    out += "verdict: valid (firmware validator, limits " + std::to_string(DefaultLimits::kMaxGuides) + " guides, " +
           std::to_string(DefaultLimits::kMaxGaussians) + " Gaussians, " + std::to_string(DefaultLimits::kMaxDof) +
           " joints)\n";
  } else {
    out += "verdict: INVALID: " + describe_image_error(e, {}) + "\n";
    if (r.board_refused) {
      out += "         the image is valid, but the app refuses it on " + default_board_text(r.chain_head.dof) + "\n";
    } else {
      if (e.guide >= 0 && static_cast<std::size_t>(e.guide) < r.guides.size()) {
        out += "         in guide '" + r.guides[static_cast<std::size_t>(e.guide)].name + "'\n";
      }
      out += "         (the values below are as found, not verified)\n";
    }
  }
  if (!r.header_read) return out;
  const image::Header& h = r.header;
  char buf[256];
  std::snprintf(buf, sizeof buf, "header: format %u, header %u B, total %u B, flags 0x%x, scalar %s\n",
                static_cast<unsigned>(h.format_version), static_cast<unsigned>(h.header_size), h.total_size, h.flags,
                h.scalar_format == 1 ? "binary32" : "unknown");
  out += buf;
  out += "        sequence " + std::to_string(h.sequence) + ", created " + utc(h.created_unix_s) + "\n";
  out += "        needs " + std::to_string(h.guide_count) + " guides, " + std::to_string(h.max_gaussians) +
         " Gaussians per guide, " + std::to_string(h.dof) + " joints\n";
  out += "sections:\n";
  for (std::size_t i = 0; i < image::kSectionCount; ++i) {
    std::snprintf(buf, sizeof buf, "  %-8s at %6u, %6u B\n", kSectionNames[i], h.sections[i].offset, h.sections[i].size);
    out += buf;
  }
  if (const auto form = fixed_form_extent(h)) {
    std::snprintf(buf, sizeof buf, "  %-8s at %6u, %6u B  (the fixed-point form: Q5.26, Q13.18, Q1.30)\n", "fixed",
                  form->first, form->second);
    out += buf;
  }
  if (h.format_version == image::kSignedFormatVersion && h.total_size >= image::tail_bytes(h.format_version)) {
    std::snprintf(buf, sizeof buf, "  %-8s at %6u, %6u B\n", "signature",
                  h.total_size - static_cast<std::uint32_t>(image::tail_bytes(h.format_version)),
                  static_cast<unsigned>(image::kSignatureBytes));
    out += buf;
  }
  std::snprintf(buf, sizeof buf, "  %-8s at %6u, %6u B  sha256 ", "trailer",
                h.total_size >= 32 ? h.total_size - 32 : 0, 32u);
  out += buf + hex(r.stored_sha256) + "\n";
  out += signature_text(r);
  if (r.chain_read) {
    double mass = 0;
    for (const auto& j : r.joints) mass += static_cast<double>(j.link_mass_kg);
    out += "chain: " + std::to_string(r.chain_head.dof) + " joints, tool point " + vec3(r.chain_head.tool_point_m) +
           " m, gravity " + vec3(r.chain_head.gravity_mps2) + " m/s², moving mass " + fmt("%.3f", mass) + " kg\n";
    int n = 0;
    for (const auto& jt : r.joints) {
      std::snprintf(buf, sizeof buf, "  joint %d: position %.4f .. %.4f rad, velocity %.4g rad/s, effort %.4g N m\n", ++n,
                    static_cast<double>(jt.lower_rad), static_cast<double>(jt.upper_rad),
                    static_cast<double>(jt.velocity_radps), static_cast<double>(jt.effort_nm));
      out += buf;
      if (jt.drive_flags != 0 || jt.drive_counts_per_rev != 0) {
        std::snprintf(buf, sizeof buf, "           drive: vendor 0x%08X, product 0x%08X%s%s%s", jt.drive_vendor_id,
                      jt.drive_product_code, (jt.drive_flags & drive_flag::kCheckIdentity) ? " (checked)" : "",
                      (jt.drive_flags & drive_flag::kE2e) ? ", E2E" : "", (jt.drive_flags & drive_flag::kSiUnits) ? ", SI units" : "");
        out += buf;
        if (jt.drive_counts_per_rev != 0) {
          std::snprintf(buf, sizeof buf, ", %u counts/rev, gear %u:%u", jt.drive_counts_per_rev,
                        static_cast<unsigned>(jt.drive_gear_num), static_cast<unsigned>(jt.drive_gear_den));
          out += buf;
        }
        out += "\n";
      }
    }
  }
  if (r.params_read) {
    const image::Params& p = r.params;
    const auto diag = [](const std::array<float, 9>& m) { return vec3(std::array<float, 3>{m[0], m[4], m[8]}); };
    out += "params: K diag " + diag(p.stiffness_n_per_m) + " N/m, B diag " + diag(p.damping_ns_per_m) + " N s/m\n";
    out += "        cov floor " + fmt("%g", static_cast<double>(p.cov_floor_m2)) + " m², force cap " +
           fmt("%g", static_cast<double>(p.force_cap_n)) + " N, torque step " +
           fmt("%g", static_cast<double>(p.torque_step_cap_nm)) + " Nm/tick\n";
    out += "        phase regularisation " + fmt("%g", static_cast<double>(p.phase_regularisation_ns)) +
           " N s, max phase rate " + fmt("%g", static_cast<double>(p.max_phase_rate_per_s)) + " 1/s, tick " +
           std::to_string(p.tick_rate_hz) + " Hz, default mode " + mode_name(p.default_mode) + "\n";
    if (p.loss_window_cycles != 0 || p.loss_window_missing != 0) {
      out += "        intermittent loss: more than " + std::to_string(p.loss_window_missing) + " missing in " +
             std::to_string(p.loss_window_cycles) + " cycles latches\n";
    }
  }
  out += "guides:\n";
  for (const InspectedGuide& g : r.guides) {
    std::snprintf(buf, sizeof buf, "  id %-5u %-24s %2d Gaussians", static_cast<unsigned>(g.id),
                  ("'" + g.name + "'").c_str(), g.gaussians);
    out += buf;
    if (g.has_rail) out += "  rail " + vec3(g.rail_start_m) + " -> " + vec3(g.rail_end_m) + " m";
    out += "\n";
  }
  return out;
}

std::string report_json(const ImageReport& r, const std::string& source) {
  json j;
  j["source"] = source;
  j["size_bytes"] = r.size_bytes;
  j["valid"] = r.ok();
  const image::ImageError& e = r.verdict.error;
  j["verdict"] = {{"reason", image::name(e.reason)},
                  {"code", static_cast<int>(e.reason)},
                  {"text", image::to_string(e.reason)},
                  {"offset", e.offset},
                  {"guide", e.guide},
                  {"item", e.item},
                  {"board", r.board_refused ? default_board_text(r.chain_head.dof) : ""}};
  j["firmware_limits"] = {{"max_guides", DefaultLimits::kMaxGuides},
                          {"max_gaussians", DefaultLimits::kMaxGaussians},
                          {"max_dof", DefaultLimits::kMaxDof}};
  if (r.header_read) {
    const image::Header& h = r.header;
    j["header"] = {{"magic", h.magic},
                   {"format_version", h.format_version},
                   {"header_size", h.header_size},
                   {"total_size", h.total_size},
                   {"flags", h.flags},
                   {"scalar_format", h.scalar_format},
                   {"guide_count", h.guide_count},
                   {"max_gaussians", h.max_gaussians},
                   {"dof", h.dof},
                   {"sequence", h.sequence},
                   {"created_unix_s", h.created_unix_s},
                   {"created_utc", utc(h.created_unix_s)}};
    json sections = json::array();
    for (std::size_t i = 0; i < image::kSectionCount; ++i) {
      sections.push_back({{"name", kSectionNames[i]}, {"offset", h.sections[i].offset}, {"size", h.sections[i].size}});
    }
    j["sections"] = sections;
    if (const auto form = fixed_form_extent(h)) j["fixed_form"] = {{"offset", form->first}, {"size", form->second}};
    j["sha256"] = hex(r.stored_sha256);
    j["security_version"] = h.format_version == image::kSignedFormatVersion ? h.security_version : 0u;
  }
  j["signature"] = {{"signed", r.signed_image}, {"verdict", signature_verdict(r)}};
  if (r.signed_image) j["signature"]["key_id"] = key_id_hex(r.signature.key_id);
  if (r.keys_given) {
    json ids = json::array();
    for (std::size_t i = 0; i < r.keys.key_count; ++i) ids.push_back(key_id_hex(keys::key_id(r.keys.keys[i])));
    j["board_keys"] = {{"state", keys::to_string(r.keys.state)}, {"key_ids", ids}};
  }
  if (r.min_security_version != 0) j["board_security_counter"] = r.min_security_version;
  if (r.chain_read) {
    json joints = json::array();
    for (const auto& jt : r.joints) {
      joints.push_back({{"origin_rotation", matrix_json(jt.origin_rotation)},
                        {"origin_position_m", jt.origin_position},
                        {"axis", jt.axis},
                        {"link_mass_kg", jt.link_mass_kg},
                        {"link_com_m", jt.link_com_m},
                        {"lower_rad", jt.lower_rad},
                        {"upper_rad", jt.upper_rad},
                        {"velocity_radps", jt.velocity_radps},
                        {"effort_nm", jt.effort_nm},
                        {"drive", {{"vendor_id", jt.drive_vendor_id},
                                   {"product_code", jt.drive_product_code},
                                   {"flags", jt.drive_flags},
                                   {"counts_per_rev", jt.drive_counts_per_rev},
                                   {"gear_num", jt.drive_gear_num},
                                   {"gear_den", jt.drive_gear_den}}}});
    }
    j["chain"] = {{"dof", r.chain_head.dof},
                  {"tool_point_m", r.chain_head.tool_point_m},
                  {"tool_rotation", matrix_json(r.chain_head.tool_rotation)},
                  {"gravity_mps2", r.chain_head.gravity_mps2},
                  {"joints", joints}};
  }
  if (r.params_read) {
    const image::Params& p = r.params;
    j["params"] = {{"stiffness_n_per_m", matrix_json(p.stiffness_n_per_m)},
                   {"damping_ns_per_m", matrix_json(p.damping_ns_per_m)},
                   {"cov_floor_m2", p.cov_floor_m2},
                   {"force_cap_n", p.force_cap_n},
                   {"torque_step_cap_nm", p.torque_step_cap_nm},
                   {"phase_regularisation_ns", p.phase_regularisation_ns},
                   {"max_phase_rate_per_s", p.max_phase_rate_per_s},
                   {"tick_rate_hz", p.tick_rate_hz},
                   {"default_mode", mode_name(p.default_mode)}};
    if (p.loss_window_cycles != 0 || p.loss_window_missing != 0) {
      j["params"]["loss_window_cycles"] = p.loss_window_cycles;
      j["params"]["loss_window_missing"] = p.loss_window_missing;
    }
  }
  json guides = json::array();
  for (const InspectedGuide& g : r.guides) {
    json jg = {{"id", g.id}, {"name", g.name}, {"gaussians", g.gaussians}, {"offset", g.offset}};
    if (g.has_rail) {
      jg["rail_start_m"] = g.rail_start_m;
      jg["rail_end_m"] = g.rail_end_m;
    }
    guides.push_back(jg);
  }
  j["guides"] = guides;
  return j.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
}

}  // namespace pvg::host
