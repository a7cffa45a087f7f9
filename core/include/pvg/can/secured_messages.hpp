// The authenticated forms of the host's commands (issue 19, AUTOSAR SecOC style), used
// when the board's key area holds a MAC key: the one definition of their bytes, for the
// app (pvg/app/command_auth.hpp) and the host tools. docs/can-protocol.md,
// "Authenticated commands", and docs/security.md give the rules.
//
//   host command 0x680, 8 bytes on both profiles:
//     [CRC][FV low 8 bits][kind][argument][MAC: 4 bytes]
//     the E2E sequence byte is the freshness value's low 8 bits (SecOC's truncated FV);
//     the receiver reconstructs the full 32-bit value from the last one it accepted
//   update request on ISO-TP 0x6A0: the request's bytes, its kind byte | 0x80, then the
//     trailer [FV: 4 bytes LE][MAC: 4 bytes]   (the full freshness value: the transport has room)
//   freshness 0x699 app → host, on request (host command 5, read_freshness):
//     [CRC][counter][link][last accepted FV: 4 bytes LE]
//
// The MAC is HMAC-SHA-256 under the board's MAC key, truncated to its first 4 bytes, of
//   data ID (the CAN identifier, 2 bytes LE) ‖ authentic bytes ‖ FV (4 bytes LE)
// where the authentic bytes are [kind][argument] of a host command, or the whole
// request of an update message (its trailer excluded).
#pragma once

#include <array>
#include <cstdint>

#include "pvg/can/host_link.hpp"
#include "pvg/can/ids.hpp"
#include "pvg/can/payloads.hpp"
#include "pvg/can/update_messages.hpp"
#include "pvg/wire/wire_io.hpp"

namespace pvg::can {

inline constexpr std::size_t kSecOcMacBytes = 4;  // HMAC-SHA-256 truncated to 32 bits
using SecOcMac = std::array<std::uint8_t, kSecOcMacBytes>;

// Which secured link a freshness value belongs to: each keeps its own counter, as SecOC
// keeps one per secured PDU.
enum class SecuredLink : std::uint8_t { host_command = 0, update = 1 };
inline constexpr int kSecuredLinkCount = 2;

// What the receiver made of a command that must be authenticated (docs/security.md,
// "Authenticated commands"). Each refusal has its own app counter.
enum class SecOcVerdict : std::uint8_t {
  ok = 0,               // authentic and fresh: accepted, its freshness value is the new last
  unauthenticated = 1,  // the plain form of a command that needs a MAC
  replayed = 2,         // a correct MAC for the last accepted freshness value: a copy
  stale = 3,            // a correct MAC for an older value, or one outside this boot's epoch
  bad_mac = 4,          // the MAC is not the key's for any value the receiver tries
};

constexpr const char* to_string(SecOcVerdict v) noexcept {
  switch (v) {
    case SecOcVerdict::ok: return "ok";
    case SecOcVerdict::unauthenticated: return "unauthenticated (no MAC)";
    case SecOcVerdict::replayed: return "replayed (the last accepted freshness value again)";
    case SecOcVerdict::stale: return "stale (freshness value not above the last accepted, or of another boot)";
    case SecOcVerdict::bad_mac: return "wrong MAC (not the board's key)";
  }
  return "unknown verdict";
}

// An update request's kind byte with this bit set carries the trailer (kind | kSecuredKind).
inline constexpr std::uint8_t kSecuredKind = 0x80;

// The E2E header of an authenticated host command: its counter byte is the freshness
// value's low 8 bits (the same two bytes as E2eSequenceHeader, named for what they hold).
struct E2eFreshnessHeader {
  using IsWireRecord = void;
  std::uint8_t crc = 0;
  std::uint8_t freshness_low = 0;
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.crc, {"CRC"});
    io(r.freshness_low, {"FreshnessLow"});
  }
};
static_assert(wire::size_of<E2eFreshnessHeader>() == kE2eHeaderBytes);

// The body of an authenticated host command, after E2eSequenceHeader (whose sequence is
// the low byte of the freshness value).
struct SecuredHostCommandBody {
  using IsWireRecord = void;
  HostCommandKind kind = HostCommandKind::set_mode;
  std::uint8_t argument = 0;
  SecOcMac mac{};
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.kind, {"Command"});
    io(r.argument, {"Argument"});
    io(r.mac, {"Mac"});
  }
};

// What ends an authenticated update request.
struct SecuredTrailer {
  using IsWireRecord = void;
  std::uint32_t freshness = 0;
  SecOcMac mac{};
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.freshness, {"Freshness"});
    io(r.mac, {"Mac"});
  }
};

// The app's answer to read_freshness: the last value it accepted on `link`.
struct HostFreshness {
  using IsWireRecord = void;
  SecuredLink link = SecuredLink::host_command;
  std::uint32_t last_accepted = 0;
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.link, {"Link"});
    io(r.last_accepted, {"LastAccepted"});
  }
};

inline constexpr std::uint8_t kSecuredHostCommandBytes = kPvgPayloadBytes<SecuredHostCommandBody>;
inline constexpr std::size_t kSecuredTrailerBytes = wire::size_of<SecuredTrailer>();
inline constexpr std::uint8_t kHostFreshnessBytes = kPvgPayloadBytes<HostFreshness>;
static_assert(kSecuredHostCommandBytes == 8, "an authenticated command fits one classic frame");
static_assert(kSecuredTrailerBytes == 8 && kHostFreshnessBytes == 7);
// Image bytes per authenticated data request: the largest multiple of the alignment whose
// request and trailer still fit the app's receiver (kUpdateMaxRequestBytes), which stays
// as it was without a key.
inline constexpr std::size_t kUpdateMaxSecuredDataBytes =
    (kUpdateMaxRequestBytes - kUpdateDataHeaderBytes - kSecuredTrailerBytes) / kUpdateDataAlignBytes * kUpdateDataAlignBytes;
static_assert(kUpdateMaxSecuredDataBytes == 960);

// The commands that change what the arm does: with a MAC key, only their authenticated
// form is acted on. Reads (read_counter, read_freshness, the update status) stay plain.
constexpr bool needs_mac(HostCommandKind k) noexcept {
  return k == HostCommandKind::set_mode || k == HostCommandKind::enable || k == HostCommandKind::disable;
}
constexpr bool needs_mac(UpdateKind k) noexcept {
  return k == UpdateKind::begin || k == UpdateKind::data || k == UpdateKind::commit || k == UpdateKind::abort;
}

inline hal::CanFrame encode_secured_host_command(BusProfile p, std::uint8_t freshness_low,
                                                 const SecuredHostCommandBody& body) noexcept {
  return encode_pvg(p, id::kHostCommand, freshness_low, body);
}

// A host-command frame of the authenticated length: its low freshness byte and body.
inline HostDecode decode_secured_host_command(const hal::CanFrame& f, BusProfile p, std::uint8_t& freshness_low,
                                              SecuredHostCommandBody& body) noexcept {
  const HostDecode d = check_host_frame(f, p, id::kHostCommand, kSecuredHostCommandBytes);
  if (d != HostDecode::ok) return d;
  freshness_low = e2e_counter(f);
  body = get_record<SecuredHostCommandBody>(f, kE2eHeaderBytes);
  return d;
}

inline hal::CanFrame encode_host_freshness(BusProfile p, std::uint8_t counter, const HostFreshness& v) noexcept {
  return encode_pvg(p, id::kHostFreshness, counter, v);
}

inline HostDecode decode_host_freshness(const hal::CanFrame& f, BusProfile p, HostFreshness& v) noexcept {
  return decode_host_body(f, p, id::kHostFreshness, v);
}

}  // namespace pvg::can
