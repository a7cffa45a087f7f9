// Reading candump -L logs: "(1700000000.123456) vcan0 123#DEADBEEF", one frame a line,
// classic ("ID#DATA", "ID#R[len]", optional "_D" DLC) and FD ("ID##FDATA", F the flags
// nibble). Every error names the line and column and says what was expected there.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pvg/canlog/frame.hpp"

namespace pvg::canlog {

struct Record {
  std::int64_t time_us = 0;  // candump's timestamp [µs since the epoch]
  std::string iface;         // interface the frame was seen on
  Frame frame;
  std::size_t line = 0;      // 1-based line in the log
};

struct ParseError {
  std::size_t line = 0;    // 1-based
  std::size_t column = 0;  // 1-based, where the problem starts
  std::string message;     // what is wrong and what was expected
};

// "SOURCE:LINE:COLUMN: MESSAGE".
std::string to_string(const ParseError& error, std::string_view source);

// Parses one log line (no line break). On error `out` is unspecified.
std::optional<ParseError> parse_line(std::string_view text, std::size_t line_number, Record& out);

// Parses a whole log. Blank lines are skipped; the first bad line stops the parse and is
// reported (records before it are kept in `out`).
std::optional<ParseError> parse_log(std::string_view text, std::vector<Record>& out);

// Reads and parses a log file; on failure `error` names the file (and line, column).
bool read_log_file(const std::string& path, std::vector<Record>& out, std::string& error);

// The frame part of a line alone ("123#DEADBEEF"), e.g. a cansend argument.
std::optional<ParseError> parse_frame(std::string_view text, Frame& out);

}  // namespace pvg::canlog
