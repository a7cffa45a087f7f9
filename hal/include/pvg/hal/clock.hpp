// A monotonic clock in microseconds since an arbitrary start. It never goes back;
// 64 bits do not wrap in the life of a board.
#pragma once

#include <concepts>
#include <cstdint>

namespace pvg::hal {

using Micros = std::uint64_t;  // [µs]

template <typename T>
concept Clock = requires(T& clock) {
  { clock.now_us() } noexcept -> std::same_as<Micros>;
};

class ClockRef {
 public:
  template <Clock C>
    requires(!std::same_as<C, ClockRef>)  // copies use the copy constructor
  explicit ClockRef(C& clock) noexcept
      : self_(&clock), now_([](void* s) noexcept { return static_cast<C*>(s)->now_us(); }) {}
  Micros now_us() noexcept { return now_(self_); }

 private:
  void* self_;
  Micros (*now_)(void*) noexcept;
};

static_assert(Clock<ClockRef>, "ClockRef is itself a Clock");

}  // namespace pvg::hal
