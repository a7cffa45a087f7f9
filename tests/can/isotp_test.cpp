// The ISO-TP endpoint (core, can/isotp.hpp): two endpoints joined by a loop that hands
// each frame across, on a fake clock. Messages of every size class on classic CAN and
// CAN FD, byte layouts pinned against ISO 15765-2, block size and STmin as the sender
// sees them, each timeout, WAIT and its limits, overflow, sequence numbers, the frames
// ISO 15765-2 says to ignore, and no allocation.
#include <gtest/gtest.h>

#include "allocation_counter.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

#include "pvg/can/ids.hpp"
#include "pvg/can/isotp.hpp"

namespace pvg::can {
namespace {

using isotp::st_min_raw;
using isotp::st_min_us;

constexpr std::size_t kCapacity = 8192;
constexpr hal::Micros kStepUs = 100;  // the fake clock's step

std::vector<std::uint8_t> pattern(std::size_t n, unsigned seed = 1) {
  std::vector<std::uint8_t> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<std::uint8_t>(seed * 31 + i * 7 + (i >> 8));
  return v;
}

IsoTpConfig host_side(bool fd, std::uint8_t tx_dl = 8) {
  IsoTpConfig c;
  c.tx_id = id::kIsoTpHostToApp;
  c.rx_id = id::kIsoTpAppToHost;
  c.fd = fd;
  c.tx_dl = tx_dl;
  return c;
}
IsoTpConfig app_side(bool fd, std::uint8_t tx_dl = 8) {
  IsoTpConfig c = host_side(fd, tx_dl);
  std::swap(c.tx_id, c.rx_id);
  return c;
}

struct Logged {
  hal::Micros at_us;
  bool from_a;
  hal::CanFrame frame;
};

// A (host side) and B (app side), one bus, a clock stepping kStepUs.
template <std::size_t CapA = kCapacity, std::size_t CapB = kCapacity>
struct Loop {
  IsoTpEndpoint<CapA> a;
  IsoTpEndpoint<CapB> b;
  hal::Micros now = 0;
  std::vector<Logged> log;
  bool deliver_to_a = true;
  bool deliver_to_b = true;
  bool drop_fc_from_b_after_first = false;  // B's FCs after its first one are lost

  Loop(const IsoTpConfig& ca, const IsoTpConfig& cb) : a(ca), b(cb) { log.reserve(4096); }

  void step() {
    hal::CanFrame f;
    while (a.poll(now, f)) {
      log.push_back({now, true, f});
      if (deliver_to_b) b.on_frame(f);
    }
    int fcs = 0;
    while (b.poll(now, f)) {
      log.push_back({now, false, f});
      const bool fc = isotp::pci_type(f.data[0]) == isotp::PciType::flow_control;
      if (fc) ++fcs;
      const bool lost = fc && drop_fc_from_b_after_first && count_b_fcs() > 1;
      if (deliver_to_a && !lost) a.on_frame(f);
    }
    now += kStepUs;
  }
  int count_b_fcs() const {
    return static_cast<int>(std::count_if(log.begin(), log.end(), [](const Logged& l) {
      return !l.from_a && isotp::pci_type(l.frame.data[0]) == isotp::PciType::flow_control;
    }));
  }
  // Steps until A's send ended (or the limit).
  void run_send(hal::Micros limit_us = 10'000'000) {
    const hal::Micros end = now + limit_us;
    while (a.sending() && now < end) step();
    for (int i = 0; i < 3; ++i) step();  // the last frames' effects
  }
  std::vector<Logged> frames(bool from_a, isotp::PciType t) const {
    std::vector<Logged> out;
    for (const Logged& l : log) {
      if (l.from_a == from_a && isotp::pci_type(l.frame.data[0]) == t) out.push_back(l);
    }
    return out;
  }
};

// ---- Round trips ----

struct Case {
  bool fd;
  std::uint8_t tx_dl;
  bool padding;
};

class RoundTrip : public ::testing::TestWithParam<Case> {};

TEST_P(RoundTrip, EverySizeClassArrivesWholeInValidFrames) {
  const Case p = GetParam();
  for (std::size_t n : {1, 6, 7, 8, 9, 11, 12, 61, 62, 63, 64, 100, 4095, 4096, 5000, 8192}) {
    SCOPED_TRACE(::testing::Message() << "size " << n);
    IsoTpConfig ca = host_side(p.fd, p.tx_dl);
    IsoTpConfig cb = app_side(p.fd, p.tx_dl);
    ca.padding = cb.padding = p.padding;
    Loop<> loop(ca, cb);
    const auto msg = pattern(n, static_cast<unsigned>(n));
    ASSERT_EQ(loop.a.start_send(msg), IsoTpStartError::ok);
    loop.run_send();
    ASSERT_EQ(loop.a.tx_state(), IsoTpTxState::done) << static_cast<int>(loop.a.tx_error());
    ASSERT_EQ(loop.b.rx_state(), IsoTpRxState::complete);
    const auto got = loop.b.message();
    ASSERT_TRUE(std::equal(got.begin(), got.end(), msg.begin(), msg.end()));
    EXPECT_EQ(loop.a.tx_bytes(), n);
    EXPECT_EQ(loop.b.counters().ignored, 0u);
    EXPECT_EQ(loop.a.counters().ignored, 0u);

    // Frame count: one SF, or FF + CFs with the FF's and the CFs' room, and one FC.
    const std::size_t sf_room = p.tx_dl <= 8 ? 7 : p.tx_dl - 2u;
    const std::size_t ff_room = p.tx_dl - (n > 4095 ? 6u : 2u);
    const std::size_t cfs = n <= sf_room ? 0 : (n - ff_room + p.tx_dl - 2u) / (p.tx_dl - 1u);
    EXPECT_EQ(loop.frames(false, isotp::PciType::flow_control).size(), n <= sf_room ? 0u : 1u);
    EXPECT_EQ(loop.frames(true, isotp::PciType::consecutive).size(), cfs);
    for (const Logged& l : loop.log) {
      ASSERT_TRUE(hal::is_valid(l.frame));
      EXPECT_EQ(l.frame.fd, p.fd);
      if (p.padding) {
        EXPECT_GE(l.frame.length, 8);
      }
      if (!p.fd) {
        EXPECT_LE(l.frame.length, 8);
      }
      if (l.from_a && isotp::pci_type(l.frame.data[0]) == isotp::PciType::first) {
        EXPECT_EQ(l.frame.length, p.tx_dl);
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Links, RoundTrip,
                         ::testing::Values(Case{false, 8, true}, Case{false, 8, false}, Case{true, 8, true},
                                           Case{true, 12, false}, Case{true, 20, true}, Case{true, 64, true},
                                           Case{true, 64, false}),
                         [](const ::testing::TestParamInfo<Case>& i) {
                           return std::string(i.param.fd ? "fd" : "classic") + std::to_string(i.param.tx_dl) +
                                  (i.param.padding ? "_padded" : "_unpadded");
                         });

TEST(IsoTp, StartRefusesEmptyBusyAndBadConfig) {
  IsoTpEndpoint<64> a(host_side(false));
  EXPECT_EQ(a.start_send({}), IsoTpStartError::empty);
  const auto msg = pattern(20);
  ASSERT_EQ(a.start_send(msg), IsoTpStartError::ok);
  EXPECT_EQ(a.start_send(msg), IsoTpStartError::busy);
  IsoTpEndpoint<64> classic64(host_side(false, 64));
  EXPECT_EQ(classic64.start_send(msg), IsoTpStartError::bad_config);
  IsoTpEndpoint<64> fd10(host_side(true, 10));  // not an FD length
  EXPECT_EQ(fd10.start_send(msg), IsoTpStartError::bad_config);
  IsoTpConfig same = host_side(true, 64);
  same.rx_id = same.tx_id;
  EXPECT_FALSE(is_valid(same));
  EXPECT_TRUE(is_valid(host_side(true, 64)));
}

TEST(IsoTp, StartRefusesMoreThanFfDlCanSay) {
  if constexpr (sizeof(std::size_t) > sizeof(std::uint32_t)) {
    IsoTpEndpoint<64> a(host_side(true, 64));
    const std::uint8_t byte = 0;
    // Never read: the length is refused first.
    const std::span<const std::uint8_t> huge(&byte, std::size_t{1} << 32);
    EXPECT_EQ(a.start_send(huge), IsoTpStartError::too_long);
  }
}

// ---- Byte layouts (ISO 15765-2, 9.6) ----

TEST(IsoTp, ClassicLayoutIsIso15765) {
  Loop<> loop(host_side(false), app_side(false));
  const auto msg = pattern(20);
  ASSERT_EQ(loop.a.start_send(msg), IsoTpStartError::ok);
  loop.run_send();
  ASSERT_EQ(loop.log.size(), 4u);
  const auto& ff = loop.log[0].frame;
  EXPECT_EQ(ff.id, 0x6A0u);
  EXPECT_EQ(ff.length, 8);
  EXPECT_EQ(ff.data[0], 0x10);
  EXPECT_EQ(ff.data[1], 20);
  EXPECT_TRUE(std::equal(&ff.data[2], &ff.data[8], msg.begin()));
  const auto& fc = loop.log[1].frame;
  EXPECT_EQ(fc.id, 0x6A1u);
  EXPECT_EQ(fc.length, 8);
  const std::uint8_t fc_bytes[] = {0x30, 0x00, 0x00, 0xCC, 0xCC, 0xCC, 0xCC, 0xCC};
  EXPECT_TRUE(std::equal(std::begin(fc_bytes), std::end(fc_bytes), fc.data.begin()));
  const auto& cf1 = loop.log[2].frame;
  EXPECT_EQ(cf1.data[0], 0x21);
  EXPECT_TRUE(std::equal(&cf1.data[1], &cf1.data[8], msg.begin() + 6));
  const auto& cf2 = loop.log[3].frame;
  EXPECT_EQ(cf2.data[0], 0x22);
  EXPECT_EQ(cf2.length, 8);
  EXPECT_TRUE(std::equal(&cf2.data[1], &cf2.data[8], msg.begin() + 13));

  // A single frame, unpadded: [0x0 | SF_DL] data, CAN_DL 1 + SF_DL.
  IsoTpConfig c = host_side(false);
  c.padding = false;
  IsoTpEndpoint<8> a(c);
  ASSERT_EQ(a.start_send(std::span(msg).first(3)), IsoTpStartError::ok);
  hal::CanFrame sf;
  ASSERT_TRUE(a.poll(0, sf));
  EXPECT_EQ(sf.length, 4);
  EXPECT_EQ(sf.data[0], 0x03);
  EXPECT_EQ(a.tx_state(), IsoTpTxState::done);
  EXPECT_FALSE(a.poll(0, sf));
}

TEST(IsoTp, FdEscapesForLongSingleFramesAndLongMessages) {
  IsoTpConfig c = host_side(true, 64);
  c.padding = false;
  {
    IsoTpEndpoint<8> a(c);
    const auto msg = pattern(20);
    ASSERT_EQ(a.start_send(msg), IsoTpStartError::ok);
    hal::CanFrame sf;
    ASSERT_TRUE(a.poll(0, sf));
    EXPECT_TRUE(sf.fd);
    EXPECT_EQ(sf.length, 24);  // 22 bytes rounded up to an FD length
    EXPECT_EQ(sf.data[0], 0x00);
    EXPECT_EQ(sf.data[1], 20);
    EXPECT_TRUE(std::equal(&sf.data[2], &sf.data[22], msg.begin()));
    EXPECT_EQ(sf.data[22], 0xCC);
  }
  {
    IsoTpEndpoint<8> a(c);
    const auto msg = pattern(7);  // fits a classic-length SF: no escape
    ASSERT_EQ(a.start_send(msg), IsoTpStartError::ok);
    hal::CanFrame sf;
    ASSERT_TRUE(a.poll(0, sf));
    EXPECT_EQ(sf.length, 8);
    EXPECT_EQ(sf.data[0], 0x07);
  }
  {
    IsoTpEndpoint<8> a(c);
    const auto msg = pattern(5000);  // 0x1388: FF_DL escape, 32 bits big-endian
    ASSERT_EQ(a.start_send(msg), IsoTpStartError::ok);
    hal::CanFrame ff;
    ASSERT_TRUE(a.poll(0, ff));
    EXPECT_EQ(ff.length, 64);
    const std::uint8_t pci[] = {0x10, 0x00, 0x00, 0x00, 0x13, 0x88};
    EXPECT_TRUE(std::equal(std::begin(pci), std::end(pci), ff.data.begin()));
    EXPECT_TRUE(std::equal(&ff.data[6], &ff.data[64], msg.begin()));
  }
  {
    IsoTpEndpoint<8> a(c);
    const auto msg = pattern(4095);  // the largest 12-bit FF_DL
    ASSERT_EQ(a.start_send(msg), IsoTpStartError::ok);
    hal::CanFrame ff;
    ASSERT_TRUE(a.poll(0, ff));
    EXPECT_EQ(ff.data[0], 0x1F);
    EXPECT_EQ(ff.data[1], 0xFF);
  }
}

// ---- Block size and STmin ----

TEST(IsoTp, StMinEncoding) {
  EXPECT_EQ(st_min_us(0x00), 0u);
  EXPECT_EQ(st_min_us(0x01), 1000u);
  EXPECT_EQ(st_min_us(0x7F), 127'000u);
  EXPECT_EQ(st_min_us(0xF1), 100u);
  EXPECT_EQ(st_min_us(0xF9), 900u);
  for (const int reserved : {0x80, 0xA0, 0xF0, 0xFA, 0xFF}) EXPECT_EQ(st_min_us(static_cast<std::uint8_t>(reserved)), 127'000u);
  EXPECT_EQ(st_min_raw(0), 0x00);
  EXPECT_EQ(st_min_raw(100), 0xF1);
  EXPECT_EQ(st_min_raw(150), 0xF2);  // rounded up
  EXPECT_EQ(st_min_raw(900), 0xF9);
  EXPECT_EQ(st_min_raw(901), 0x01);
  EXPECT_EQ(st_min_raw(5000), 0x05);
  EXPECT_EQ(st_min_raw(500'000), 0x7F);
}

struct Timing {
  std::uint8_t block_size;
  std::uint8_t st_min;
  std::uint32_t local_gap_us;
};

class BlockAndStMin : public ::testing::TestWithParam<Timing> {};

TEST_P(BlockAndStMin, SenderHonoursTheReceiversFlowControl) {
  const Timing t = GetParam();
  IsoTpConfig ca = host_side(false);
  ca.min_cf_gap_us = t.local_gap_us;
  IsoTpConfig cb = app_side(false);
  cb.block_size = t.block_size;
  cb.st_min = t.st_min;
  Loop<> loop(ca, cb);
  const auto msg = pattern(300);  // FF + 42 CFs
  ASSERT_EQ(loop.a.start_send(msg), IsoTpStartError::ok);
  loop.run_send();
  ASSERT_EQ(loop.a.tx_state(), IsoTpTxState::done);
  ASSERT_TRUE(std::equal(loop.b.message().begin(), loop.b.message().end(), msg.begin(), msg.end()));

  const std::size_t cfs = 42;
  const std::size_t fcs = t.block_size == 0 ? 1 : 1 + (cfs - 1) / t.block_size;
  EXPECT_EQ(loop.frames(false, isotp::PciType::flow_control).size(), fcs);
  for (const Logged& fc : loop.frames(false, isotp::PciType::flow_control)) {
    EXPECT_EQ(fc.frame.data[0], 0x30);
    EXPECT_EQ(fc.frame.data[1], t.block_size);
    EXPECT_EQ(fc.frame.data[2], t.st_min);
  }
  // Between two CFs of one block at least the gap; the first CF of a block follows its FC.
  const hal::Micros gap = std::max(st_min_us(t.st_min), t.local_gap_us);
  hal::Micros last_cf = 0;
  bool after_fc = true;
  std::size_t in_block = 0;
  hal::Micros min_gap = ~hal::Micros{0};
  for (const Logged& l : loop.log) {
    const auto type = isotp::pci_type(l.frame.data[0]);
    if (type == isotp::PciType::flow_control) {
      after_fc = true;
      in_block = 0;
    } else if (type == isotp::PciType::consecutive) {
      if (!after_fc) min_gap = std::min(min_gap, l.at_us - last_cf);
      after_fc = false;
      last_cf = l.at_us;
      ++in_block;
      if (t.block_size != 0) {
        EXPECT_LE(in_block, t.block_size);
      }
    }
  }
  if (t.block_size == 1) return;  // one CF per block: no gap between two of them
  EXPECT_GE(min_gap, gap);
  // With the clock's 100 µs step the gaps come out exact (the sender is never late).
  if (gap > 0 && gap % kStepUs == 0) {
    EXPECT_EQ(min_gap, gap);
  }
}

INSTANTIATE_TEST_SUITE_P(Timings, BlockAndStMin,
                         ::testing::Values(Timing{0, 0, 0}, Timing{4, 0x05, 0}, Timing{1, 0xF3, 0},
                                           Timing{8, 0xF9, 0}, Timing{15, 0x00, 700}, Timing{0, 0xF1, 2000},
                                           Timing{16, 0x02, 0}));

// ---- Timeouts ----

TEST(IsoTp, NoFlowControlEndsTheSendAfterNBs) {
  IsoTpConfig ca = host_side(false);
  ca.n_bs_us = 50'000;
  Loop<> loop(ca, app_side(false));
  loop.deliver_to_b = false;
  const auto payload = pattern(100);  // outlives the send: the endpoint reads from it
  ASSERT_EQ(loop.a.start_send(payload), IsoTpStartError::ok);
  loop.step();  // the FF at t = 0
  while (loop.now < 50'000) {
    ASSERT_TRUE(loop.a.sending()) << "at " << loop.now;
    loop.step();
  }
  loop.step();
  EXPECT_EQ(loop.a.tx_state(), IsoTpTxState::failed);
  EXPECT_EQ(loop.a.tx_error(), IsoTpError::timeout_bs);
  EXPECT_EQ(loop.a.counters().tx_failed, 1u);
}

TEST(IsoTp, LostFlowControlAfterABlockEndsTheSendAfterNBs) {
  IsoTpConfig ca = host_side(false);
  ca.n_bs_us = 30'000;
  IsoTpConfig cb = app_side(false);
  cb.block_size = 2;
  cb.n_cr_us = 80'000;
  Loop<> loop(ca, cb);
  loop.drop_fc_from_b_after_first = true;
  const auto payload = pattern(100);  // outlives the send: the endpoint reads from it
  ASSERT_EQ(loop.a.start_send(payload), IsoTpStartError::ok);
  loop.run_send(1'000'000);
  EXPECT_EQ(loop.a.tx_error(), IsoTpError::timeout_bs);
  EXPECT_EQ(loop.frames(true, isotp::PciType::consecutive).size(), 2u);
  // B then waits N_Cr for a CF that does not come.
  for (int i = 0; i < 1000; ++i) loop.step();
  EXPECT_EQ(loop.b.rx_error(), IsoTpError::timeout_cr);
  EXPECT_EQ(loop.b.rx_state(), IsoTpRxState::idle);
}

TEST(IsoTp, MissingConsecutiveFrameEndsTheReceptionAfterNCr) {
  IsoTpConfig cb = app_side(false);
  cb.n_cr_us = 20'000;
  IsoTpEndpoint<64> b(cb);
  hal::CanFrame ff;
  ff.id = id::kIsoTpHostToApp;
  ff.length = 8;
  ff.data = {0x10, 20, 1, 2, 3, 4, 5, 6};
  b.on_frame(ff);
  EXPECT_EQ(b.rx_state(), IsoTpRxState::receiving);
  EXPECT_EQ(b.rx_expected(), 20u);
  hal::CanFrame out;
  ASSERT_TRUE(b.poll(1000, out));  // FC at t = 1 ms: N_Cr from here
  EXPECT_EQ(out.data[0], 0x30);
  EXPECT_FALSE(b.poll(20'999, out));
  EXPECT_EQ(b.rx_state(), IsoTpRxState::receiving);
  EXPECT_FALSE(b.poll(21'000, out));
  EXPECT_EQ(b.rx_state(), IsoTpRxState::idle);
  EXPECT_EQ(b.rx_error(), IsoTpError::timeout_cr);
  EXPECT_EQ(b.counters().rx_failed, 1u);
}

// ---- WAIT ----

TEST(IsoTp, NotReadyReceiverSendsWaitsThenContinues) {
  IsoTpConfig cb = app_side(true, 64);
  cb.wait_period_us = 10'000;
  Loop<> loop(host_side(true, 64), cb);
  loop.b.set_receive_ready(false);
  const auto msg = pattern(1000);
  ASSERT_EQ(loop.a.start_send(msg), IsoTpStartError::ok);
  while (loop.now < 35'000) loop.step();  // WAITs at 0, 10, 20, 30 ms
  EXPECT_EQ(loop.b.counters().wait_sent, 4u);
  EXPECT_EQ(loop.a.counters().wait_received, 4u);
  EXPECT_TRUE(loop.a.sending());
  EXPECT_EQ(loop.frames(true, isotp::PciType::consecutive).size(), 0u);
  for (const Logged& w : loop.frames(false, isotp::PciType::flow_control)) EXPECT_EQ(w.frame.data[0], 0x31);
  loop.b.set_receive_ready(true);
  loop.run_send();
  EXPECT_EQ(loop.a.tx_state(), IsoTpTxState::done);
  ASSERT_TRUE(std::equal(loop.b.message().begin(), loop.b.message().end(), msg.begin(), msg.end()));
}

TEST(IsoTp, SenderGivesUpAfterMaxWaitFrames) {
  IsoTpConfig ca = host_side(false);
  ca.max_wait_frames = 3;
  IsoTpConfig cb = app_side(false);
  cb.wait_period_us = 5'000;
  cb.max_wait_frames = 50;
  Loop<> loop(ca, cb);
  loop.b.set_receive_ready(false);
  const auto payload = pattern(100);  // outlives the send: the endpoint reads from it
  ASSERT_EQ(loop.a.start_send(payload), IsoTpStartError::ok);
  loop.run_send();
  EXPECT_EQ(loop.a.tx_error(), IsoTpError::wait_limit);
  EXPECT_EQ(loop.a.counters().wait_received, 4u);  // the fourth is one too many
}

TEST(IsoTp, ReceiverGivesUpAfterMaxWaitFrames) {
  IsoTpConfig ca = host_side(false);
  ca.n_bs_us = 40'000;
  IsoTpConfig cb = app_side(false);
  cb.wait_period_us = 5'000;
  cb.max_wait_frames = 2;
  Loop<> loop(ca, cb);
  loop.b.set_receive_ready(false);
  const auto payload = pattern(100);  // outlives the send: the endpoint reads from it
  ASSERT_EQ(loop.a.start_send(payload), IsoTpStartError::ok);
  loop.run_send();
  EXPECT_EQ(loop.b.counters().wait_sent, 2u);
  EXPECT_EQ(loop.b.rx_error(), IsoTpError::wait_limit);
  EXPECT_EQ(loop.b.rx_state(), IsoTpRxState::idle);
  EXPECT_EQ(loop.a.tx_error(), IsoTpError::timeout_bs);  // no FC after the last WAIT
}

TEST(IsoTp, HeldMessageMakesTheNextFirstFrameWait) {
  IsoTpConfig cb = app_side(false);
  cb.wait_period_us = 10'000;
  Loop<> loop(host_side(false), cb);
  const auto first = pattern(50, 1);
  const auto second = pattern(60, 2);
  ASSERT_EQ(loop.a.start_send(first), IsoTpStartError::ok);
  loop.run_send();
  ASSERT_EQ(loop.b.rx_state(), IsoTpRxState::complete);
  ASSERT_EQ(loop.a.start_send(second), IsoTpStartError::ok);
  while (loop.now < 25'000) loop.step();
  EXPECT_EQ(loop.b.counters().wait_sent, 3u);
  ASSERT_TRUE(std::equal(loop.b.message().begin(), loop.b.message().end(), first.begin(), first.end()));
  loop.b.release_message();
  loop.run_send();
  EXPECT_EQ(loop.a.tx_state(), IsoTpTxState::done);
  ASSERT_EQ(loop.b.rx_state(), IsoTpRxState::complete);
  ASSERT_TRUE(std::equal(loop.b.message().begin(), loop.b.message().end(), second.begin(), second.end()));

  // A single frame while a message is held is dropped, the held one kept.
  loop.b.release_message();
  ASSERT_EQ(loop.a.start_send(std::span(first).first(5)), IsoTpStartError::ok);
  loop.run_send();
  ASSERT_EQ(loop.a.start_send(std::span(second).first(5)), IsoTpStartError::ok);
  loop.run_send();
  EXPECT_EQ(loop.b.rx_error(), IsoTpError::message_dropped);
  ASSERT_TRUE(std::equal(loop.b.message().begin(), loop.b.message().end(), first.begin(), first.begin() + 5));
}

// ---- Overflow ----

TEST(IsoTp, MessageAboveTheReceiversCapacityIsRefusedWithOverflow) {
  Loop<kCapacity, 100> loop(host_side(false), app_side(false));
  const auto payload = pattern(101);  // outlives the send: the endpoint reads from it
  ASSERT_EQ(loop.a.start_send(payload), IsoTpStartError::ok);
  loop.run_send();
  EXPECT_EQ(loop.a.tx_state(), IsoTpTxState::failed);
  EXPECT_EQ(loop.a.tx_error(), IsoTpError::overflow);
  EXPECT_EQ(loop.b.rx_error(), IsoTpError::too_large);
  const auto fcs = loop.frames(false, isotp::PciType::flow_control);
  ASSERT_EQ(fcs.size(), 1u);
  EXPECT_EQ(fcs[0].frame.data[0], 0x32);
  EXPECT_EQ(loop.frames(true, isotp::PciType::consecutive).size(), 0u);
  // Exactly the capacity fits.
  const auto fits = pattern(100);
  ASSERT_EQ(loop.a.start_send(fits), IsoTpStartError::ok);
  loop.run_send();
  EXPECT_EQ(loop.a.tx_state(), IsoTpTxState::done);
  ASSERT_TRUE(std::equal(loop.b.message().begin(), loop.b.message().end(), fits.begin(), fits.end()));
}

TEST(IsoTp, SingleFrameAboveTheCapacityIsDropped) {
  Loop<kCapacity, 20> loop(host_side(true, 64), app_side(true, 64));
  const auto payload = pattern(30);  // outlives the send: the endpoint reads from it
  ASSERT_EQ(loop.a.start_send(payload), IsoTpStartError::ok);
  loop.run_send();
  EXPECT_EQ(loop.a.tx_state(), IsoTpTxState::done);  // an SF asks for no answer
  EXPECT_EQ(loop.b.rx_error(), IsoTpError::too_large);
  EXPECT_EQ(loop.b.rx_state(), IsoTpRxState::idle);
}

// ---- Sequence numbers ----

TEST(IsoTp, SequenceNumberWrapsAfterFifteen) {
  Loop<> loop(host_side(false), app_side(false));
  const auto msg = pattern(6 + 7 * 40);
  ASSERT_EQ(loop.a.start_send(msg), IsoTpStartError::ok);
  loop.run_send();
  ASSERT_EQ(loop.a.tx_state(), IsoTpTxState::done);
  const auto cfs = loop.frames(true, isotp::PciType::consecutive);
  ASSERT_EQ(cfs.size(), 40u);
  for (std::size_t i = 0; i < cfs.size(); ++i) EXPECT_EQ(cfs[i].frame.data[0] & 0x0F, (i + 1) % 16) << i;
  ASSERT_TRUE(std::equal(loop.b.message().begin(), loop.b.message().end(), msg.begin(), msg.end()));
}

hal::CanFrame to_app(std::initializer_list<std::uint8_t> bytes) {
  hal::CanFrame f;
  f.id = id::kIsoTpHostToApp;
  f.length = static_cast<std::uint8_t>(bytes.size());
  std::copy(bytes.begin(), bytes.end(), f.data.begin());
  return f;
}

TEST(IsoTp, WrongSequenceNumberEndsTheReception) {
  IsoTpEndpoint<64> b(app_side(false));
  hal::CanFrame out;
  b.on_frame(to_app({0x10, 20, 0, 1, 2, 3, 4, 5}));
  ASSERT_TRUE(b.poll(0, out));
  b.on_frame(to_app({0x21, 6, 7, 8, 9, 10, 11, 12}));
  b.on_frame(to_app({0x23, 13, 14, 15, 16, 17, 18, 19}));  // 2 expected
  EXPECT_EQ(b.rx_error(), IsoTpError::wrong_sequence);
  EXPECT_EQ(b.rx_state(), IsoTpRxState::idle);
  b.on_frame(to_app({0x22, 13, 14, 15, 16, 17, 18, 19}));  // too late: no reception now
  EXPECT_EQ(b.rx_state(), IsoTpRxState::idle);
  EXPECT_EQ(b.counters().ignored, 1u);
}

// ---- Unexpected and malformed frames (ISO 15765-2, 9.8.3) ----

TEST(IsoTp, NewFramesDuringAReceptionReplaceIt) {
  IsoTpEndpoint<64> b(app_side(false));
  hal::CanFrame out;
  b.on_frame(to_app({0x10, 20, 0, 1, 2, 3, 4, 5}));
  ASSERT_TRUE(b.poll(0, out));
  b.on_frame(to_app({0x03, 0xA, 0xB, 0xC}));  // SF: ends the reception, is the message
  EXPECT_EQ(b.rx_error(), IsoTpError::unexpected_frame);
  ASSERT_EQ(b.rx_state(), IsoTpRxState::complete);
  ASSERT_EQ(b.message().size(), 3u);
  EXPECT_EQ(b.message()[2], 0xC);
  b.release_message();

  b.on_frame(to_app({0x10, 20, 0, 1, 2, 3, 4, 5}));
  ASSERT_TRUE(b.poll(0, out));
  b.on_frame(to_app({0x21, 6, 7, 8, 9, 10, 11, 12}));
  b.on_frame(to_app({0x10, 9, 100, 101, 102, 103, 104, 105}));  // FF: starts over
  EXPECT_EQ(b.counters().rx_failed, 2u);
  EXPECT_EQ(b.rx_expected(), 9u);
  ASSERT_TRUE(b.poll(0, out));
  EXPECT_EQ(out.data[0], 0x30);
  b.on_frame(to_app({0x21, 106, 107}));  // one byte short of the last CF's share: ignored
  EXPECT_EQ(b.rx_state(), IsoTpRxState::receiving);
  b.on_frame(to_app({0x21, 106, 107, 108}));
  ASSERT_EQ(b.rx_state(), IsoTpRxState::complete);
  const std::uint8_t want[] = {100, 101, 102, 103, 104, 105, 106, 107, 108};
  EXPECT_TRUE(std::equal(b.message().begin(), b.message().end(), std::begin(want), std::end(want)));
}

TEST(IsoTp, FramesIsoSaysToIgnoreAreIgnored) {
  IsoTpEndpoint<64> b(app_side(false));
  hal::CanFrame out;
  const std::uint32_t before_failed = b.counters().rx_failed;
  b.on_frame(to_app({0x21, 1, 2, 3, 4, 5, 6, 7}));        // CF, nothing awaited
  b.on_frame(to_app({0x30, 0, 0}));                        // FC, nothing sent
  b.on_frame(to_app({0x40, 1, 2}));                        // reserved PCI type
  b.on_frame(to_app({0x00, 1, 2}));                        // SF_DL 0 on a classic frame
  b.on_frame(to_app({0x05, 1, 2}));                        // SF_DL above the frame
  b.on_frame(to_app({0x10, 20, 1, 2, 3, 4}));              // FF shorter than 8
  b.on_frame(to_app({0x10, 5, 1, 2, 3, 4, 5, 6}));         // FF_DL that fits an SF
  b.on_frame(to_app({0x10, 0, 0, 0, 0x0F, 0xFF, 1, 2}));   // escape for FF_DL ≤ 4095
  EXPECT_EQ(b.counters().ignored, 8u);
  EXPECT_EQ(b.counters().rx_failed, before_failed);
  EXPECT_EQ(b.rx_state(), IsoTpRxState::idle);
  EXPECT_FALSE(b.poll(0, out));  // and none is answered
  hal::CanFrame fd = to_app({0x01, 1});
  fd.fd = true;
  b.on_frame(fd);  // an FD frame on a classic link
  EXPECT_EQ(b.counters().ignored, 9u);
  hal::CanFrame other = to_app({0x01, 1});
  other.id = 0x123;
  b.on_frame(other);  // not our id: not even counted
  EXPECT_EQ(b.counters().ignored, 9u);
  EXPECT_EQ(b.rx_state(), IsoTpRxState::idle);
}

TEST(IsoTp, ReservedFlowStatusEndsTheSend) {
  IsoTpEndpoint<64> a(host_side(false));
  const auto payload = pattern(30);  // outlives the send: the endpoint reads from it
  ASSERT_EQ(a.start_send(payload), IsoTpStartError::ok);
  hal::CanFrame out;
  ASSERT_TRUE(a.poll(0, out));
  hal::CanFrame fc;
  fc.id = id::kIsoTpAppToHost;
  fc.length = 3;
  fc.data[0] = 0x33;
  a.on_frame(fc);
  EXPECT_EQ(a.tx_error(), IsoTpError::invalid_flow_status);
  EXPECT_FALSE(a.poll(0, out));
}

TEST(IsoTp, FlowControlDuringConsecutiveFramesIsIgnored) {
  IsoTpEndpoint<64> a(host_side(false));
  const auto payload = pattern(100);  // outlives the send: the endpoint reads from it
  ASSERT_EQ(a.start_send(payload), IsoTpStartError::ok);
  hal::CanFrame out;
  ASSERT_TRUE(a.poll(0, out));
  hal::CanFrame fc;
  fc.id = id::kIsoTpAppToHost;
  fc.length = 3;
  fc.data = {0x30, 0, 0x7F};  // STmin 127 ms
  a.on_frame(fc);
  ASSERT_TRUE(a.poll(0, out));  // first CF at once
  fc.data = {0x32, 0, 0};       // an OVFLW now is not awaited
  a.on_frame(fc);
  EXPECT_TRUE(a.sending());
  EXPECT_EQ(a.counters().ignored, 1u);
  EXPECT_FALSE(a.poll(126'999, out));
  EXPECT_TRUE(a.poll(127'000, out));
}

TEST(IsoTp, BothDirectionsAtOnce) {
  IsoTpConfig ca = host_side(true, 64);
  IsoTpConfig cb = app_side(true, 64);
  ca.block_size = 3;
  cb.block_size = 5;
  cb.st_min = 0xF2;
  Loop<> loop(ca, cb);
  const auto up = pattern(3000, 3);
  const auto down = pattern(2000, 4);
  ASSERT_EQ(loop.a.start_send(up), IsoTpStartError::ok);
  ASSERT_EQ(loop.b.start_send(down), IsoTpStartError::ok);
  for (int i = 0; i < 10'000 && (loop.a.sending() || loop.b.sending()); ++i) loop.step();
  EXPECT_EQ(loop.a.tx_state(), IsoTpTxState::done);
  EXPECT_EQ(loop.b.tx_state(), IsoTpTxState::done);
  ASSERT_TRUE(std::equal(loop.b.message().begin(), loop.b.message().end(), up.begin(), up.end()));
  ASSERT_TRUE(std::equal(loop.a.message().begin(), loop.a.message().end(), down.begin(), down.end()));
}

TEST(IsoTp, CancelStopsSending) {
  IsoTpConfig cb = app_side(false);
  cb.st_min = 0x05;
  Loop<> loop(host_side(false), cb);
  const auto payload = pattern(100);  // outlives the send: the endpoint reads from it
  ASSERT_EQ(loop.a.start_send(payload), IsoTpStartError::ok);
  loop.step();
  loop.step();
  loop.a.cancel_send();
  const std::size_t frames = loop.log.size();
  ASSERT_EQ(loop.frames(true, isotp::PciType::consecutive).size(), 1u);
  for (int i = 0; i < 100; ++i) loop.step();
  EXPECT_EQ(loop.log.size(), frames);
  EXPECT_EQ(loop.a.tx_state(), IsoTpTxState::failed);
}

TEST(IsoTp, NextDueIsWhenPollHasWork) {
  IsoTpConfig ca = host_side(false);
  ca.n_bs_us = 40'000;
  IsoTpConfig cb = app_side(false);
  cb.st_min = 0x03;  // 3 ms
  cb.block_size = 2;
  cb.n_cr_us = 70'000;
  IsoTpEndpoint<256> a(ca);
  IsoTpEndpoint<256> b(cb);
  EXPECT_EQ(a.next_due_us(), IsoTpLink::kNothingDue);
  const auto payload = pattern(100);  // outlives the send: the endpoint reads from it
  ASSERT_EQ(a.start_send(payload), IsoTpStartError::ok);
  EXPECT_EQ(a.next_due_us(), 0u);  // the FF, now
  hal::CanFrame f;
  ASSERT_TRUE(a.poll(1000, f));
  EXPECT_EQ(a.next_due_us(), 41'000u);  // N_Bs
  b.on_frame(f);
  EXPECT_EQ(b.next_due_us(), 0u);  // its FC
  ASSERT_TRUE(b.poll(2000, f));
  EXPECT_EQ(b.next_due_us(), 72'000u);  // N_Cr
  a.on_frame(f);
  EXPECT_EQ(a.next_due_us(), 0u);  // the first CF at once
  ASSERT_TRUE(a.poll(2000, f));
  b.on_frame(f);
  EXPECT_EQ(a.next_due_us(), 5000u);  // STmin after it
  EXPECT_FALSE(a.poll(4999, f));
  ASSERT_TRUE(a.poll(5000, f));
  b.on_frame(f);  // the block's second CF: b owes an FC
  EXPECT_EQ(a.next_due_us(), 45'000u);  // N_Bs from that CF
  EXPECT_EQ(b.next_due_us(), 0u);
}

// A port that sends some frames 150 µs after poll handed them out (a full queue, a
// process preempted between its clock and its send: tests/vm/isotp_peer.cpp on a loaded
// machine). With the transmit confirmation STmin counts from when a CF left, and the
// CFs leave at least STmin apart; without it STmin counts from poll, and a CF that left
// late is followed too soon. N_Cr, likewise, runs from the FC's confirmation.
TEST(IsoTp, TimersCountFromTheTransmitConfirmation) {
  constexpr hal::Micros kLateUs = 150;
  for (const bool confirm : {true, false}) {
    SCOPED_TRACE(confirm ? "confirmed" : "not confirmed");
    IsoTpConfig cb = app_side(false);
    cb.st_min = 0xF5;  // 500 µs
    cb.n_cr_us = 10'000;
    IsoTpEndpoint<256> a(host_side(false));
    IsoTpEndpoint<256> b(cb);
    const auto payload = pattern(100);  // FF + 14 CFs
    ASSERT_EQ(a.start_send(payload), IsoTpStartError::ok);
    hal::CanFrame f;
    std::vector<hal::Micros> cf_left;
    for (hal::Micros now = 0; a.sending() && now < 100'000; now += 10) {
      if (a.poll(now, f)) {
        if (cf_left.size() % 2 == 0) now += kLateUs;  // every other CF: preempted before the send
        if (confirm) a.confirm_sent(now);
        if (isotp::pci_type(f.data[0]) == isotp::PciType::consecutive) cf_left.push_back(now);
        b.on_frame(f);
      }
      if (b.poll(now, f)) a.on_frame(f);
    }
    ASSERT_EQ(a.tx_state(), IsoTpTxState::done);
    ASSERT_EQ(cf_left.size(), 14u);
    hal::Micros min_gap = ~hal::Micros{0};
    for (std::size_t i = 1; i < cf_left.size(); ++i) min_gap = std::min(min_gap, cf_left[i] - cf_left[i - 1]);
    EXPECT_EQ(min_gap, confirm ? 500u : 500u - kLateUs);

    IsoTpEndpoint<256> c(cb);
    IsoTpEndpoint<256> d(host_side(false));
    ASSERT_EQ(d.start_send(payload), IsoTpStartError::ok);
    ASSERT_TRUE(d.poll(0, f));
    c.on_frame(f);  // the FF: c owes its FC
    ASSERT_TRUE(c.poll(1000, f));
    if (confirm) c.confirm_sent(1000 + kLateUs);
    EXPECT_EQ(c.next_due_us(), 1000 + (confirm ? kLateUs : 0) + cb.n_cr_us);
    // A poll whose clock is behind the confirmation (read before it) sees no time elapsed.
    EXPECT_FALSE(c.poll(1010, f));
    EXPECT_EQ(c.rx_state(), IsoTpRxState::receiving);
    EXPECT_EQ(c.rx_error(), IsoTpError::none);
  }
}

// ---- No heap ----

TEST(IsoTp, NeverAllocates) {
  for (const bool fd : {false, true}) {
    IsoTpConfig cb = app_side(fd, fd ? 64 : 8);
    cb.block_size = 7;
    cb.st_min = 0xF1;
    IsoTpEndpoint<kCapacity> a(host_side(fd, fd ? 64 : 8));
    IsoTpEndpoint<kCapacity> b(cb);
    const auto msg = pattern(5000);
    std::size_t frames = 0;
    test::reset_allocations();
    test::count_allocations(true);
    IsoTpStartError started = a.start_send(msg);
    hal::CanFrame f;
    for (hal::Micros now = 0; now < 2'000'000 && a.sending(); now += kStepUs) {
      while (a.poll(now, f)) {
        b.on_frame(f);
        ++frames;
      }
      while (b.poll(now, f)) {
        a.on_frame(f);
        ++frames;
      }
    }
    test::count_allocations(false);
    EXPECT_EQ(started, IsoTpStartError::ok);
    EXPECT_EQ(test::allocations(), 0) << (fd ? "fd" : "classic");
    EXPECT_EQ(a.tx_state(), IsoTpTxState::done);
    EXPECT_GT(frames, 80u);
    ASSERT_TRUE(std::equal(b.message().begin(), b.message().end(), msg.begin(), msg.end()));
  }
}

}  // namespace
}  // namespace pvg::can
