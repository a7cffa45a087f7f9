// The simulated bus: frame timing from the bit timing, arbitration, fault confinement,
// bus load and each fault-injection class, all in simulated time.
#include <gtest/gtest.h>

#include <vector>

#include "pvg/can/profile.hpp"
#include "pvg/target_host/sim_bus.hpp"

namespace pvg::target_host {
namespace {

hal::CanFrame classic(std::uint32_t id, std::uint8_t len, std::uint8_t fill = 0) {
  hal::CanFrame f = can::classic_frame(id, len);
  for (std::size_t i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(fill + i);
  return f;
}

std::vector<hal::CanFrame> drain(SimCanPort& p) {
  std::vector<hal::CanFrame> out;
  hal::CanFrame f;
  while (p.receive(f)) out.push_back(f);
  return out;
}

TEST(SimBus, ClassicFrameArrivesAfterItsWorstCaseDuration) {
  SimBus bus(SimBusConfig{{1'000'000, 5'000'000}});
  SimCanPort& a = bus.attach("a");
  SimCanPort& b = bus.attach("b");
  ASSERT_EQ(a.send(classic(0x123, 8)), hal::SendResult::ok);
  bus.advance_to(134'999);  // 135 bits at 1 Mbit/s
  EXPECT_TRUE(drain(b).empty());
  bus.advance_to(135'000);
  const auto got = drain(b);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].id, 0x123u);
  EXPECT_TRUE(drain(a).empty());  // no echo to the sender
}

TEST(SimBus, FdFrameDurationUsesBothBitRates) {
  SimBus bus(SimBusConfig{{1'000'000, 5'000'000}});
  SimCanPort& a = bus.attach("a");
  SimCanPort& b = bus.attach("b");
  std::vector<BusTraceEntry> trace;
  bus.set_monitor([&](const BusTraceEntry& e) { trace.push_back(e); });
  ASSERT_EQ(a.send(can::pvg_frame(can::BusProfile::fd, 0x181, 12)), hal::SendResult::ok);
  bus.advance_to(1'000'000);
  ASSERT_EQ(trace.size(), 1u);
  EXPECT_EQ(trace[0].end_ns - trace[0].start_ns, 63'800u);  // 33 bits at 1 M + 154 bits at 5 M
  EXPECT_EQ(drain(b).size(), 1u);
}

TEST(SimBus, LowestIdentifierWinsAndTransmissionIsNotPreempted) {
  SimBus bus(SimBusConfig{{1'000'000, 1'000'000}});
  SimCanPort& a = bus.attach("a");
  SimCanPort& b = bus.attach("b");
  SimCanPort& c = bus.attach("c");
  SimCanPort& rx = bus.attach("rx");
  ASSERT_EQ(a.send(classic(0x300, 1)), hal::SendResult::ok);
  ASSERT_EQ(b.send(classic(0x100, 1)), hal::SendResult::ok);
  ASSERT_EQ(c.send(classic(0x200, 1)), hal::SendResult::ok);
  bus.advance_to(10'000);  // 0x100 is on the bus
  ASSERT_EQ(a.send(classic(0x050, 1)), hal::SendResult::ok);  // queued behind a's 0x300 (FIFO per port)
  ASSERT_EQ(c.send(classic(0x010, 1)), hal::SendResult::ok);  // queued behind c's 0x200
  bus.advance_to(1'000'000);
  std::vector<std::uint32_t> ids;
  for (const auto& f : drain(rx)) ids.push_back(f.id);
  // 0x100 had the bus; then 0x200 (c's head) beats 0x300; then c's 0x010 beats a's 0x300.
  EXPECT_EQ(ids, (std::vector<std::uint32_t>{0x100, 0x200, 0x010, 0x300, 0x050}));
}

TEST(SimBus, StandardFrameBeatsExtendedWithTheSameBaseId) {
  SimBus bus;
  SimCanPort& a = bus.attach("a");
  SimCanPort& b = bus.attach("b");
  SimCanPort& rx = bus.attach("rx");
  hal::CanFrame ext = classic(0x123u << 18, 0);
  ext.extended = true;
  ASSERT_EQ(a.send(ext), hal::SendResult::ok);
  ASSERT_EQ(b.send(classic(0x123, 0)), hal::SendResult::ok);
  bus.advance_to(1'000'000);
  const auto got = drain(rx);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_FALSE(got[0].extended);
  EXPECT_TRUE(got[1].extended);
}

TEST(SimBus, LoadIsBusyTimeOverTheWindow) {
  SimBus bus(SimBusConfig{{1'000'000, 1'000'000}});
  SimCanPort& a = bus.attach("a");
  bus.attach("b");
  // One 8-byte classic frame (135 µs) every 1 ms for 100 ms: 13.5 %.
  for (int k = 0; k < 100; ++k) {
    bus.advance_to(static_cast<std::uint64_t>(k) * 1'000'000);
    ASSERT_EQ(a.send(classic(0x100, 8)), hal::SendResult::ok);
  }
  bus.advance_to(100'000'000);
  const BusStats s = bus.stats();
  EXPECT_EQ(s.frames, 100u);
  EXPECT_EQ(s.busy_ns, 100u * 135'000u);
  EXPECT_DOUBLE_EQ(s.load(), 0.135);
}

TEST(SimBus, SendRefusalsSayWhy) {
  SimBusConfig cfg;
  cfg.tx_queue_depth = 2;
  SimBus bus(cfg);
  SimCanPort& a = bus.attach("a");
  hal::CanFrame bad = classic(0x123, 8);
  bad.length = 9;
  EXPECT_EQ(a.send(bad), hal::SendResult::invalid_frame);
  a.set_fd_enabled(false);
  EXPECT_EQ(a.send(can::pvg_frame(can::BusProfile::fd, 0x181, 12)), hal::SendResult::fd_not_enabled);
  EXPECT_EQ(a.send(classic(0x1, 0)), hal::SendResult::ok);
  EXPECT_EQ(a.send(classic(0x2, 0)), hal::SendResult::ok);
  EXPECT_EQ(a.send(classic(0x3, 0)), hal::SendResult::queue_full);
  a.force_bus_off();
  EXPECT_EQ(a.error_state(), hal::ErrorState::bus_off);
  EXPECT_EQ(a.send(classic(0x4, 0)), hal::SendResult::bus_off);
}

TEST(SimBus, TransmitErrorsLeadToErrorPassiveThenBusOffThenRecovery) {
  SimBus bus(SimBusConfig{{1'000'000, 1'000'000}});
  SimCanPort& a = bus.attach("a");
  SimCanPort& b = bus.attach("b");
  a.fail_next_transmissions(16);
  ASSERT_EQ(a.send(classic(0x100, 0)), hal::SendResult::ok);
  bus.advance_to(10'000'000);
  // 16 errors × 8 = 128 → error-passive, then the retransmission succeeds (TEC 127).
  EXPECT_EQ(a.tx_error_counter(), 127u);
  EXPECT_EQ(a.error_state(), hal::ErrorState::error_active);
  EXPECT_EQ(drain(b).size(), 1u);
  a.fail_next_transmissions(1);
  ASSERT_EQ(a.send(classic(0x100, 0)), hal::SendResult::ok);
  bus.advance_to(10'000'000 + 80'000);  // one failed attempt: 55 + 23 bits
  EXPECT_EQ(a.tx_error_counter(), 135u);
  EXPECT_EQ(a.error_state(), hal::ErrorState::error_passive);
  bus.advance_to(11'000'000);
  a.fail_next_transmissions(100);
  ASSERT_EQ(a.send(classic(0x100, 0)), hal::SendResult::ok);
  std::uint64_t t = 11'000'000;
  while (a.error_state() != hal::ErrorState::bus_off) {
    t += 1'000;
    bus.advance_to(t);
    ASSERT_LT(t, 20'000'000u);
  }
  EXPECT_EQ(a.pending_tx(), 0u);  // pending frames are dropped at bus-off
  const std::uint64_t off_at = t;
  bus.advance_to(off_at + 1'408'000 - 2'000);  // 128 × 11 bits at 1 Mbit/s = 1408 µs
  EXPECT_EQ(a.error_state(), hal::ErrorState::bus_off);
  bus.advance_to(off_at + 1'408'000);
  EXPECT_EQ(a.error_state(), hal::ErrorState::error_active);
  EXPECT_EQ(a.tx_error_counter(), 0u);
}

class SimBusFaults : public ::testing::Test {
 protected:
  SimBus bus{SimBusConfig{{1'000'000, 1'000'000}}};
  SimCanPort& tx = bus.attach("tx");
  SimCanPort& rx = bus.attach("rx");

  // Sends frames 0x181 with first byte 0, 1, 2, ... one per ms; returns what arrived.
  std::vector<hal::CanFrame> run(int frames, std::uint64_t extra_ns = 0) {
    for (int k = 0; k < frames; ++k) {
      bus.advance_to(static_cast<std::uint64_t>(k) * 1'000'000);
      EXPECT_EQ(tx.send(classic(0x181, 8, static_cast<std::uint8_t>(10 * k))), hal::SendResult::ok);
    }
    bus.advance_to(static_cast<std::uint64_t>(frames) * 1'000'000 + extra_ns);
    return drain(rx);
  }
};

TEST_F(SimBusFaults, Loss) {
  FaultRule r;
  r.kind = FaultClass::loss;
  r.match_id = 0x181;
  r.not_before_ns = 1'500'000;  // the frame of ms 2
  bus.add_fault(r);
  const auto got = run(4);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[1].data[0], 10);
  EXPECT_EQ(got[2].data[0], 30);
  ASSERT_EQ(bus.fault_events().size(), 1u);
  EXPECT_EQ(bus.fault_events()[0].original.data[0], 20);
}

TEST_F(SimBusFaults, Corruption) {
  FaultRule r;
  r.kind = FaultClass::corruption;
  r.match_id = 0x181;
  r.byte = 3;
  r.xor_mask = 0x80;
  bus.add_fault(r);
  const auto got = run(2);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].data[3], 3 ^ 0x80);
  EXPECT_EQ(got[1].data[3], 13);  // one frame only
}

TEST_F(SimBusFaults, RepetitionAndDelay) {
  FaultRule rep;
  rep.kind = FaultClass::repetition;
  rep.match_id = 0x181;
  rep.delay_ns = 200'000;
  bus.add_fault(rep);
  FaultRule del;
  del.kind = FaultClass::delay;
  del.match_id = 0x181;
  del.not_before_ns = 1'500'000;
  del.delay_ns = 2'500'000;  // past the next two frames
  bus.add_fault(del);
  const auto got = run(4, 2'000'000);
  std::vector<int> order;
  for (const auto& f : got) order.push_back(f.data[0]);
  EXPECT_EQ(order, (std::vector<int>{0, 0, 10, 30, 20}));
}

TEST_F(SimBusFaults, WrongSequenceSwapsWithTheNextFrame) {
  FaultRule r;
  r.kind = FaultClass::wrong_sequence;
  r.match_id = 0x181;
  r.not_before_ns = 500'000;
  bus.add_fault(r);
  std::vector<int> order;
  for (const auto& f : run(3)) order.push_back(f.data[0]);
  EXPECT_EQ(order, (std::vector<int>{0, 20, 10}));
}

TEST_F(SimBusFaults, InsertionAndMasqueradeComeFromAnIntruderAndTakeBusTime) {
  FaultRule ins;
  ins.kind = FaultClass::insertion;
  ins.match_id = 0x181;
  ins.frame = classic(0x182, 8, 99);
  bus.add_fault(ins);
  std::vector<BusTraceEntry> trace;
  bus.set_monitor([&](const BusTraceEntry& e) { trace.push_back(e); });
  const auto got = run(2);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[1].id, 0x182u);
  EXPECT_EQ(got[1].data[0], 99);
  ASSERT_EQ(trace.size(), 3u);
  EXPECT_EQ(trace[1].sender, "intruder");
  EXPECT_EQ(trace[1].start_ns, 135'000u);
}

TEST_F(SimBusFaults, AddressingDeliversUnderAnotherIdentifier) {
  FaultRule r;
  r.kind = FaultClass::addressing;
  r.match_id = 0x181;
  r.new_id = 0x183;
  bus.add_fault(r);
  const auto got = run(2);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].id, 0x183u);
  EXPECT_EQ(got[0].data[0], 0);
  EXPECT_EQ(got[1].id, 0x181u);
}

TEST(SimBus, IdenticalRunsGiveIdenticalTraces) {
  const auto once = [] {
    SimBus bus;
    SimCanPort& a = bus.attach("a");
    SimCanPort& b = bus.attach("b");
    bus.attach("c");
    std::vector<std::uint64_t> log;
    bus.set_monitor([&](const BusTraceEntry& e) { log.push_back(e.end_ns * 4096 + e.frame.id); });
    for (int k = 0; k < 200; ++k) {
      bus.advance_to(static_cast<std::uint64_t>(k) * 37'000);
      (void)a.send(classic(static_cast<std::uint32_t>(0x100 + (k * 7) % 50), static_cast<std::uint8_t>(k % 9)));
      if (k % 3 == 0) (void)b.send(can::pvg_frame(can::BusProfile::fd, static_cast<std::uint32_t>(0x120 + k % 20), 12));
    }
    bus.advance_to(20'000'000);
    return log;
  };
  EXPECT_EQ(once(), once());
}

}  // namespace
}  // namespace pvg::target_host
