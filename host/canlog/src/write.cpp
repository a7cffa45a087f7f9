#include "pvg/canlog/write.hpp"

#include <cinttypes>
#include <cstdio>

namespace pvg::canlog {

std::string format_line(std::uint64_t time_us, std::string_view iface, const Frame& frame) {
  char stamp[48];
  std::snprintf(stamp, sizeof stamp, "(%" PRIu64 ".%06" PRIu64 ") ", time_us / 1'000'000u, time_us % 1'000'000u);
  std::string out = stamp;
  out.append(iface);
  out.push_back(' ');
  out += format_frame(frame);
  return out;
}

}  // namespace pvg::canlog
