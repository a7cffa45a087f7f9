// candump -L lines as can-utils writes them (the classic and FD forms below were taken
// from candump 2020.11 on a 6.1 kernel in the test VM) and the errors bad lines get.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "pvg/canlog/parse.hpp"

namespace pvg::canlog {
namespace {

Record parse_ok(std::string_view line) {
  Record r;
  auto e = parse_line(line, 1, r);
  EXPECT_FALSE(e.has_value()) << line << " -> " << (e ? to_string(*e, "log") : "");
  return r;
}

ParseError parse_bad(std::string_view line) {
  Record r;
  auto e = parse_line(line, 7, r);
  EXPECT_TRUE(e.has_value()) << line << " parsed, but should not";
  return e.value_or(ParseError{});
}

TEST(CandumpLine, ClassicStandardFrame) {
  Record r = parse_ok("(1797268736.108443) vcan0 123#DEADBEEF");
  EXPECT_EQ(r.time_us, 1797268736108443);
  EXPECT_EQ(r.iface, "vcan0");
  EXPECT_EQ(r.frame.id, 0x123u);
  EXPECT_FALSE(r.frame.extended);
  EXPECT_FALSE(r.frame.fd);
  ASSERT_EQ(r.frame.length, 4);
  EXPECT_EQ(r.frame.data[0], 0xDE);
  EXPECT_EQ(r.frame.data[3], 0xEF);
}

TEST(CandumpLine, ExtendedEmptyAndRemoteFrames) {
  Record ext = parse_ok("(1.000001) can1 12345678#00");
  EXPECT_TRUE(ext.frame.extended);
  EXPECT_EQ(ext.frame.id, 0x12345678u);
  EXPECT_EQ(ext.frame.length, 1);
  EXPECT_EQ(ext.time_us, 1'000'001);

  Record empty = parse_ok("(1.5) vcan0 7FF#");
  EXPECT_EQ(empty.frame.length, 0);
  EXPECT_EQ(empty.time_us, 1'500'000);

  Record rtr = parse_ok("(0.000000) vcan0 123#R4");
  EXPECT_TRUE(rtr.frame.remote);
  EXPECT_EQ(rtr.frame.length, 4);
  EXPECT_TRUE(parse_ok("(0.000000) vcan0 123#R").frame.remote);
}

TEST(CandumpLine, FdFramesWithFlags) {
  // Kernels >= 6.0 report FDF (4) in the flags: "##5" is an FD frame with BRS.
  Record brs = parse_ok("(1797268736.264350) vcan0 123##5DEADBEEF");
  EXPECT_TRUE(brs.frame.fd);
  EXPECT_TRUE(brs.frame.bit_rate_switch);
  EXPECT_FALSE(brs.frame.error_passive);
  EXPECT_EQ(brs.frame.length, 4);

  Record esi = parse_ok("(1.0) vcan0 123##7");
  EXPECT_TRUE(esi.frame.error_passive);
  EXPECT_EQ(esi.frame.length, 0);

  std::string line = "(1.0) vcan0 1ABCDEF0##0";
  for (int i = 0; i < 64; ++i) line += "A5";
  Record big = parse_ok(line);
  EXPECT_TRUE(big.frame.extended);
  EXPECT_EQ(big.frame.length, 64);
  EXPECT_EQ(big.frame.data[63], 0xA5);
}

TEST(CandumpLine, ErrorFrameAndLen8Dlc) {
  Record err = parse_ok("(1.0) vcan0 20000040#0000000000000000");
  EXPECT_TRUE(err.frame.error);
  EXPECT_FALSE(err.frame.extended);
  EXPECT_EQ(err.frame.id, 0x40u);  // CAN_ERR_BUSOFF
  EXPECT_EQ(err.frame.length, 8);

  Record dlc = parse_ok("(1.0) vcan0 123#1122334455667788_C");
  EXPECT_EQ(dlc.frame.length, 8);
  EXPECT_EQ(dlc.frame.len8_dlc, 0xC);
}

TEST(CandumpLine, ErrorsNameTheLineAndColumn) {
  ParseError e = parse_bad("(1.0) vcan0 1234#00");
  EXPECT_EQ(e.line, 7u);
  EXPECT_EQ(e.column, 13u);
  EXPECT_NE(e.message.find("3-digit (standard) or 8-digit (extended)"), std::string::npos) << e.message;

  e = parse_bad("(1.0) vcan0 800#00");
  EXPECT_NE(e.message.find("above 7FF"), std::string::npos) << e.message;

  e = parse_bad("(1.0) vcan0 123#001");
  EXPECT_EQ(e.column, 19u);
  EXPECT_NE(e.message.find("odd number of hex digits"), std::string::npos) << e.message;

  e = parse_bad("(1.0) vcan0 123#112233445566778899");
  EXPECT_NE(e.message.find("longer than 8 bytes"), std::string::npos) << e.message;

  e = parse_bad("(1.0) vcan0 123##1112233445566778899");  // 9 bytes: no such FD length
  EXPECT_NE(e.message.find("not a valid FD length"), std::string::npos) << e.message;

  e = parse_bad("(1.0) vcan0 123##8");
  EXPECT_NE(e.message.find("unknown CAN FD flag bits"), std::string::npos) << e.message;

  e = parse_bad("(1.0) vcan0 123###00");
  EXPECT_NE(e.message.find("CAN XL"), std::string::npos) << e.message;

  e = parse_bad("(1.0) vcan0 123#11_9");
  EXPECT_NE(e.message.find("only valid after 8 payload bytes"), std::string::npos) << e.message;

  e = parse_bad("(1.0) vcan0 123#DEADBEEF T");
  EXPECT_NE(e.message.find("unexpected text after the frame"), std::string::npos) << e.message;

  e = parse_bad("1.0 vcan0 123#00");
  EXPECT_EQ(e.column, 1u);
  EXPECT_NE(e.message.find("'(' opening the timestamp"), std::string::npos) << e.message;

  e = parse_bad("(1,0) vcan0 123#00");
  EXPECT_EQ(e.column, 3u);

  e = parse_bad("(1.0) vcan0");
  EXPECT_NE(e.message.find("after the interface name"), std::string::npos) << e.message;

  e = parse_bad("(1.0) vcan0 123XDE");
  EXPECT_EQ(e.column, 16u);
  EXPECT_NE(e.message.find("expected '#'"), std::string::npos) << e.message;
}

TEST(CandumpLog, ParsesLinesAndReportsTheFirstBadOne) {
  std::vector<Record> records;
  auto e = parse_log("(1.0) vcan0 080#\r\n\n(1.001) vcan0 181#0102\n(1.002) vcan0 zz#\n(1.003) vcan0 080#\n", records);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->line, 4u);
  EXPECT_EQ(to_string(*e, "bus.log").rfind("bus.log:4:15: ", 0), 0u) << to_string(*e, "bus.log");
  ASSERT_EQ(records.size(), 2u);
  EXPECT_EQ(records[1].line, 3u);
  EXPECT_EQ(records[1].frame.id, 0x181u);
}

TEST(CandumpLog, ReadFileNamesTheFile) {
  auto path = std::filesystem::temp_directory_path() / "pvg_canlog_parse_test.log";
  {
    std::ofstream f(path);
    f << "(1.0) vcan0 123#00\n(1.0) vcan0 123#0\n";
  }
  std::vector<Record> records;
  std::string error;
  EXPECT_FALSE(read_log_file(path.string(), records, error));
  EXPECT_EQ(error.rfind(path.string() + ":2:17: ", 0), 0u) << error;
  std::filesystem::remove(path);

  EXPECT_FALSE(read_log_file((path.string() + ".missing"), records, error));
  EXPECT_NE(error.find(".missing"), std::string::npos) << error;
}

TEST(CandumpFrame, FormatIsTheInverseOfParse) {
  for (std::string text : {"123#DEADBEEF", "7FF#", "12345678#00", "123#R", "123#R4", "123##1DEADBEEF", "123##3",
                           "1ABCDEF0##0000102030405060708090A0B0C0D0E0F", "20000040#0000000000000000",
                           "123#1122334455667788_C"}) {
    Frame f;
    auto e = parse_frame(text, f);
    ASSERT_FALSE(e.has_value()) << text << ": " << e->message;
    EXPECT_EQ(format_frame(f), text);
  }
}

TEST(CandumpFrame, FdfFlagIsFormatNotIdentity) {
  Frame sent, logged;
  ASSERT_FALSE(parse_frame("123##1AA", sent));
  ASSERT_FALSE(parse_frame("123##5AA", logged));  // as a 6.x kernel reports it
  EXPECT_EQ(sent, logged);
  Frame no_brs;
  ASSERT_FALSE(parse_frame("123##4AA", no_brs));
  EXPECT_FALSE(sent == no_brs);
}

}  // namespace
}  // namespace pvg::canlog
