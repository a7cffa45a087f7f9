// The CAN controller a board gives the app: classic and FD frames, a non-blocking
// send that says what happened, receive by polling, and the controller's error state.
// Std only; no heap. A port implements the abstract class Can (docs/architecture.md,
// "Hardware interfaces": every HAL interface is a virtual class like this one).
#pragma once

#include <array>
#include <cstdint>

namespace pvg::hal {

// Payload sizes a CAN FD frame can have (DLC 0..15); classic frames use 0..8.
inline constexpr std::array<std::uint8_t, 16> kFdLengths = {0, 1, 2,  3,  4,  5,  6,  7,
                                                            8, 12, 16, 20, 24, 32, 48, 64};
inline constexpr std::uint8_t kMaxClassicLength = 8;
inline constexpr std::uint8_t kMaxFdLength = 64;
inline constexpr std::uint32_t kMaxStandardId = 0x7FF;
inline constexpr std::uint32_t kMaxExtendedId = 0x1FFFFFFF;

struct CanFrame {
  std::uint32_t id = 0;       // 11-bit (standard) or 29-bit (extended) identifier
  bool extended = false;      // 29-bit identifier
  bool fd = false;            // CAN FD format (FDF bit)
  bool bit_rate_switch = false;  // FD only: data phase at the data bit rate (BRS)
  std::uint8_t length = 0;    // payload bytes: 0..8 classic; an entry of kFdLengths for FD
  std::array<std::uint8_t, kMaxFdLength> data{};
};

// True when the length is one a frame of its format can carry, the id fits its format
// and BRS is only set on FD frames.
constexpr bool is_valid(const CanFrame& f) noexcept {
  if (f.id > (f.extended ? kMaxExtendedId : kMaxStandardId)) return false;
  if (!f.fd) return f.length <= kMaxClassicLength && !f.bit_rate_switch;
  for (std::uint8_t l : kFdLengths) {
    if (l == f.length) return true;
  }
  return false;
}

// The smallest FD length that holds `bytes` payload bytes (bytes ≤ 64).
constexpr std::uint8_t fd_length_for(std::uint8_t bytes) noexcept {
  for (std::uint8_t l : kFdLengths) {
    if (l >= bytes) return l;
  }
  return kMaxFdLength;
}

enum class SendResult : std::uint8_t {
  ok = 0,          // queued for transmission
  queue_full,      // no transmit buffer free now; try again later (nothing was queued)
  bus_off,         // the controller is bus-off and sends nothing
  invalid_frame,   // id, length or flags not a valid frame (see is_valid)
  fd_not_enabled,  // an FD frame on a port opened for classic CAN only
  io_error,        // the backend failed (e.g. the OS refused the write)
};

// ISO 11898-1 fault confinement: error-passive at an error counter ≥ 128, bus-off when
// the transmit error counter exceeds 255 (recovery: 128 × 11 recessive bits).
enum class ErrorState : std::uint8_t { error_active = 0, error_passive, bus_off };

// The controller's fault-confinement counters and what the port lost, as far as the
// backend can tell (ISO 11898-1: TEC, REC). A backend that cannot read them leaves
// `known` false and the counters 0; `rx_lost` counts from the port's start and wraps.
struct CanErrorCounters {
  bool known = false;                // the backend reads TEC and REC
  std::uint8_t transmit_errors = 0;  // TEC, 0..255 (bus-off past 255 reads as 255)
  std::uint8_t receive_errors = 0;   // REC, 0..127; 128 when error-passive by receive errors
  std::uint32_t rx_lost = 0;         // received frames dropped: controller FIFO or port queue full
};

constexpr const char* to_string(SendResult r) noexcept {
  switch (r) {
    case SendResult::ok: return "ok";
    case SendResult::queue_full: return "transmit queue full";
    case SendResult::bus_off: return "controller is bus-off";
    case SendResult::invalid_frame: return "invalid frame";
    case SendResult::fd_not_enabled: return "CAN FD frame on a classic-only port";
    case SendResult::io_error: return "backend I/O error";
  }
  return "?";
}

constexpr const char* to_string(ErrorState s) noexcept {
  switch (s) {
    case ErrorState::error_active: return "error-active";
    case ErrorState::error_passive: return "error-passive";
    case ErrorState::bus_off: return "bus-off";
  }
  return "?";
}

// What a CAN port must offer. None of these may block.
//   send(frame)     queue one frame, or say why not
//   receive(frame)  take the oldest received frame: true, or false when none is waiting
//   error_state()   the controller's fault-confinement state now
//   error_counters() its TEC and REC and the frames the port lost (default: unknown)
// The app holds the board's one port by reference; it is never deleted through this
// interface, hence the protected destructor.
class Can {
 public:
  virtual SendResult send(const CanFrame& frame) noexcept = 0;
  virtual bool receive(CanFrame& frame) noexcept = 0;
  virtual ErrorState error_state() noexcept = 0;
  virtual CanErrorCounters error_counters() noexcept { return {}; }

 protected:
  Can() = default;
  Can(const Can&) = default;
  Can& operator=(const Can&) = default;
  ~Can() = default;
};

}  // namespace pvg::hal
