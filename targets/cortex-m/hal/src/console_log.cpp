#include "pvg/cortexm/console_log.hpp"

#include "pvg/cortexm/console.hpp"

namespace pvg::cortexm {

void ConsoleLog::write(hal::LogLevel level, std::string_view message) noexcept {
  ++lines_;
  if (level == hal::LogLevel::error) ++errors_;
  if (static_cast<std::uint8_t>(level) < static_cast<std::uint8_t>(least_)) return;
  char text[121];
  const std::size_t n = message.size() < 120 ? message.size() : 120;
  for (std::size_t i = 0; i < n; ++i) text[i] = message[i];
  text[n] = '\0';
  console().text("log ").text(hal::to_string(level)).text(": ").text(text).endl();
}

}  // namespace pvg::cortexm
