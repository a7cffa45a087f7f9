// A log sink for rare events (state changes, faults, boot results), never per tick.
// write() must not block: a board sink copies into a ring buffer and drops on overflow.
#pragma once

#include <concepts>
#include <cstdint>
#include <string_view>

namespace pvg::hal {

enum class LogLevel : std::uint8_t { debug = 0, info, warning, error };

constexpr const char* to_string(LogLevel l) noexcept {
  switch (l) {
    case LogLevel::debug: return "debug";
    case LogLevel::info: return "info";
    case LogLevel::warning: return "warning";
    case LogLevel::error: return "error";
  }
  return "?";
}

template <typename T>
concept LogSink = requires(T& sink, LogLevel level, std::string_view message) {
  { sink.write(level, message) } noexcept -> std::same_as<void>;
};

class LogRef {
 public:
  template <LogSink L>
    requires(!std::same_as<L, LogRef>)  // copies use the copy constructor
  explicit LogRef(L& sink) noexcept
      : self_(&sink),
        write_([](void* s, LogLevel l, std::string_view m) noexcept { static_cast<L*>(s)->write(l, m); }) {}
  void write(LogLevel level, std::string_view message) noexcept { write_(self_, level, message); }

 private:
  void* self_;
  void (*write_)(void*, LogLevel, std::string_view) noexcept;
};

static_assert(LogSink<LogRef>, "LogRef is itself a LogSink");

}  // namespace pvg::hal
