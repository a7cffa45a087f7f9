// An independent watchdog: once started it resets the board unless kicked within its
// timeout. The app starts it when it begins cyclic operation and kicks it once per
// completed control cycle, so a stuck or starved app stops the board.
#pragma once

#include <concepts>
#include <cstdint>

namespace pvg::hal {

template <typename T>
concept Watchdog = requires(T& wd, std::uint32_t timeout_us) {
  { wd.start(timeout_us) } noexcept -> std::same_as<void>;  // arm with this timeout [µs]
  { wd.kick() } noexcept -> std::same_as<void>;             // restart the timeout
};

class WatchdogRef {
 public:
  template <Watchdog W>
    requires(!std::same_as<W, WatchdogRef>)  // copies use the copy constructor
  explicit WatchdogRef(W& wd) noexcept
      : self_(&wd),
        start_([](void* s, std::uint32_t t) noexcept { static_cast<W*>(s)->start(t); }),
        kick_([](void* s) noexcept { static_cast<W*>(s)->kick(); }) {}
  void start(std::uint32_t timeout_us) noexcept { start_(self_, timeout_us); }
  void kick() noexcept { kick_(self_); }

 private:
  void* self_;
  void (*start_)(void*, std::uint32_t) noexcept;
  void (*kick_)(void*) noexcept;
};

static_assert(Watchdog<WatchdogRef>, "WatchdogRef is itself a Watchdog");

}  // namespace pvg::hal
