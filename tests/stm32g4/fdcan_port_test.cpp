// The FDCAN driver's register logic run against tests/stm32g4's register MODEL of the
// controller (fdcan_model.hpp says what it follows of RM0440 and what it leaves out).
// This is not the hardware: it checks the order of the driver's register accesses, its
// message-RAM element handling and its FIFO index arithmetic against the manual's rules.
#include <gtest/gtest.h>

#include "fdcan_model.hpp"
#include "pvg/stm32g4/fdcan_port.hpp"

namespace pvg::stm32g4::fdcan {
namespace {

using test::FdcanModel;
using Port = FdcanPort<FdcanModel, 8>;

Config pvg_config() {
  Config c;
  c.timing = bit_timing(170'000'000, 1'000'000, 800, 5'000'000, 750);
  // The app's frames: everything standard into FIFO 0 but the heartbeats (0x700..0x77F)
  // into FIFO 1; extended IDs rejected.
  c.standard[0] = {FilterType::range, FilterAction::fifo1, 0x700, 0x77F};
  c.standard[1] = {FilterType::range, FilterAction::fifo0, 0x000, 0x7FF};
  c.standard_count = 2;
  return c;
}

hal::CanFrame fd_frame(std::uint32_t id, std::uint8_t length, std::uint8_t fill) {
  hal::CanFrame f;
  f.id = id;
  f.fd = true;
  f.bit_rate_switch = true;
  f.length = length;
  for (std::uint8_t i = 0; i < length; ++i) f.data[i] = static_cast<std::uint8_t>(fill + i);
  return f;
}

struct Rig {
  FdcanModel model;
  Port port{model};
  Rig() { EXPECT_EQ(port.configure(pvg_config()), ConfigureError::ok); }
};

TEST(FdcanPortOnModel, ConfigureWritesTheProtectedRegistersOnlyUnderInitAndCceThenStarts) {
  Rig r;
  EXPECT_EQ(r.model.protected_write_dropped, 0u);
  EXPECT_TRUE(r.model.running());
  EXPECT_EQ(r.model.reg(Reg::nbtp), pvg_config().timing.nbtp());
  EXPECT_EQ(r.model.reg(Reg::dbtp), pvg_config().timing.dbtp());
  EXPECT_EQ(r.model.reg(Reg::tdcr), 25u << 8);
  EXPECT_EQ(r.model.reg(Reg::cccr) & (cccr::kFdoe | cccr::kBrse), cccr::kFdoe | cccr::kBrse);
  EXPECT_EQ(get(r.model.reg(Reg::rxgfc), 16, 5), 2u);  // LSS
  EXPECT_EQ(r.model.ram_read(kStandardFilterOffset), standard_filter(FilterType::range, FilterAction::fifo1, 0x700, 0x77F));
}

TEST(FdcanPortOnModel, AWriteOutsideInitIsDroppedByTheModelAsByTheHardware) {
  FdcanModel m;
  m.write(Reg::cccr, 0);  // running
  m.write(Reg::nbtp, 0x1234);
  EXPECT_EQ(m.protected_write_dropped, 1u);  // the rule the driver's order above respects
}

TEST(FdcanPortOnModel, SentFramesLeaveInOrderAsTheElementsEncodeTx) {
  Rig r;
  const hal::CanFrame a = fd_frame(0x181, 12, 1), b = fd_frame(0x182, 64, 100);
  ASSERT_EQ(r.port.send(a), hal::SendResult::ok);
  ASSERT_EQ(r.port.send(b), hal::SendResult::ok);
  Element sent{};
  ASSERT_TRUE(r.model.transmit(sent));
  EXPECT_EQ(sent, encode_tx(a));
  ASSERT_TRUE(r.model.transmit(sent));
  EXPECT_EQ(sent, encode_tx(b));
  EXPECT_FALSE(r.model.transmit(sent));
}

TEST(FdcanPortOnModel, TheFourthFramePendingIsRefusedAsQueueFullAndFitsOnceOneLeft) {
  Rig r;
  for (int i = 0; i < 3; ++i) ASSERT_EQ(r.port.send(fd_frame(0x200 + static_cast<std::uint32_t>(i), 8, 0)), hal::SendResult::ok);
  EXPECT_EQ(r.port.send(fd_frame(0x203, 8, 0)), hal::SendResult::queue_full);
  Element sent{};
  ASSERT_TRUE(r.model.transmit(sent));
  EXPECT_EQ(r.port.send(fd_frame(0x203, 8, 0)), hal::SendResult::ok);
  // The put index wrapped: the frames still leave in the order sent.
  for (std::uint32_t id : {0x201u, 0x202u, 0x203u}) {
    ASSERT_TRUE(r.model.transmit(sent));
    EXPECT_EQ(decode_rx(sent)->id, id);
  }
}

TEST(FdcanPortOnModel, InvalidAndClassicPortFramesAreRefusedWithTheirReason) {
  Rig r;
  hal::CanFrame bad = fd_frame(0x100, 13, 0);  // 13 is no FD length
  EXPECT_EQ(r.port.send(bad), hal::SendResult::invalid_frame);
  FdcanModel m;
  Port classic(m);
  Config c = pvg_config();
  c.fd = false;
  ASSERT_EQ(classic.configure(c), ConfigureError::ok);
  EXPECT_EQ(classic.send(fd_frame(0x100, 8, 0)), hal::SendResult::fd_not_enabled);
}

TEST(FdcanPortOnModel, TheInterruptDrainsBothFifosThroughTheFiltersInArrivalOrder) {
  Rig r;
  EXPECT_EQ(r.model.deliver(encode_tx(fd_frame(0x181, 12, 7))), 0);
  EXPECT_EQ(r.model.deliver(encode_tx(fd_frame(0x701, 1, 5))), 1);  // a heartbeat: FIFO 1
  EXPECT_EQ(r.model.deliver(encode_tx(fd_frame(0x182, 64, 9))), 0);
  hal::CanFrame ext = fd_frame(0x1234, 8, 0);
  ext.extended = true;
  EXPECT_EQ(r.model.deliver(encode_tx(ext)), -1);  // extended IDs rejected (ANFE)
  r.port.on_interrupt();
  hal::CanFrame f;
  std::vector<std::uint32_t> ids;
  while (r.port.receive(f)) ids.push_back(f.id);
  EXPECT_EQ(ids, (std::vector<std::uint32_t>{0x181, 0x182, 0x701}));  // FIFO 0, then FIFO 1
  EXPECT_EQ(decode_rxfs(r.model.read(Reg::rxf0s)).fill_level, 0u);
  EXPECT_EQ(r.port.counters().received, 3u);
}

TEST(FdcanPortOnModel, TheRxIndicesWrapAndAFullFifoCountsItsLostFrames) {
  Rig r;
  std::uint8_t next = 0;
  hal::CanFrame f;
  for (int round = 0; round < 5; ++round) {  // 10 frames: the get/put indices wrap 3 times
    for (int k = 0; k < 2; ++k) ASSERT_EQ(r.model.deliver(encode_tx(fd_frame(0x300, 8, next++))), 0);
    r.port.on_interrupt();
    for (int k = 0; k < 2; ++k) {
      ASSERT_TRUE(r.port.receive(f));
      EXPECT_EQ(f.data[0], static_cast<std::uint8_t>(round * 2 + k));
    }
  }
  for (int k = 0; k < 4; ++k) r.model.deliver(encode_tx(fd_frame(0x300, 8, 0)));  // 3 fit, 1 lost
  r.port.on_interrupt();
  EXPECT_EQ(r.port.counters().fifo_lost, 1u);
  EXPECT_EQ(r.port.error_counters().rx_lost, 1u);  // what the app counts as rx_lost
  int got = 0;
  while (r.port.receive(f)) ++got;
  EXPECT_EQ(got, 3);
}

TEST(FdcanPortOnModel, AFullSoftwareQueueDropsAndCountsWithoutCorruptingIt) {
  Rig r;  // queue capacity 8
  for (int batch = 0; batch < 3; ++batch) {
    for (int k = 0; k < 3; ++k) r.model.deliver(encode_tx(fd_frame(0x400, 8, static_cast<std::uint8_t>(batch * 3 + k))));
    r.port.on_interrupt();
  }
  EXPECT_EQ(r.port.counters().queue_overflow, 1u);
  EXPECT_EQ(r.port.error_counters().rx_lost, 1u);
  hal::CanFrame f;
  for (int k = 0; k < 8; ++k) {
    ASSERT_TRUE(r.port.receive(f));
    EXPECT_EQ(f.data[0], k);
  }
  EXPECT_FALSE(r.port.receive(f));
}

TEST(FdcanPortOnModel, BusOffIsReportedRefusesSendsAndStartsTheRecovery) {
  Rig r;
  r.model.set_bus_off();
  EXPECT_EQ(r.port.error_state(), hal::ErrorState::bus_off);
  EXPECT_EQ(r.port.send(fd_frame(0x100, 8, 0)), hal::SendResult::bus_off);
  EXPECT_FALSE(r.model.running());
  r.port.on_interrupt();
  EXPECT_EQ(r.port.counters().bus_off_events, 1u);
  EXPECT_TRUE(r.model.running());  // INIT cleared: the 128 × 11 recessive bits begin
  r.model.finish_recovery();
  EXPECT_EQ(r.port.error_state(), hal::ErrorState::error_active);
  EXPECT_EQ(r.port.send(fd_frame(0x100, 8, 0)), hal::SendResult::ok);
}

TEST(FdcanPortOnModel, ErrorCountersAndPassiveStateComeFromEcrAndPsr) {
  Rig r;
  r.model.reg(Reg::ecr) = (3u << 16) | (1u << 15) | (127u << 8) | 130u;
  r.model.reg(Reg::psr) = psr::kPassive;
  const ErrorCounters e = r.port.ecr();
  EXPECT_EQ(e.transmit, 130);
  EXPECT_EQ(e.receive, 127);
  EXPECT_TRUE(e.receive_passive);
  EXPECT_EQ(e.logging, 3);
  EXPECT_EQ(r.port.error_state(), hal::ErrorState::error_passive);
  // What the app reads through hal::Can: TEC, and REC as 128 once receive-passive.
  const hal::CanErrorCounters c = r.port.error_counters();
  EXPECT_TRUE(c.known);
  EXPECT_EQ(c.transmit_errors, 130);
  EXPECT_EQ(c.receive_errors, 128);
  EXPECT_EQ(c.rx_lost, 0u);
}

TEST(FdcanPortOnModel, ConfigureGivesUpWhenInitIsNeverAcknowledged) {
  struct Stuck : FdcanModel {
    std::uint32_t read(Reg r) { return r == Reg::cccr ? 0u : FdcanModel::read(r); }
  };
  Stuck m;
  FdcanPort<Stuck, 8> port(m);
  Config c = pvg_config();
  c.init_poll_limit = 50;
  EXPECT_EQ(port.configure(c), ConfigureError::init_timeout);
  c.timing = bit_timing(24'000'000, 1'000'000, 800, 5'000'000, 750);
  EXPECT_EQ(port.configure(c), ConfigureError::bad_timing);
}

}  // namespace
}  // namespace pvg::stm32g4::fdcan
