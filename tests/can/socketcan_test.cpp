// The SocketCAN backend: frame conversion and error-frame handling without a kernel;
// the socket tests need AF_CAN and a vcan0 interface and skip, saying why, without them.
#include <gtest/gtest.h>

#include <linux/can/error.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "pvg/can/pdo.hpp"
#include "pvg/target_host/can_backend.hpp"
#include "pvg/target_host/socketcan.hpp"

namespace pvg::target_host {
namespace {

TEST(SocketCanConversion, ClassicStandardFrame) {
  hal::CanFrame f = can::classic_frame(0x1A3, 5);
  for (std::uint8_t i = 0; i < 5; ++i) f.data[i] = static_cast<std::uint8_t>(0x10 + i);
  canfd_frame k;
  std::size_t bytes = 0;
  ASSERT_TRUE(to_linux(f, k, bytes));
  EXPECT_EQ(bytes, CAN_MTU);
  EXPECT_EQ(k.can_id, 0x1A3u);
  EXPECT_EQ(k.len, 5);
  EXPECT_EQ(k.data[4], 0x14);
  hal::CanFrame back;
  ASSERT_EQ(from_linux(k, bytes, back), LinuxFrameKind::data);
  EXPECT_EQ(back.id, 0x1A3u);
  EXPECT_FALSE(back.fd);
  EXPECT_EQ(back.length, 5);
  EXPECT_EQ(back.data[0], 0x10);
}

TEST(SocketCanConversion, FdFrameWithBitRateSwitchAndExtendedId) {
  const can::FeedbackFrames fb = can::encode_feedback(can::BusProfile::fd, 4, 17, {0x27, -5, 6});
  canfd_frame k;
  std::size_t bytes = 0;
  ASSERT_TRUE(to_linux(fb.frames[0], k, bytes));
  EXPECT_EQ(bytes, CANFD_MTU);
  EXPECT_EQ(k.len, 12);
  EXPECT_TRUE(k.flags & CANFD_BRS);
  hal::CanFrame back;
  ASSERT_EQ(from_linux(k, bytes, back), LinuxFrameKind::data);
  EXPECT_TRUE(back.fd);
  EXPECT_TRUE(back.bit_rate_switch);
  EXPECT_EQ(std::memcmp(back.data.data(), fb.frames[0].data.data(), 12), 0);
  can::FeedbackPiece p;
  EXPECT_EQ(can::decode_feedback(back, can::BusProfile::fd, 7, p), can::PdoDecode::ok);

  hal::CanFrame ext = can::classic_frame(0x1ABCDEF, 0);
  ext.extended = true;
  ASSERT_TRUE(to_linux(ext, k, bytes));
  EXPECT_EQ(k.can_id, 0x1ABCDEFu | CAN_EFF_FLAG);
  ASSERT_EQ(from_linux(k, bytes, back), LinuxFrameKind::data);
  EXPECT_TRUE(back.extended);
  EXPECT_EQ(back.id, 0x1ABCDEFu);
}

TEST(SocketCanConversion, RefusesWhatIsNotAFrame) {
  hal::CanFrame bad = can::classic_frame(0x123, 9);
  canfd_frame k;
  std::size_t bytes = 0;
  EXPECT_FALSE(to_linux(bad, k, bytes));
  std::memset(&k, 0, sizeof k);
  k.can_id = 0x123;
  k.len = 13;  // not an FD length
  hal::CanFrame out;
  EXPECT_EQ(from_linux(k, CANFD_MTU, out), LinuxFrameKind::invalid);
  k.len = 9;  // classic frames carry at most 8
  EXPECT_EQ(from_linux(k, CAN_MTU, out), LinuxFrameKind::invalid);
  EXPECT_EQ(from_linux(k, 20, out), LinuxFrameKind::invalid);
  k.len = 0;
  k.can_id = 0x123 | CAN_RTR_FLAG;
  EXPECT_EQ(from_linux(k, CAN_MTU, out), LinuxFrameKind::remote);
}

TEST(SocketCanConversion, ErrorFramesDriveTheErrorState) {
  canfd_frame e{};
  e.can_id = CAN_ERR_FLAG | CAN_ERR_CRTL;
  e.data[1] = CAN_ERR_CRTL_TX_PASSIVE;
  hal::CanFrame out;
  EXPECT_EQ(from_linux(e, CAN_MTU, out), LinuxFrameKind::error);
  hal::ErrorState s = next_error_state(hal::ErrorState::error_active, e);
  EXPECT_EQ(s, hal::ErrorState::error_passive);
  e.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  s = next_error_state(s, e);
  EXPECT_EQ(s, hal::ErrorState::bus_off);
  e.can_id = CAN_ERR_FLAG | CAN_ERR_RESTARTED;
  s = next_error_state(s, e);
  EXPECT_EQ(s, hal::ErrorState::error_active);
  e.can_id = CAN_ERR_FLAG | CAN_ERR_CRTL;
  e.data[1] = CAN_ERR_CRTL_RX_WARNING;  // a warning changes nothing
  EXPECT_EQ(next_error_state(hal::ErrorState::error_active, e), hal::ErrorState::error_active);
}

TEST(SocketCanConversion, ErrorFramesCarryTheControllersCounters) {
  canfd_frame e{};
  hal::CanErrorCounters c;
  e.can_id = CAN_ERR_FLAG | CAN_ERR_PROT;  // no counters in it: still unknown
  c = next_error_counters(c, e);
  EXPECT_FALSE(c.known);
  e.can_id = CAN_ERR_FLAG | CAN_ERR_CRTL | CAN_ERR_CNT;  // the driver's TEC and REC (data[6], data[7])
  e.data[1] = CAN_ERR_CRTL_RX_OVERFLOW;
  e.data[6] = 96;
  e.data[7] = 3;
  c = next_error_counters(c, e);
  EXPECT_TRUE(c.known);
  EXPECT_EQ(c.transmit_errors, 96);
  EXPECT_EQ(c.receive_errors, 3);
  EXPECT_EQ(c.rx_lost, 1u);
  const canfd_frame data{};  // not an error frame: nothing changes
  EXPECT_EQ(next_error_counters(c, data).rx_lost, 1u);
}

TEST(CanBackend, SelectsTheSimulatedBusByName) {
  SimBus bus;
  CanBackend a, b;
  ASSERT_EQ(a.open("sim:a", &bus, true), "");
  ASSERT_EQ(b.open("sim:b", &bus, true), "");
  EXPECT_TRUE(a.is_simulated());
  EXPECT_EQ(a.send(can::classic_frame(0x321, 2)), hal::SendResult::ok);
  bus.advance_to(1'000'000);
  hal::CanFrame f;
  ASSERT_TRUE(b.receive(f));
  EXPECT_EQ(f.id, 0x321u);
  CanBackend c;
  EXPECT_NE(c.open("sim", nullptr, true), "");
}

// ---- real sockets (need AF_CAN and vcan0) ----

std::string socket_skip_reason() {
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) {
    return errno == EAFNOSUPPORT ? "kernel has no AF_CAN (socket: EAFNOSUPPORT)"
                                 : std::string("CAN socket: ") + std::strerror(errno);
  }
  ::close(fd);
  SocketCanPort p;
  if (!p.open("vcan0", true).empty()) return "no vcan0 interface (ip link add dev vcan0 type vcan)";
  return {};
}

#define PVG_NEED_VCAN()                                   \
  do {                                                    \
    const std::string why = socket_skip_reason();         \
    if (!why.empty()) GTEST_SKIP() << why;                \
  } while (0)

TEST(SocketCanSocket, OpenReportsTheMissingKernelSupportOrInterface) {
  SocketCanPort p;
  const std::string err = p.open("pvg-no-such-if", true);
  EXPECT_FALSE(err.empty());
  EXPECT_FALSE(p.is_open());
  // Either AF_CAN is missing or the interface is: both are named.
  EXPECT_TRUE(p.errno_value() == EAFNOSUPPORT || p.errno_value() == ENODEV) << err;
  EXPECT_NE(err.find("pvg-no-such-if"), std::string::npos);
}

TEST(SocketCanSocket, SendAndReceiveClassicAndFdFramesWithoutBlocking) {
  PVG_NEED_VCAN();
  SocketCanPort a, b;
  ASSERT_EQ(a.open("vcan0", true), "");
  ASSERT_EQ(b.open("vcan0", true), "");
  hal::CanFrame f;
  EXPECT_FALSE(b.receive(f));  // nothing waiting: returns at once
  ASSERT_EQ(a.send(can::classic_frame(0x123, 3)), hal::SendResult::ok);
  const can::FeedbackFrames fb = can::encode_feedback(can::BusProfile::fd, 2, 9, {0x27, 1000, -20});
  ASSERT_EQ(a.send(fb.frames[0]), hal::SendResult::ok);
  for (int i = 0; i < 1000 && !b.receive(f); ++i) ::usleep(100);
  EXPECT_EQ(f.id, 0x123u);
  for (int i = 0; i < 1000 && !b.receive(f); ++i) ::usleep(100);
  EXPECT_TRUE(f.fd);
  EXPECT_EQ(f.length, 12);
  can::FeedbackPiece p;
  EXPECT_EQ(can::decode_feedback(f, can::BusProfile::fd, 7, p), can::PdoDecode::ok);
  EXPECT_EQ(p.values.position_counts, 1000);
}

TEST(SocketCanSocket, FdFramesNeedAnFdSocket) {
  PVG_NEED_VCAN();
  SocketCanPort classic;
  ASSERT_EQ(classic.open("vcan0", false), "");
  EXPECT_EQ(classic.send(can::pvg_frame(can::BusProfile::fd, 0x181, 12)), hal::SendResult::fd_not_enabled);
  EXPECT_EQ(classic.send(can::classic_frame(0x181, 8)), hal::SendResult::ok);
}

}  // namespace
}  // namespace pvg::target_host
