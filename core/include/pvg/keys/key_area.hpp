// The board's key area: the Ed25519 public keys it trusts to sign images (up to 4) and
// the 32-byte key of the host-command MAC (issue 19 item 4), in one 256-byte record of
// its own flash area, written once (provisioning) and never again.
//
//   offset size field
//        0    4 magic "PVGY" (0x59475650 LE)
//        4    2 layout_version (1)
//        6    1 key_count, 0..4: keys[0, key_count) are trusted, the rest zero
//        7    1 flags: bit 0 the MAC key is present (else mac_key is zero)
//        8  128 keys: 4 × 32-byte Ed25519 public keys (RFC 8032 encoding)
//      136   32 mac_key
//      168   56 reserved, zero
//      224   32 SHA-256 of bytes [0, 224)
//
// Written once: provision() programs the record only into an erased area, reads it back,
// and refuses any area that already holds something (another record, or a torn one),
// so a provisioned board can never be given other keys by software. Provisioning the
// same record again changes nothing and is ok (a repeated factory step).
//
// What the area means to the image validator (image/trust.hpp):
//   blank (all erased)        no key: images need no signature (signed ones are only
//                             checked to be self-consistent), as before keys existed;
//   provisioned, key_count>0  every image must carry a valid signature by one of them;
//   provisioned, no key       (a MAC key only) images need no signature;
//   corrupt (anything else)   fail closed: every image is refused (none can be trusted).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "pvg/hal/flash.hpp"
#include "pvg/wire/wire_io.hpp"

namespace pvg::keys {

inline constexpr std::size_t kMaxTrustedKeys = 4;
inline constexpr std::size_t kPublicKeyBytes = 32;
inline constexpr std::size_t kMacKeyBytes = 32;
inline constexpr std::size_t kKeyIdBytes = 8;
using PublicKey = std::array<std::uint8_t, kPublicKeyBytes>;
using MacKey = std::array<std::uint8_t, kMacKeyBytes>;
using KeyId = std::array<std::uint8_t, kKeyIdBytes>;

// A key's id: the first 8 bytes of SHA-256 of its 32-byte encoding.
KeyId key_id(const PublicKey& key) noexcept;

inline constexpr std::uint32_t kKeyAreaMagic = 0x59475650u;  // the bytes "PVGY"
inline constexpr std::uint16_t kKeyAreaLayoutVersion = 1;
inline constexpr std::uint8_t kKeyAreaFlagMacKey = 1u << 0;

struct KeyAreaRecord {
  using IsWireRecord = void;
  std::uint32_t magic = kKeyAreaMagic;
  std::uint16_t layout_version = kKeyAreaLayoutVersion;
  std::uint8_t key_count = 0;
  std::uint8_t flags = 0;
  std::array<PublicKey, kMaxTrustedKeys> keys{};
  MacKey mac_key{};
  std::array<std::uint8_t, 56> reserved{};
  std::array<std::uint8_t, 32> sha256{};
  template <typename Io, typename Self>
  static constexpr void fields(Io& io, Self& r) {
    io(r.magic);
    io(r.layout_version);
    io(r.key_count);
    io(r.flags);
    io(r.keys);
    io(r.mac_key);
    io(r.reserved);
    io(r.sha256);
  }
};

inline constexpr std::size_t kKeyAreaBytes = wire::size_of<KeyAreaRecord>();
inline constexpr std::size_t kKeyAreaHashedBytes = kKeyAreaBytes - 32;
static_assert(kKeyAreaBytes == 256 && wire::offset_of(&KeyAreaRecord::keys) == 8 &&
              wire::offset_of(&KeyAreaRecord::mac_key) == 136 && wire::offset_of(&KeyAreaRecord::reserved) == 168 &&
              wire::offset_of(&KeyAreaRecord::sha256) == 224);

enum class KeyAreaState : std::uint8_t {
  blank,        // erased: nothing provisioned
  provisioned,  // a whole, well-formed record
  corrupt,      // neither: a torn provisioning or damaged flash (fail closed)
};

constexpr const char* to_string(KeyAreaState s) noexcept {
  switch (s) {
    case KeyAreaState::blank: return "blank (nothing provisioned)";
    case KeyAreaState::provisioned: return "provisioned";
    case KeyAreaState::corrupt: return "corrupt (not erased and not a whole key area record)";
  }
  return "unknown key area state";
}

// What the board trusts, as read from its key area.
struct TrustedKeys {
  KeyAreaState state = KeyAreaState::blank;
  std::uint8_t key_count = 0;
  std::array<PublicKey, kMaxTrustedKeys> keys{};
  bool has_mac_key = false;
  MacKey mac_key{};

  // Images must be signed by a trusted key: some key is provisioned, or the area is corrupt.
  constexpr bool require_signature() const noexcept {
    return state == KeyAreaState::corrupt || (state == KeyAreaState::provisioned && key_count > 0);
  }
  // The trusted key equal to `key`, or null (a corrupt or blank area trusts none).
  const PublicKey* find(const PublicKey& key) const noexcept {
    if (state != KeyAreaState::provisioned) return nullptr;
    for (std::size_t i = 0; i < key_count && i < kMaxTrustedKeys; ++i) {
      if (keys[i] == key) return &keys[i];
    }
    return nullptr;
  }
};

enum class KeyAreaStatus : std::uint8_t {
  ok = 0,
  flash_error,          // the flash refused a read or a program
  bad_content,          // provision(): nothing to provision, more than 4 keys, or a key twice
  already_provisioned,  // provision(): the area holds another key area; written once
  corrupt,              // provision(): the area is neither erased nor a whole record
  verify_failed,        // provision(): the record did not read back as written
  bad_address,          // the area does not lie on whole program units inside the flash
};

constexpr const char* to_string(KeyAreaStatus s) noexcept {
  switch (s) {
    case KeyAreaStatus::ok: return "ok";
    case KeyAreaStatus::flash_error: return "flash operation failed";
    case KeyAreaStatus::bad_content: return "no key and no MAC key, more than 4 keys, or the same key twice";
    case KeyAreaStatus::already_provisioned: return "the key area is already provisioned with other keys (written once)";
    case KeyAreaStatus::corrupt: return "the key area holds a damaged record; it is never written again";
    case KeyAreaStatus::verify_failed: return "the key area did not read back as written";
    case KeyAreaStatus::bad_address: return "the key area is not on whole program units inside the flash";
  }
  return "unknown key area status";
}

// The record for `content` (its state is ignored), or bad_content.
KeyAreaStatus encode_key_area(const TrustedKeys& content, std::span<std::uint8_t, kKeyAreaBytes> out) noexcept;
// The meaning of 256 bytes read from the area (`erased`: the flash's erased value).
TrustedKeys decode_key_area(std::span<const std::uint8_t, kKeyAreaBytes> bytes, std::uint8_t erased = 0xFF) noexcept;

// Reads the area at `address` of `flash`. On flash_error `out` is corrupt (fail closed).
KeyAreaStatus read_key_area(hal::Flash& flash, std::uint32_t address, TrustedKeys& out) noexcept;
// Writes `content` once (see above).
KeyAreaStatus provision_key_area(hal::Flash& flash, std::uint32_t address, const TrustedKeys& content) noexcept;

}  // namespace pvg::keys
