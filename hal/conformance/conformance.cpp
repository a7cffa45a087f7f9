// Compile-only conformance checks of the HAL concepts: a minimal type that offers
// each interface passes, and types that get a signature wrong (blocking-capable
// without noexcept, wrong return type, missing member) are rejected. Built on every
// preset, so a change to an interface that breaks its contract fails the build.
#include "pvg/hal/can.hpp"
#include "pvg/hal/clock.hpp"
#include "pvg/hal/log.hpp"
#include "pvg/hal/watchdog.hpp"

namespace pvg::hal::conformance {
namespace {

struct GoodCan {
  SendResult send(const CanFrame&) noexcept { return SendResult::ok; }
  bool receive(CanFrame&) noexcept { return false; }
  ErrorState error_state() noexcept { return ErrorState::error_active; }
};
struct CanSendMayThrow {
  SendResult send(const CanFrame&) { return SendResult::ok; }
  bool receive(CanFrame&) noexcept { return false; }
  ErrorState error_state() noexcept { return ErrorState::error_active; }
};
struct CanSendReturnsBool {
  bool send(const CanFrame&) noexcept { return true; }
  bool receive(CanFrame&) noexcept { return false; }
  ErrorState error_state() noexcept { return ErrorState::error_active; }
};
struct CanWithoutErrorState {
  SendResult send(const CanFrame&) noexcept { return SendResult::ok; }
  bool receive(CanFrame&) noexcept { return false; }
};
static_assert(CanPort<GoodCan>);
static_assert(!CanPort<CanSendMayThrow>);
static_assert(!CanPort<CanSendReturnsBool>);
static_assert(!CanPort<CanWithoutErrorState>);

struct GoodClock {
  Micros now_us() noexcept { return 0; }
};
struct ClockInMillis32 {
  std::uint32_t now_us() noexcept { return 0; }
};
static_assert(Clock<GoodClock>);
static_assert(!Clock<ClockInMillis32>);

struct GoodWatchdog {
  void start(std::uint32_t) noexcept {}
  void kick() noexcept {}
};
struct WatchdogWithoutStart {
  void kick() noexcept {}
};
static_assert(Watchdog<GoodWatchdog>);
static_assert(!Watchdog<WatchdogWithoutStart>);

struct GoodLog {
  void write(LogLevel, std::string_view) noexcept {}
};
struct LogMayThrow {
  void write(LogLevel, std::string_view) {}
};
static_assert(LogSink<GoodLog>);
static_assert(!LogSink<LogMayThrow>);

// Frame validity rules.
constexpr CanFrame frame(std::uint32_t id, bool ext, bool fd, bool brs, std::uint8_t len) {
  CanFrame f;
  f.id = id;
  f.extended = ext;
  f.fd = fd;
  f.bit_rate_switch = brs;
  f.length = len;
  return f;
}
static_assert(is_valid(frame(0x7FF, false, false, false, 8)));
static_assert(!is_valid(frame(0x800, false, false, false, 8)));
static_assert(is_valid(frame(0x1FFFFFFF, true, false, false, 0)));
static_assert(!is_valid(frame(0x123, false, false, false, 9)));
static_assert(!is_valid(frame(0x123, false, false, true, 8)));
static_assert(is_valid(frame(0x123, false, true, true, 12)));
static_assert(!is_valid(frame(0x123, false, true, true, 13)));
static_assert(fd_length_for(9) == 12 && fd_length_for(30) == 32 && fd_length_for(64) == 64);

}  // namespace
}  // namespace pvg::hal::conformance
