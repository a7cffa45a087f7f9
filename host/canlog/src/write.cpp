#include "pvg/canlog/write.hpp"

#include <charconv>

namespace pvg::canlog {

std::string format_line(std::uint64_t time_us, std::string_view iface, const Frame& frame) {
  std::string out;
  append_line(out, time_us, iface, frame);
  return out;
}

void append_line(std::string& out, std::uint64_t time_us, std::string_view iface, const Frame& frame) {
  char stamp[40];  // "(SECONDS.MICROS) "
  char* p = stamp;
  *p++ = '(';
  p = std::to_chars(p, stamp + sizeof stamp, time_us / 1'000'000u).ptr;
  *p++ = '.';
  std::uint64_t micros = time_us % 1'000'000u;
  for (int i = 5; i >= 0; --i, micros /= 10) p[i] = static_cast<char>('0' + micros % 10);
  p += 6;
  *p++ = ')';
  *p++ = ' ';
  out.append(stamp, p);
  out.append(iface);
  out.push_back(' ');
  append_frame(out, frame);
}

}  // namespace pvg::canlog
