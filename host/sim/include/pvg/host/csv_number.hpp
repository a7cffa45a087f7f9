// One number of the simulation's CSV log: ",%.6g". std::to_chars with a precision is
// printf's %g in the C locale (C++17 [charconv.to.chars]), without printf's parsing of
// the format and its locale: the log is a few million numbers long.
#pragma once

#include <charconv>
#include <string>

namespace pvg::host {

inline void append_csv_number(std::string& out, double v) {
  char buf[32];
  buf[0] = ',';
  const std::to_chars_result r = std::to_chars(buf + 1, buf + sizeof buf, v, std::chars_format::general, 6);
  out.append(buf, r.ptr);
}

}  // namespace pvg::host
