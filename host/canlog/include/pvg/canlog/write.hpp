// Writing candump -L logs: "(1700000000.123456) vcan0 123#DEADBEEF", the exact form
// parse_line() reads back, so a log the simulation writes can be checked, replayed
// (canplayer) or compared with one recorded on a real bus.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "pvg/canlog/frame.hpp"

namespace pvg::canlog {

// One log line without the line break; time_us is µs since the epoch (or since the
// start of a simulation), printed as seconds with six decimals (candump has no
// negative times).
std::string format_line(std::uint64_t time_us, std::string_view iface, const Frame& frame);
// The same appended to out, without a temporary (a simulation's log has millions of lines).
void append_line(std::string& out, std::uint64_t time_us, std::string_view iface, const Frame& frame);

}  // namespace pvg::canlog
