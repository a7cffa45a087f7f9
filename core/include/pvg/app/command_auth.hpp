// Authenticated host commands (issue 19 item 4, in the manner of AUTOSAR SecOC): the
// app's check of the MAC and the freshness value that a command changing what the arm
// does carries once the board's key area holds a MAC key. The wire forms:
// can/secured_messages.hpp; the rules and their reasons: docs/security.md.
//
// Freshness (one counter per secured link, as SecOC keeps one per secured PDU): a 32-bit
// value, [boot epoch: 16 bits][message counter: 16 bits]. The board gives the epoch at
// start — a count of its boots kept in flash — so the app accepts, on each link, only
// values of this boot's epoch strictly above the last one it accepted (at start: the
// epoch with counter 0). A frame recorded before a reboot is of an older epoch: stale.
// The host learns the last accepted value with host command 5 (read_freshness) and
// sends the next one; a host command carries its low 8 bits (the receiver rebuilds the
// full value as the next one above the last with those bits), an update request the
// full value.
//
// Cost: one HMAC-SHA-256 of 8 bytes (4 SHA-256 compressions) per host command; a
// refused one at most two. An update request: one HMAC of its bytes (≤ 965 authentic
// bytes: 19 compressions). No heap, no exceptions, no blocking.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "pvg/app/counters.hpp"
#include "pvg/can/secured_messages.hpp"
#include "pvg/crypto/hmac_sha256.hpp"
#include "pvg/keys/key_area.hpp"
#include "pvg/security/monotonic_counter.hpp"

namespace pvg::app {

// HMAC-SHA-256 under `key` of data ID (can_id, 2 bytes LE) ‖ authentic ‖ freshness (4 bytes
// LE), truncated to its first 4 bytes. The host tools make their MACs with it too.
can::SecOcMac secoc_mac(crypto::HmacSha256& keyed, std::uint32_t can_id, std::span<const std::uint8_t> authentic,
                        std::uint32_t freshness) noexcept;
can::SecOcMac secoc_mac(const keys::MacKey& key, std::uint32_t can_id, std::span<const std::uint8_t> authentic,
                        std::uint32_t freshness) noexcept;

// The freshness of one secured link (see above).
class FreshnessCounter {
 public:
  static constexpr std::uint32_t kEpochShift = 16;

  void start(std::uint16_t epoch) noexcept {
    epoch_ = epoch;
    last_ = std::uint32_t{epoch} << kEpochShift;
  }
  std::uint32_t last() const noexcept { return last_; }
  std::uint16_t epoch() const noexcept { return epoch_; }
  // The full value a truncated low byte stands for: the next one above last() with it.
  std::uint32_t reconstruct(std::uint8_t low) const noexcept {
    std::uint32_t v = (last_ & ~std::uint32_t{0xFF}) | low;
    if (v <= last_) v += 0x100;
    return v;
  }
  // Strictly above the last accepted, and of this boot's epoch.
  bool fresh(std::uint32_t v) const noexcept { return open_ && v > last_ && (v >> kEpochShift) == epoch_; }
  void close() noexcept { open_ = false; }
  void accept(std::uint32_t v) noexcept { last_ = v; }

 private:
  std::uint16_t epoch_ = 0;
  std::uint32_t last_ = 0;
  bool open_ = true;
};

// The boot epoch from the board's boot counter (a security::MonotonicCounter on two flash
// sectors of its own, power-cut safe, never lower): mounted and raised by one at every
// boot, so no two boots share an epoch, and the new value is the epoch. A board calls it
// once at start, before the first poll (the raise is one program, plus an erase every
// slots_per_sector() boots). When it fails the board cannot prove its epoch new, and
// attaches CommandAuth with `refuse_all()` (fail closed: every command that needs a MAC is
// refused as stale) rather than none.
enum class EpochStatus : std::uint8_t {
  ok = 0,
  counter_error,  // the boot counter did not mount or raise (flash error, bad layout)
  exhausted,      // 65 535 boots used: the 16-bit epoch would wrap (a new MAC key is needed)
};

constexpr const char* to_string(EpochStatus s) noexcept {
  switch (s) {
    case EpochStatus::ok: return "ok";
    case EpochStatus::counter_error: return "the boot counter could not be read or raised";
    case EpochStatus::exhausted: return "the boot counter reached 65 535: authenticated commands need a new MAC key";
  }
  return "unknown epoch status";
}

EpochStatus next_boot_epoch(security::MonotonicCounter& boots, std::uint16_t& epoch) noexcept;

class CommandAuth {
 public:
  // `key`: the key area's MAC key; `boot_epoch`: the board's boot count (see above).
  CommandAuth(const keys::MacKey& key, std::uint16_t boot_epoch) noexcept;
  // Refusals are counted there (Counter::command_*); the app attaching it gives its own.
  void count_into(Counters& counters) noexcept { counters_ = &counters; }
  CommandAuth(const CommandAuth&) = delete;
  CommandAuth& operator=(const CommandAuth&) = delete;

  // An authenticated host command (the caller checked the E2E CRC and the frame format):
  // ok (and its freshness is the link's last from now on) or why it is refused (counted).
  can::SecOcVerdict check_host_command(std::uint8_t freshness_low, const can::SecuredHostCommandBody& body) noexcept;
  // An update request: its kind byte has kSecuredKind and the trailer ends it. On ok,
  // `request` is the request without the trailer.
  can::SecOcVerdict check_update_request(std::span<const std::uint8_t> message,
                                         std::span<const std::uint8_t>& request) noexcept;
  // Counts the plain form of a command that needs a MAC, and says so.
  can::SecOcVerdict refuse_unauthenticated() noexcept { return count(can::SecOcVerdict::unauthenticated); }

  std::uint32_t last_accepted(can::SecuredLink link) const noexcept { return counter(link).last(); }
  // Fail closed (no epoch that is provably new, see next_boot_epoch): from now on no
  // freshness value is fresh.
  void refuse_all() noexcept {
    for (FreshnessCounter& c : links_) c.close();
  }

 private:
  can::SecOcVerdict count(can::SecOcVerdict v) noexcept;
  const FreshnessCounter& counter(can::SecuredLink link) const noexcept {
    return links_[static_cast<std::size_t>(link)];
  }
  FreshnessCounter& counter(can::SecuredLink link) noexcept { return links_[static_cast<std::size_t>(link)]; }
  bool mac_ok(std::uint32_t can_id, std::span<const std::uint8_t> authentic, std::uint32_t freshness,
              const can::SecOcMac& mac) noexcept;

  crypto::HmacSha256 keyed_;
  Counters* counters_ = nullptr;
  std::array<FreshnessCounter, can::kSecuredLinkCount> links_{};
};

}  // namespace pvg::app
