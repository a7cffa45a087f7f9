// The protocol classifier on frames made by the core's own encoders: each is named as
// the DBC names it; a frame with a broken CRC, a wrong length, the wrong format or an
// unknown node is not a protocol frame; the cycle counter rules find a feedback frame
// of another cycle and a skipped SYNC.
#include <gtest/gtest.h>

#include "pvg/can/emcy.hpp"
#include "pvg/can/host_link.hpp"
#include "pvg/can/nmt.hpp"
#include "pvg/can/pdo.hpp"
#include "pvg/can/sdo.hpp"
#include "pvg/can/sync.hpp"
#include "pvg/canlog/protocol.hpp"

namespace pvg::canlog {
namespace {

const ProtocolOptions kFd{can::BusProfile::fd, 7};

std::string kind_of(const hal::CanFrame& f, const ProtocolOptions& o = kFd) {
  const auto k = protocol_classifier(o)(from_hal(f));
  return k ? k->name + "/" + std::to_string(k->node) : "undefined";
}

can::DriveFeedback feedback() { return {0x0237, 12345, -678}; }

TEST(ProtocolClassifier, NamesEveryFrameTheCoreEncodes) {
  EXPECT_EQ(kind_of(can::encode_nmt(can::NmtCommand::reset_communication, 0)), "NMT_RESET_COMM/0");
  EXPECT_EQ(kind_of(can::encode_nmt(can::NmtCommand::start, 0)), "NMT_START/0");
  EXPECT_EQ(kind_of(can::encode_sync(17)), "SYNC/0");
  EXPECT_EQ(kind_of(can::encode_emcy(3, {can::emcy_code::kRpdoTimeout, 0x11, {}})), "EMCY/3");
  EXPECT_EQ(kind_of(can::encode_feedback(can::BusProfile::fd, 5, 17, feedback()).frames[0]), "FEEDBACK/5");
  std::array<can::DriveCommand, 7> cmds{};
  EXPECT_EQ(kind_of(can::encode_fd_command(17, cmds.data(), 7)), "COMMAND/0");
  EXPECT_EQ(kind_of(can::encode_sdo_upload(2, {0x1000, 0})), "SDO_REQUEST/2");
  EXPECT_EQ(kind_of(can::encode_sdo_upload_response(2, {0x1000, 0}, 0x00020192, 4)), "SDO_RESPONSE/2");
  // The segments of a segmented upload (0x1008 at start-up) are SDO frames too.
  EXPECT_EQ(kind_of(can::encode_sdo_segment(can::id::sdo_request(2), 0x60)), "SDO_REQUEST/2");
  EXPECT_EQ(kind_of(can::encode_sdo_segment(can::id::sdo_response(2), 0x0B)), "SDO_RESPONSE/2");
  EXPECT_EQ(kind_of(can::encode_heartbeat(7, can::NmtState::boot_up)), "BOOT_UP/7");
  EXPECT_EQ(kind_of(can::encode_heartbeat(7, can::NmtState::operational)), "HEARTBEAT/7");
  EXPECT_EQ(kind_of(can::encode_host_command(can::BusProfile::fd, {1, can::HostCommandKind::set_mode, 1})),
            "HOST_COMMAND/0");
  EXPECT_EQ(kind_of(can::encode_host_status(can::BusProfile::fd, 4, {})), "HOST_STATUS/0");
  EXPECT_EQ(kind_of(can::encode_host_counter(can::BusProfile::fd, 4, {5, 1})), "HOST_COUNTER/0");
  // The classic profile: per-drive commands and two feedback frames.
  const ProtocolOptions classic{can::BusProfile::classic, 7};
  const auto fb = can::encode_feedback(can::BusProfile::classic, 4, 9, feedback());
  EXPECT_EQ(kind_of(fb.frames[0], classic), "FEEDBACK/4");
  EXPECT_EQ(kind_of(fb.frames[1], classic), "VELOCITY/4");
  EXPECT_EQ(kind_of(can::encode_classic_command(6, 9, {}), classic), "COMMAND/6");
}

TEST(ProtocolClassifier, RefusesWhatTheProtocolDoesNotDefine) {
  hal::CanFrame fb = can::encode_feedback(can::BusProfile::fd, 1, 17, feedback()).frames[0];
  hal::CanFrame corrupt = fb;
  corrupt.data[5] ^= 0x01;  // the E2E CRC no longer matches
  EXPECT_EQ(kind_of(corrupt), "undefined");
  hal::CanFrame classic_fb = fb;  // right id, classic instead of FD
  classic_fb.fd = classic_fb.bit_rate_switch = false;
  classic_fb.length = 8;
  EXPECT_EQ(kind_of(classic_fb), "undefined");
  hal::CanFrame short_fb = fb;
  short_fb.length = 8;  // FD, but not the feedback's 12 bytes
  EXPECT_EQ(kind_of(short_fb), "undefined");
  EXPECT_EQ(kind_of(can::encode_heartbeat(9, can::NmtState::operational)), "undefined");  // no node 9 of 7
  EXPECT_EQ(kind_of(can::encode_feedback(can::BusProfile::fd, 8, 17, feedback()).frames[0]), "undefined");
  hal::CanFrame sync0 = can::encode_sync(1);
  sync0.data[0] = 0;  // SYNC counters are 1..240
  EXPECT_EQ(kind_of(sync0), "undefined");
  hal::CanFrame unknown;
  unknown.id = 0x5A1;
  unknown.length = 2;
  EXPECT_EQ(kind_of(unknown), "undefined");
  hal::CanFrame short_sdo = can::encode_sdo_upload(2, {0x1000, 0});
  short_sdo.length = 4;  // an SDO frame is always 8 bytes
  EXPECT_EQ(kind_of(short_sdo), "undefined");
}

std::vector<Record> log_of(const std::vector<hal::CanFrame>& frames) {
  std::vector<Record> out;
  std::int64_t t = 0;
  for (const auto& f : frames) out.push_back({t += 100, "vcan0", from_hal(f), out.size() + 1});
  return out;
}

TEST(ProtocolCycleCounters, FindAFeedbackOfAnotherCycleAndASkippedSync) {
  Checker c(protocol_classifier(kFd));
  add_cycle_counter_rules(c, kFd);
  const auto fb = [](std::uint8_t counter) { return can::encode_feedback(can::BusProfile::fd, 1, counter, feedback()).frames[0]; };
  EXPECT_TRUE(c.check(log_of({can::encode_sync(1), fb(1), can::encode_sync(2), fb(2)})).empty());
  const auto stale = c.check(log_of({can::encode_sync(1), fb(1), can::encode_sync(2), fb(1)}));
  ASSERT_EQ(stale.size(), 1u);
  EXPECT_EQ(stale[0].line, 4u);
  EXPECT_EQ(stale[0].rule, "cycle counter");
  const auto skipped = c.check(log_of({can::encode_sync(240), can::encode_sync(1), can::encode_sync(3)}));
  ASSERT_EQ(skipped.size(), 1u);  // 240 → 1 wraps; 1 → 3 skips one
  EXPECT_EQ(skipped[0].line, 3u);
  EXPECT_EQ(skipped[0].rule, "SYNC counter");
}

TEST(CheckerCustomRule, ReportsThroughTheRuleName) {
  Checker c([](const Frame&) { return std::optional<Kind>(Kind{"ANY", 0}); });
  c.rule("mine", [](const std::vector<Classified>& log, const Checker::Report& report) {
    for (const auto& k : log) report(k.record->line, "seen");
  });
  const auto f = c.check(log_of({can::encode_sync(1), can::encode_sync(2)}));
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(to_string(f[1], "x.log"), "x.log:2: [mine] seen");
}

}  // namespace
}  // namespace pvg::canlog
