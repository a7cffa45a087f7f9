#include "pvg/keys/key_area.hpp"

#include <algorithm>

#include "pvg/crypto/sha256.hpp"

namespace pvg::keys {
namespace {

bool all_zero(std::span<const std::uint8_t> b) noexcept {
  return std::all_of(b.begin(), b.end(), [](std::uint8_t v) { return v == 0; });
}

crypto::Sha256Digest record_hash(std::span<const std::uint8_t, kKeyAreaBytes> bytes) noexcept {
  return crypto::sha256(bytes.first(kKeyAreaHashedBytes));
}

bool area_fits(const hal::Flash& flash, std::uint32_t address) noexcept {
  const hal::FlashGeometry g = flash.geometry();
  const std::uint32_t unit = g.program_unit_bytes;
  return unit != 0 && address % unit == 0 && kKeyAreaBytes % unit == 0 &&
         std::uint64_t{address} + kKeyAreaBytes <= std::uint64_t{g.size_bytes()};
}

}  // namespace

KeyId key_id(const PublicKey& key) noexcept {
  const crypto::Sha256Digest d = crypto::sha256(key);
  KeyId id{};
  std::copy_n(d.begin(), id.size(), id.begin());
  return id;
}

KeyAreaStatus encode_key_area(const TrustedKeys& content, std::span<std::uint8_t, kKeyAreaBytes> out) noexcept {
  if (content.key_count > kMaxTrustedKeys) return KeyAreaStatus::bad_content;
  KeyAreaRecord rec;
  rec.key_count = content.key_count;
  rec.flags = content.has_mac_key ? kKeyAreaFlagMacKey : 0;
  for (std::size_t i = 0; i < content.key_count; ++i) {
    for (std::size_t k = 0; k < i; ++k) {
      if (content.keys[k] == content.keys[i]) return KeyAreaStatus::bad_content;
    }
    rec.keys[i] = content.keys[i];
  }
  if (content.has_mac_key) rec.mac_key = content.mac_key;
  wire::encode(rec, std::span<std::uint8_t>(out));
  const crypto::Sha256Digest d = record_hash(out);
  std::copy(d.begin(), d.end(), out.begin() + kKeyAreaHashedBytes);
  return KeyAreaStatus::ok;
}

TrustedKeys decode_key_area(std::span<const std::uint8_t, kKeyAreaBytes> bytes, std::uint8_t erased) noexcept {
  TrustedKeys t;
  if (std::all_of(bytes.begin(), bytes.end(), [erased](std::uint8_t b) { return b == erased; })) return t;
  t.state = KeyAreaState::corrupt;
  KeyAreaRecord rec;
  wire::decode(std::span<const std::uint8_t>(bytes), rec);
  if (rec.magic != kKeyAreaMagic || rec.layout_version != kKeyAreaLayoutVersion || rec.key_count > kMaxTrustedKeys ||
      (rec.flags & ~kKeyAreaFlagMacKey) != 0 || !all_zero(rec.reserved) || rec.sha256 != record_hash(bytes)) {
    return t;
  }
  for (std::size_t i = rec.key_count; i < kMaxTrustedKeys; ++i) {
    if (!all_zero(rec.keys[i])) return t;
  }
  const bool mac = (rec.flags & kKeyAreaFlagMacKey) != 0;
  if (!mac && !all_zero(rec.mac_key)) return t;
  t.state = KeyAreaState::provisioned;
  t.key_count = rec.key_count;
  t.keys = rec.keys;
  t.has_mac_key = mac;
  t.mac_key = rec.mac_key;
  return t;
}

KeyAreaStatus read_key_area(hal::Flash& flash, std::uint32_t address, TrustedKeys& out) noexcept {
  out = {};
  out.state = KeyAreaState::corrupt;
  if (!area_fits(flash, address)) return KeyAreaStatus::bad_address;
  std::array<std::uint8_t, kKeyAreaBytes> bytes{};
  if (flash.read(address, bytes) != hal::FlashStatus::ok) return KeyAreaStatus::flash_error;
  out = decode_key_area(bytes, flash.geometry().erased_value);
  return KeyAreaStatus::ok;
}

KeyAreaStatus provision_key_area(hal::Flash& flash, std::uint32_t address, const TrustedKeys& content) noexcept {
  if (!area_fits(flash, address)) return KeyAreaStatus::bad_address;
  // An empty record would close the area for good and trust nothing: never written.
  if (content.key_count == 0 && !content.has_mac_key) return KeyAreaStatus::bad_content;
  std::array<std::uint8_t, kKeyAreaBytes> record{};
  if (const KeyAreaStatus s = encode_key_area(content, record); s != KeyAreaStatus::ok) return s;
  std::array<std::uint8_t, kKeyAreaBytes> now{};
  if (flash.read(address, now) != hal::FlashStatus::ok) return KeyAreaStatus::flash_error;
  if (now == record) return KeyAreaStatus::ok;  // the same keys again: nothing to write
  switch (decode_key_area(now, flash.geometry().erased_value).state) {
    case KeyAreaState::provisioned: return KeyAreaStatus::already_provisioned;
    case KeyAreaState::corrupt: return KeyAreaStatus::corrupt;
    case KeyAreaState::blank: break;
  }
  if (flash.program(address, record) != hal::FlashStatus::ok) return KeyAreaStatus::flash_error;
  if (flash.read(address, now) != hal::FlashStatus::ok) return KeyAreaStatus::flash_error;
  return now == record ? KeyAreaStatus::ok : KeyAreaStatus::verify_failed;
}

}  // namespace pvg::keys
