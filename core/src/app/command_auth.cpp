#include "pvg/app/command_auth.hpp"

#include "pvg/can/ids.hpp"

namespace pvg::app {
namespace {

using can::SecOcVerdict;

constexpr std::array<std::uint8_t, 2> data_id(std::uint32_t can_id) noexcept {
  return {static_cast<std::uint8_t>(can_id & 0xFFu), static_cast<std::uint8_t>((can_id >> 8) & 0xFFu)};
}

constexpr std::array<std::uint8_t, 4> le32(std::uint32_t v) noexcept {
  return {static_cast<std::uint8_t>(v), static_cast<std::uint8_t>(v >> 8), static_cast<std::uint8_t>(v >> 16),
          static_cast<std::uint8_t>(v >> 24)};
}

}  // namespace

can::SecOcMac secoc_mac(crypto::HmacSha256& keyed, std::uint32_t can_id, std::span<const std::uint8_t> authentic,
                        std::uint32_t freshness) noexcept {
  keyed.update(data_id(can_id));
  keyed.update(authentic);
  keyed.update(le32(freshness));
  const crypto::HmacSha256Tag tag = keyed.finish();
  can::SecOcMac mac{};
  for (std::size_t i = 0; i < mac.size(); ++i) mac[i] = tag[i];
  return mac;
}

can::SecOcMac secoc_mac(const keys::MacKey& key, std::uint32_t can_id, std::span<const std::uint8_t> authentic,
                        std::uint32_t freshness) noexcept {
  crypto::HmacSha256 keyed(key);
  return secoc_mac(keyed, can_id, authentic, freshness);
}

EpochStatus next_boot_epoch(security::MonotonicCounter& boots, std::uint16_t& epoch) noexcept {
  if (boots.mount() != security::CounterStatus::ok) return EpochStatus::counter_error;
  if (boots.value() >= 0xFFFFu) return EpochStatus::exhausted;
  const std::uint32_t next = boots.value() + 1;
  if (boots.raise_to(next) != security::CounterStatus::ok || boots.value() != next) return EpochStatus::counter_error;
  epoch = static_cast<std::uint16_t>(next);
  return EpochStatus::ok;
}

CommandAuth::CommandAuth(const keys::MacKey& key, std::uint16_t boot_epoch) noexcept : keyed_(key) {
  for (FreshnessCounter& c : links_) c.start(boot_epoch);
}

bool CommandAuth::mac_ok(std::uint32_t can_id, std::span<const std::uint8_t> authentic, std::uint32_t freshness,
                         const can::SecOcMac& mac) noexcept {
  const can::SecOcMac expected = secoc_mac(keyed_, can_id, authentic, freshness);
  return crypto::tags_equal(expected, mac);
}

SecOcVerdict CommandAuth::count(SecOcVerdict v) noexcept {
  if (counters_ == nullptr) return v;
  switch (v) {
    case SecOcVerdict::ok: break;
    case SecOcVerdict::unauthenticated: counters_->count(Counter::command_unauthenticated); break;
    case SecOcVerdict::replayed: counters_->count(Counter::command_replayed); break;
    case SecOcVerdict::stale: counters_->count(Counter::command_stale); break;
    case SecOcVerdict::bad_mac: counters_->count(Counter::command_bad_mac); break;
  }
  return v;
}

// The low byte stands for the next value above the last with it; a MAC that fits the
// value 256 below instead (at or under the last) is a copy or an older frame.
SecOcVerdict CommandAuth::check_host_command(std::uint8_t freshness_low, const can::SecuredHostCommandBody& body) noexcept {
  FreshnessCounter& link = counter(can::SecuredLink::host_command);
  const std::array<std::uint8_t, 2> authentic{static_cast<std::uint8_t>(body.kind), body.argument};
  const std::uint32_t next = link.reconstruct(freshness_low);
  if (mac_ok(can::id::kHostCommand, authentic, next, body.mac)) {
    if (!link.fresh(next)) return count(SecOcVerdict::stale);  // past this boot's epoch
    link.accept(next);
    return SecOcVerdict::ok;
  }
  const std::uint32_t before = next - 0x100;  // ≤ last (reconstruct's rule)
  if (next >= 0x100 && mac_ok(can::id::kHostCommand, authentic, before, body.mac)) {
    return count(before == link.last() ? SecOcVerdict::replayed : SecOcVerdict::stale);
  }
  return count(SecOcVerdict::bad_mac);
}

SecOcVerdict CommandAuth::check_update_request(std::span<const std::uint8_t> message,
                                               std::span<const std::uint8_t>& request) noexcept {
  if (message.size() <= can::kSecuredTrailerBytes) return count(SecOcVerdict::bad_mac);  // no room for a request
  const std::span<const std::uint8_t> authentic = message.first(message.size() - can::kSecuredTrailerBytes);
  can::SecuredTrailer trailer;
  (void)wire::decode(message.subspan(authentic.size()), trailer);  // sizes match: cannot fail
  if (!mac_ok(can::id::kIsoTpHostToApp, authentic, trailer.freshness, trailer.mac)) return count(SecOcVerdict::bad_mac);
  FreshnessCounter& link = counter(can::SecuredLink::update);
  if (!link.fresh(trailer.freshness)) {
    return count(trailer.freshness == link.last() ? SecOcVerdict::replayed : SecOcVerdict::stale);
  }
  link.accept(trailer.freshness);
  request = authentic;
  return SecOcVerdict::ok;
}

}  // namespace pvg::app
