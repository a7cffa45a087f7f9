// The log checker's rules on small hand-made logs: a clean log passes every rule, and
// each kind of break is found and names the line it is on.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "pvg/canlog/checker.hpp"

namespace pvg::canlog {
namespace {

// A toy protocol: 080 SYNC, 18n feedback of node n, 20n command to node n,
// 60n request / 58n response, 000 start. Nodes 1 and 2.
std::optional<Kind> toy(const Frame& f) {
  if (f.extended || f.fd || f.error || f.remote) return std::nullopt;
  unsigned node = f.id & 0x7F;
  switch (f.id & ~0x7Fu) {
    case 0x000: if (f.id == 0) return Kind{"START", 0}; break;
    case 0x080: if (f.id == 0x80) return Kind{"SYNC", 0}; break;
    case 0x180: if (node >= 1) return Kind{"FEEDBACK", node}; break;
    case 0x200: if (node >= 1) return Kind{"COMMAND", node}; break;
    case 0x580: if (node >= 1) return Kind{"RESPONSE", node}; break;
    case 0x600: if (node >= 1) return Kind{"REQUEST", node}; break;
  }
  return std::nullopt;
}

std::vector<Record> log_of(const std::string& text) {
  std::vector<Record> records;
  auto e = parse_log(text, records);
  EXPECT_FALSE(e.has_value()) << (e ? to_string(*e, "log") : "");
  return records;
}

// "(S.UUUUUU) vcan0 " for a time in µs.
std::string at(long us) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "(%ld.%06ld) vcan0 ", us / 1'000'000, us % 1'000'000);
  return buf;
}

// Start-up (request/response per node, start), then `cycles` SYNC cycles 1 ms apart,
// each with one command and one feedback per node. Cycle c's SYNC is on line 6 + 5c.
std::string good_log(int cycles) {
  std::string s = at(1'000'000) + "601#2F60600008000000\n" + at(1'000'200) + "581#6060600000000000\n" +
                  at(1'000'400) + "602#2F60600008000000\n" + at(1'000'600) + "582#6060600000000000\n" +
                  at(1'000'800) + "000#0100\n";
  for (long c = 0; c < cycles; ++c) {
    long t = 1'001'000 + 1000 * c;
    s += at(t) + "080#\n" + at(t + 300) + "181#0000\n" + at(t + 300) + "182#0000\n" + at(t + 300) + "201#0000\n" +
         at(t + 300) + "202#0000\n";
  }
  return s;
}

Checker full_checker() {
  Checker c(toy);
  c.all_defined()
      .period("SYNC", {1000, 100, 5})
      .per_cycle("SYNC", "FEEDBACK", {1, 2}, 1, 4)
      .per_cycle("SYNC", "COMMAND", {1, 2}, 1, 4)
      .first_in_order({"REQUEST", "RESPONSE", "START", "SYNC", "COMMAND"})
      .answered("REQUEST", "RESPONSE", 1000)
      .count("START", 1, 1);
  return c;
}

std::string all(const std::vector<Finding>& findings) {
  std::string s;
  for (const Finding& f : findings) s += to_string(f, "log") + "\n";
  return s;
}

TEST(Checker, CleanLogPassesEveryRule) {
  auto findings = full_checker().check(log_of(good_log(6)));
  EXPECT_TRUE(findings.empty()) << all(findings);
}

TEST(Checker, UndefinedFrameIsNamedWithItsLine) {
  std::string text = good_log(6) + "(1.007000) vcan0 7E5#01\n";
  auto findings = Checker(toy).all_defined().check(log_of(text));
  ASSERT_EQ(findings.size(), 1u) << all(findings);
  EXPECT_EQ(findings[0].line, 36u);
  EXPECT_EQ(to_string(findings[0], "bus.log"), "bus.log:36: [defined] frame 7E5#01 is not defined by the protocol");
}

TEST(Checker, LateSyncBreaksThePeriod) {
  std::string text = good_log(3) + at(1'004'500) + "080#\n";  // 1.5 ms after the last SYNC
  auto findings = Checker(toy).period("SYNC", {1000, 100, 1}).check(log_of(text));
  ASSERT_EQ(findings.size(), 2u) << all(findings);
  EXPECT_EQ(findings[0].line, 21u);
  EXPECT_EQ(findings[0].message, "1500 µs after the previous SYNC (line 16); expected 1000 µs ± 100 µs");
  EXPECT_EQ(findings[1].message, "1 of 3 gaps off time; at most 0 allowed");
}

TEST(Checker, PeriodToleratesTheAllowedShareOfOffTimeGaps) {
  std::string text = good_log(10);  // 9 gaps of 1 ms
  text += at(1'011'000) + "080#\n" + at(1'011'300) + "080#\n";  // on time, then 300 µs: doubled
  // 11 gaps, one off: allowed at 10 %, not at 5 %.
  EXPECT_TRUE(Checker(toy).period("SYNC", {1000, 100, 12, 0.1}).check(log_of(text)).empty());
  auto findings = Checker(toy).period("SYNC", {1000, 100, 12, 0.05}).check(log_of(text));
  ASSERT_EQ(findings.size(), 2u) << all(findings);
  EXPECT_EQ(findings[0].line, 57u);
  EXPECT_EQ(findings[1].message, "1 of 11 gaps off time; at most 0 allowed");
}

TEST(Checker, PeriodMedianMustBeNominal) {
  // Every gap 2 ms: all off time, and the median too, even when any share may be off.
  std::string text;
  for (long c = 0; c < 5; ++c) text += at(1'000'000 + 2000 * c) + "080#\n";
  auto findings = Checker(toy).period("SYNC", {1000, 100, 5, 1.0}).check(log_of(text));
  ASSERT_EQ(findings.size(), 1u) << all(findings);
  EXPECT_EQ(findings[0].message, "median gap 2000 µs; expected 1000 µs ± 100 µs");
  findings = Checker(toy).period("SYNC", {1000, 100, 6, 1.0}).check(log_of(text));
  EXPECT_EQ(findings.front().message, "5 SYNC frames; at least 6 expected");
}

TEST(Checker, MissingAndDoubledFramesInACycle) {
  std::string text = good_log(2);
  text += at(1'003'000) + "080#\n" + at(1'003'300) + "181#0000\n" + at(1'003'300) + "181#0000\n";
  text += at(1'004'000) + "080#\n";
  auto findings = Checker(toy).per_cycle("SYNC", "FEEDBACK", {1, 2}, 1, 1).check(log_of(text));
  ASSERT_EQ(findings.size(), 2u) << all(findings);
  EXPECT_NE(findings[0].message.find("node 1 sent 2 FEEDBACK in the cycle from line 16"), std::string::npos) << all(findings);
  EXPECT_NE(findings[1].message.find("node 2 sent 0 FEEDBACK"), std::string::npos) << all(findings);
  EXPECT_EQ(findings[0].line, 19u);
}

TEST(Checker, StartUpCyclesBeforeTheFirstPdoAreNotCounted) {
  std::string text = "(1.000000) vcan0 080#\n(1.001000) vcan0 080#\n" + good_log(3);
  auto findings = Checker(toy).per_cycle("SYNC", "FEEDBACK", {1, 2}, 1, 2).check(log_of(text));
  EXPECT_TRUE(findings.empty()) << all(findings);
  findings = Checker(toy).per_cycle("SYNC", "FEEDBACK", {1, 2}, 1, 3).check(log_of(text));
  ASSERT_EQ(findings.size(), 1u) << all(findings);
  EXPECT_NE(findings[0].message.find("2 complete SYNC cycles"), std::string::npos) << all(findings);
}

TEST(Checker, FeedbackFromAnUnexpectedNode) {
  std::string text = good_log(2) + "(1.002000) vcan0 183#00\n";
  auto findings = Checker(toy).per_cycle("SYNC", "FEEDBACK", {1, 2}, 1, 1).check(log_of(text));
  ASSERT_EQ(findings.size(), 1u) << all(findings);
  EXPECT_NE(findings[0].message.find("node 3, which is not one of the expected nodes"), std::string::npos) << all(findings);
}

TEST(Checker, StartUpOrder) {
  std::string text = "(0.999000) vcan0 201#0000\n" + good_log(2);
  auto findings = Checker(toy).first_in_order({"REQUEST", "START", "COMMAND"}).check(log_of(text));
  ASSERT_EQ(findings.size(), 1u) << all(findings);
  EXPECT_EQ(findings[0].line, 1u);
  EXPECT_NE(findings[0].message.find("first COMMAND comes before the first START (line 6)"), std::string::npos) << all(findings);

  findings = Checker(toy).first_in_order({"START", "RESPONSE"}).check(log_of("(1.0) vcan0 000#0100\n"));
  ASSERT_EQ(findings.size(), 1u) << all(findings);
  EXPECT_EQ(findings[0].message, "no RESPONSE frame at all");
}

TEST(Checker, UnansweredLateAndUnaskedResponses) {
  std::string text =
      "(1.000000) vcan0 601#40\n"
      "(1.000100) vcan0 601#40\n"   // line 2: the request on line 1 was never answered
      "(1.005000) vcan0 581#43\n"   // 4.9 ms late
      "(1.005100) vcan0 582#43\n"   // nobody asked node 2
      "(1.005200) vcan0 602#40\n";  // never answered
  auto findings = Checker(toy).answered("REQUEST", "RESPONSE", 1000).check(log_of(text));
  ASSERT_EQ(findings.size(), 4u) << all(findings);
  EXPECT_EQ(findings[0].line, 1u);
  EXPECT_NE(findings[0].message.find("not answered before the next request (line 2)"), std::string::npos);
  EXPECT_EQ(findings[1].line, 3u);
  EXPECT_NE(findings[1].message.find("4900 µs after its request (line 2)"), std::string::npos) << all(findings);
  EXPECT_EQ(findings[2].line, 4u);
  EXPECT_NE(findings[2].message.find("answers no request"), std::string::npos);
  EXPECT_EQ(findings[3].line, 5u);
  EXPECT_NE(findings[3].message.find("never answered"), std::string::npos);
}

TEST(Checker, ExactFrames) {
  Frame a, b, c;
  ASSERT_FALSE(parse_frame("123#01", a));
  ASSERT_FALSE(parse_frame("123##1AABB", b));
  ASSERT_FALSE(parse_frame("7FF#", c));
  auto log = log_of("(1.0) vcan0 123#01\n(1.1) vcan0 123##5AABB\n");
  EXPECT_TRUE(Checker(toy).exactly({a, b}).check(log).empty());

  auto findings = Checker(toy).exactly({a, c}).check(log);
  ASSERT_EQ(findings.size(), 1u) << all(findings);
  EXPECT_EQ(findings[0].message, "frame 2 is 123##1AABB; expected 7FF#");

  findings = Checker(toy).exactly({a, b, c}).check(log);
  ASSERT_EQ(findings.size(), 1u) << all(findings);
  EXPECT_NE(findings[0].message.find("log ends after 2 frames; 3 expected, next 7FF#"), std::string::npos);

  findings = Checker(toy).exactly({a}).check(log);
  ASSERT_EQ(findings.size(), 1u) << all(findings);
  EXPECT_EQ(findings[0].line, 2u);
}

TEST(Checker, ManyBreaksAreSummarised) {
  std::string text;
  for (int i = 0; i < 25; ++i) text += "(1.0) vcan0 7E5#\n";
  auto findings = Checker(toy).all_defined().check(log_of(text));
  ASSERT_EQ(findings.size(), 11u);
  EXPECT_EQ(findings.back().message, "15 more like the above");
  EXPECT_EQ(findings.back().line, 0u);
}

TEST(Checker, CountRule) {
  auto findings = Checker(toy).count("START", 1, 1).check(log_of(good_log(1) + "(2.0) vcan0 000#0100\n"));
  ASSERT_EQ(findings.size(), 1u) << all(findings);
  EXPECT_EQ(findings[0].message, "2 START frames; expected 1 .. 1");
}

}  // namespace
}  // namespace pvg::canlog
