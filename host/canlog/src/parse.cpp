#include "pvg/canlog/parse.hpp"

#include <string>
#include <utility>

#include "pvg/host/atomic_write.hpp"

namespace pvg::canlog {

namespace {

constexpr std::uint32_t kErrorFlag = 0x20000000;  // CAN_ERR_FLAG
constexpr std::size_t kMaxIfaceLength = 15;       // IFNAMSIZ - 1
constexpr std::size_t kMaxSecondsDigits = 12;
constexpr std::size_t kMicrosecondDigits = 6;

int hex_value(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

bool is_digit(char c) noexcept { return c >= '0' && c <= '9'; }

std::string shown(std::string_view text, std::size_t pos) {
  if (pos >= text.size()) return "the end of the line";
  return std::string("'") + text[pos] + "'";
}

// Parses text[pos..] as a frame; `column0` is the column of text[0] in the line.
class FrameParser {
 public:
  FrameParser(std::string_view text, std::size_t column0) : t_(text), col0_(column0) {}

  std::optional<ParseError> run(Frame& f) {
    f = Frame{};
    if (auto e = identifier(f)) return e;
    if (!take('#')) return fail("'#' after the identifier", pos_);
    if (take('#')) {
      if (auto e = fd(f)) return e;
    } else if (take('R')) {
      if (auto e = remote(f)) return e;
    } else {
      if (auto e = payload(f, kMaxClassicLength, "classic")) return e;
      if (auto e = len8_dlc(f)) return e;
    }
    if (pos_ != t_.size()) return fail("the end of the frame", pos_);
    return std::nullopt;
  }

 private:
  bool take(char c) {
    if (pos_ < t_.size() && t_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  ParseError error(std::size_t at, std::string message) const {
    return ParseError{0, col0_ + at + 1, std::move(message)};
  }
  ParseError fail(const std::string& expected, std::size_t at) const {
    return error(at, "expected " + expected + ", found " + shown(t_, at));
  }

  // 3 hex digits: standard; 8: extended, or an error frame when CAN_ERR_FLAG is set.
  std::optional<ParseError> identifier(Frame& f) {
    std::size_t start = pos_;
    std::uint32_t value = 0;
    while (pos_ < t_.size() && hex_value(t_[pos_]) >= 0 && pos_ - start < 9) {
      value = (value << 4) | static_cast<std::uint32_t>(hex_value(t_[pos_]));
      ++pos_;
    }
    std::size_t digits = pos_ - start;
    if (digits == 3) {
      if (value > kMaxStandardId) {
        return error(start, "standard identifier " + std::string(t_.substr(start, 3)) + " is above 7FF");
      }
      f.id = value;
      return std::nullopt;
    }
    if (digits == 8) {
      if (value & kErrorFlag) {
        f.error = true;
        f.id = value & ~kErrorFlag;
        if (f.id > kMaxExtendedId) return error(start, "error frame identifier has bits above CAN_ERR_MASK");
        return std::nullopt;
      }
      if (value > kMaxExtendedId) {
        return error(start, "extended identifier " + std::string(t_.substr(start, 8)) + " is above 1FFFFFFF");
      }
      f.extended = true;
      f.id = value;
      return std::nullopt;
    }
    return error(start, "expected a 3-digit (standard) or 8-digit (extended) hex identifier, found " +
                            (digits == 0 ? shown(t_, start) : std::to_string(digits) + " hex digits"));
  }

  std::optional<ParseError> payload(Frame& f, std::size_t max_bytes, const char* format) {
    std::size_t n = 0;
    while (pos_ < t_.size() && hex_value(t_[pos_]) >= 0) {
      std::size_t start = pos_;
      if (pos_ + 1 >= t_.size() || hex_value(t_[pos_ + 1]) < 0) {
        return error(start, std::string("odd number of hex digits in the ") + format + " payload");
      }
      if (n == max_bytes) {
        return error(start, std::string(format) + " payload longer than " + std::to_string(max_bytes) + " bytes");
      }
      f.data[n++] = static_cast<std::uint8_t>((hex_value(t_[pos_]) << 4) | hex_value(t_[pos_ + 1]));
      pos_ += 2;
    }
    f.length = static_cast<std::uint8_t>(n);
    return std::nullopt;
  }

  // "_D" after 8 classic bytes: the frame was sent with DLC D (9..F) for 8 bytes.
  std::optional<ParseError> len8_dlc(Frame& f) {
    std::size_t start = pos_;
    if (!take('_')) return std::nullopt;
    int dlc = pos_ < t_.size() ? hex_value(t_[pos_]) : -1;
    if (dlc < 9 || f.length != kMaxClassicLength) {
      return error(start, "a DLC suffix '_9'..'_F' is only valid after 8 payload bytes");
    }
    f.len8_dlc = static_cast<std::uint8_t>(dlc);
    ++pos_;
    return std::nullopt;
  }

  std::optional<ParseError> remote(Frame& f) {
    f.remote = true;
    if (pos_ < t_.size() && is_digit(t_[pos_])) {
      int length = t_[pos_] - '0';
      if (length > kMaxClassicLength) return error(pos_, "remote frame length above 8");
      f.length = static_cast<std::uint8_t>(length);
      ++pos_;
    }
    std::size_t start = pos_;
    if (take('_')) {
      int dlc = pos_ < t_.size() ? hex_value(t_[pos_]) : -1;
      if (dlc < 9 || f.length != kMaxClassicLength) {
        return error(start, "a DLC suffix '_9'..'_F' is only valid on a remote frame of length 8");
      }
      f.len8_dlc = static_cast<std::uint8_t>(dlc);
      ++pos_;
    }
    return std::nullopt;
  }

  std::optional<ParseError> fd(Frame& f) {
    if (f.error) return error(0, "an error frame cannot be a CAN FD frame");
    if (take('#')) return error(pos_ - 3, "CAN XL frames ('###') are not supported");
    int flags = pos_ < t_.size() ? hex_value(t_[pos_]) : -1;
    if (flags < 0) return fail("a hex flags digit after '##'", pos_);
    if (flags & ~(kFdBitRateSwitch | kFdErrorPassive | kFdFormat)) {
      return error(pos_, "unknown CAN FD flag bits in '" + std::string(1, t_[pos_]) + "' (known: 1 BRS, 2 ESI, 4 FDF)");
    }
    ++pos_;
    f.fd = true;
    f.bit_rate_switch = (flags & kFdBitRateSwitch) != 0;
    f.error_passive = (flags & kFdErrorPassive) != 0;
    std::size_t start = pos_;
    if (auto e = payload(f, kMaxFdLength, "CAN FD")) return e;
    if (!is_fd_length(f.length)) {
      return error(start, "CAN FD payload of " + std::to_string(f.length) +
                              " bytes is not a valid FD length (0..8, 12, 16, 20, 24, 32, 48, 64)");
    }
    return std::nullopt;
  }

  std::string_view t_;
  std::size_t col0_;
  std::size_t pos_ = 0;
};

}  // namespace

std::string to_string(const ParseError& error, std::string_view source) {
  return std::string(source) + ":" + std::to_string(error.line) + ":" + std::to_string(error.column) + ": " +
         error.message;
}

std::optional<ParseError> parse_frame(std::string_view text, Frame& out) {
  return FrameParser(text, 0).run(out);
}

std::optional<ParseError> parse_line(std::string_view text, std::size_t line_number, Record& out) {
  auto at = [&](std::size_t pos, std::string message) {
    return ParseError{line_number, pos + 1, std::move(message)};
  };
  out = Record{};
  out.line = line_number;

  // "(SECONDS.FRACTION)"
  std::size_t pos = 0;
  if (text.empty() || text[0] != '(') return at(0, "expected '(' opening the timestamp, found " + shown(text, 0));
  ++pos;
  std::size_t start = pos;
  std::int64_t seconds = 0;
  while (pos < text.size() && is_digit(text[pos])) {
    if (pos - start == kMaxSecondsDigits) return at(start, "timestamp seconds have too many digits");
    seconds = seconds * 10 + (text[pos++] - '0');
  }
  if (pos == start) return at(pos, "expected the timestamp's seconds, found " + shown(text, pos));
  if (pos >= text.size() || text[pos] != '.') return at(pos, "expected '.' in the timestamp, found " + shown(text, pos));
  start = ++pos;
  std::int64_t micros = 0;
  while (pos < text.size() && is_digit(text[pos])) {
    if (pos - start < kMicrosecondDigits) micros = micros * 10 + (text[pos] - '0');
    ++pos;
  }
  if (pos == start) return at(pos, "expected the timestamp's fraction, found " + shown(text, pos));
  for (std::size_t d = pos - start; d < kMicrosecondDigits; ++d) micros *= 10;
  if (pos >= text.size() || text[pos] != ')') return at(pos, "expected ')' closing the timestamp, found " + shown(text, pos));
  ++pos;
  out.time_us = seconds * 1'000'000 + micros;

  // " IFACE "
  if (pos >= text.size() || text[pos] != ' ') return at(pos, "expected ' ' after the timestamp, found " + shown(text, pos));
  start = ++pos;
  while (pos < text.size() && text[pos] != ' ') ++pos;
  if (pos == start) return at(start, "expected an interface name, found " + shown(text, start));
  if (pos - start > kMaxIfaceLength) return at(start, "interface name longer than 15 characters");
  out.iface = std::string(text.substr(start, pos - start));
  if (pos >= text.size()) return at(pos, "expected ' ' and a frame after the interface name, found the end of the line");
  ++pos;

  std::string_view frame_text = text.substr(pos);
  std::size_t end = frame_text.find(' ');
  if (end != std::string_view::npos) {
    return at(pos + end, "unexpected text after the frame: '" + std::string(frame_text.substr(end + 1)) + "'");
  }
  if (auto e = FrameParser(frame_text, pos).run(out.frame)) {
    e->line = line_number;
    return e;
  }
  return std::nullopt;
}

std::optional<ParseError> parse_log(std::string_view text, std::vector<Record>& out) {
  std::size_t line_number = 0;
  while (!text.empty()) {
    ++line_number;
    std::size_t nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    text = nl == std::string_view::npos ? std::string_view{} : text.substr(nl + 1);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.find_first_not_of(" \t") == std::string_view::npos) continue;
    Record record;
    if (auto e = parse_line(line, line_number, record)) return e;
    out.push_back(std::move(record));
  }
  return std::nullopt;
}

bool read_log_file(const std::string& path, std::vector<Record>& out, std::string& error) {
  std::string text;
  if (!host::read_file(path, text, error)) return false;
  if (auto e = parse_log(text, out)) {
    error = to_string(*e, path);
    return false;
  }
  return true;
}

}  // namespace pvg::canlog
