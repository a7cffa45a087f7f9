// The Linux CAN stack's raw socket behaviour that a SocketCAN backend relies on, checked
// on vcan inside the test VM: classic and FD frames, filters, non-blocking receive,
// loopback and own messages, error frames, a second interface, a downed link.
// Statically linked; on a kernel without AF_CAN every test skips and says why.
#include <fcntl.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdint>

#include <linux/can/error.h>

#include "raw_can.hpp"

namespace pvg::vmtest {
namespace {

constexpr const char* kBus = "vcan0";
constexpr const char* kSecondBus = "vcan1";

can_frame classic(canid_t id, std::initializer_list<std::uint8_t> bytes) {
  can_frame f{};
  f.can_id = id;
  f.len = static_cast<std::uint8_t>(bytes.size());
  std::copy(bytes.begin(), bytes.end(), f.data);
  return f;
}

canfd_frame fd_frame(canid_t id, std::uint8_t length, std::uint8_t flags) {
  canfd_frame f{};
  f.can_id = id;
  f.len = length;
  f.flags = flags;
  for (std::uint8_t i = 0; i < length; ++i) f.data[i] = static_cast<std::uint8_t>(0xA0 ^ i);
  return f;
}

class RawSocketCan : public ::testing::Test {
 protected:
  void SetUp() override {
    int probe = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
    if (probe < 0 && errno == EAFNOSUPPORT) {
      GTEST_SKIP() << "this kernel has no AF_CAN (EAFNOSUPPORT); these tests run in the VM (docs/socketcan-vm.md)";
    }
    ASSERT_GE(probe, 0) << std::strerror(errno);
    ::close(probe);
    if (::if_nametoindex(kBus) == 0) GTEST_SKIP() << kBus << " does not exist";
  }

  // An open socket on `iface`, or a failed assertion naming why.
  static void open(RawSocket& s, const std::string& iface = kBus, int type_flags = 0) {
    std::string error = s.open(iface, type_flags);
    ASSERT_TRUE(error.empty()) << error;
  }
};

TEST_F(RawSocketCan, ClassicFrameReachesOtherSocketsButNotTheSender) {
  RawSocket tx, rx;
  open(tx);
  open(rx);
  can_frame f = classic(0x123, {0xDE, 0xAD, 0xBE, 0xEF});
  ASSERT_EQ(tx.send(f), static_cast<ssize_t>(CAN_MTU)) << std::strerror(errno);

  canfd_frame got{};
  ASSERT_EQ(rx.receive(got), static_cast<ssize_t>(CAN_MTU));
  EXPECT_EQ(got.can_id, 0x123u);
  ASSERT_EQ(got.len, 4);
  EXPECT_EQ(0, std::memcmp(got.data, f.data, 4));
  // recv_own_msgs is off by default: the sender's own queue stays empty.
  EXPECT_EQ(tx.receive(got, 0), 0);
}

TEST_F(RawSocketCan, ExtendedAndRemoteFramesKeepTheirFlags) {
  RawSocket tx, rx;
  open(tx);
  open(rx);
  ASSERT_GT(tx.send(classic(0x1ABCDE0F | CAN_EFF_FLAG, {1, 2, 3})), 0);
  can_frame rtr = classic(0x7FF | CAN_RTR_FLAG, {});
  rtr.len = 2;  // a remote frame requests 2 bytes and carries none
  ASSERT_GT(tx.send(rtr), 0);

  canfd_frame got{};
  ASSERT_EQ(rx.receive(got), static_cast<ssize_t>(CAN_MTU));
  EXPECT_EQ(got.can_id, 0x1ABCDE0Fu | CAN_EFF_FLAG);
  EXPECT_EQ(got.len, 3);
  ASSERT_EQ(rx.receive(got), static_cast<ssize_t>(CAN_MTU));
  EXPECT_EQ(got.can_id, 0x7FFu | CAN_RTR_FLAG);
  EXPECT_EQ(got.len, 2);
}

TEST_F(RawSocketCan, FdFramesNeedTheFdOptionOnBothEnds) {
  RawSocket tx, rx_fd, rx_classic;
  open(tx);
  open(rx_fd);
  open(rx_classic);
  canfd_frame f = fd_frame(0x321, 64, CANFD_BRS);
  // Without CAN_RAW_FD_FRAMES a socket refuses an FD-sized write.
  errno = 0;
  EXPECT_EQ(tx.send(f), -1);
  EXPECT_EQ(errno, EINVAL);

  const int on = 1;
  ASSERT_TRUE(tx.set(CAN_RAW_FD_FRAMES, on));
  ASSERT_TRUE(rx_fd.set(CAN_RAW_FD_FRAMES, on));
  ASSERT_EQ(tx.send(f), static_cast<ssize_t>(CANFD_MTU)) << std::strerror(errno);
  // A classic frame after it: the classic-only socket must see this one first, which
  // shows the FD frame was withheld from it rather than merely late.
  ASSERT_GT(tx.send(classic(0x322, {7})), 0);

  canfd_frame got{};
  ASSERT_EQ(rx_fd.receive(got), static_cast<ssize_t>(CANFD_MTU));
  EXPECT_EQ(got.can_id, 0x321u);
  EXPECT_EQ(got.len, 64);
  EXPECT_TRUE(got.flags & CANFD_BRS);
  EXPECT_FALSE(got.flags & CANFD_ESI);
  EXPECT_EQ(0, std::memcmp(got.data, f.data, 64));
  // An FD socket gets classic frames as CAN_MTU-sized reads.
  ASSERT_EQ(rx_fd.receive(got), static_cast<ssize_t>(CAN_MTU));
  EXPECT_EQ(got.can_id, 0x322u);

  ASSERT_EQ(rx_classic.receive(got), static_cast<ssize_t>(CAN_MTU));
  EXPECT_EQ(got.can_id, 0x322u);
}

TEST_F(RawSocketCan, EveryFdLengthArrivesWhole) {
  RawSocket tx, rx;
  open(tx);
  open(rx);
  const int on = 1;
  ASSERT_TRUE(tx.set(CAN_RAW_FD_FRAMES, on));
  ASSERT_TRUE(rx.set(CAN_RAW_FD_FRAMES, on));
  for (std::uint8_t length : std::initializer_list<std::uint8_t>{0, 1, 8, 12, 16, 20, 24, 32, 48, 64}) {
    canfd_frame f = fd_frame(0x100u + length, length, 0);
    ASSERT_EQ(tx.send(f), static_cast<ssize_t>(CANFD_MTU)) << "length " << int{length};
    canfd_frame got{};
    ASSERT_EQ(rx.receive(got), static_cast<ssize_t>(CANFD_MTU)) << "length " << int{length};
    EXPECT_EQ(got.len, length);
    EXPECT_EQ(0, std::memcmp(got.data, f.data, length)) << "length " << int{length};
  }
}

TEST_F(RawSocketCan, FilterPassesOnlyMatchingIdentifiers) {
  RawSocket tx, rx, rx_sff_only;
  open(tx);
  open(rx);
  open(rx_sff_only);
  // 0x120..0x12F. Without the EFF/RTR bits in the mask, a 29-bit id whose low bits
  // match passes too; with them, only standard data frames do.
  can_filter range{0x120, 0x7F0};
  ASSERT_TRUE(rx.set_filters(&range, 1));
  can_filter strict{0x120, 0x7F0 | CAN_EFF_FLAG | CAN_RTR_FLAG};
  ASSERT_TRUE(rx_sff_only.set_filters(&strict, 1));

  for (canid_t id : {0x223u, 0x123u, 0x123u | CAN_EFF_FLAG, 0x11Fu, 0x12Fu}) {
    ASSERT_GT(tx.send(classic(id, {0})), 0);
  }
  canfd_frame got{};
  ASSERT_GT(rx.receive(got), 0);
  EXPECT_EQ(got.can_id, 0x123u);
  ASSERT_GT(rx.receive(got), 0);
  EXPECT_EQ(got.can_id, 0x123u | CAN_EFF_FLAG);
  ASSERT_GT(rx.receive(got), 0);
  EXPECT_EQ(got.can_id, 0x12Fu);
  EXPECT_EQ(rx.receive(got, 0), 0);

  ASSERT_GT(rx_sff_only.receive(got), 0);
  EXPECT_EQ(got.can_id, 0x123u);
  ASSERT_GT(rx_sff_only.receive(got), 0);
  EXPECT_EQ(got.can_id, 0x12Fu);
  EXPECT_EQ(rx_sff_only.receive(got, 0), 0);
}

TEST_F(RawSocketCan, InvertedAndEmptyFilters) {
  RawSocket tx, rx_inverted, rx_none;
  open(tx);
  open(rx_inverted);
  open(rx_none);
  can_filter all_but_0x200{0x200 | CAN_INV_FILTER, CAN_SFF_MASK};
  ASSERT_TRUE(rx_inverted.set_filters(&all_but_0x200, 1));
  ASSERT_TRUE(rx_none.set_filters(nullptr, 0));  // no filter: receive nothing

  ASSERT_GT(tx.send(classic(0x200, {1})), 0);
  ASSERT_GT(tx.send(classic(0x201, {2})), 0);
  canfd_frame got{};
  ASSERT_GT(rx_inverted.receive(got), 0);
  EXPECT_EQ(got.can_id, 0x201u);
  EXPECT_EQ(rx_none.receive(got, 0), 0);
}

TEST_F(RawSocketCan, NonBlockingReceiveOnAnEmptyQueueIsEagain) {
  RawSocket tx, rx;
  open(tx);
  open(rx, kBus, SOCK_NONBLOCK);
  can_frame buffer{};
  errno = 0;
  EXPECT_EQ(::read(rx.fd(), &buffer, sizeof buffer), -1);
  EXPECT_TRUE(errno == EAGAIN || errno == EWOULDBLOCK) << std::strerror(errno);
  pollfd p{rx.fd(), POLLIN, 0};
  EXPECT_EQ(::poll(&p, 1, 0), 0);

  ASSERT_GT(tx.send(classic(0x42, {9})), 0);
  EXPECT_EQ(::poll(&p, 1, kReceiveTimeoutMs), 1);
  EXPECT_TRUE(p.revents & POLLIN);
  ASSERT_EQ(::read(rx.fd(), &buffer, sizeof buffer), static_cast<ssize_t>(CAN_MTU));
  EXPECT_EQ(buffer.can_id, 0x42u);
  errno = 0;
  EXPECT_EQ(::read(rx.fd(), &buffer, sizeof buffer), -1);
  EXPECT_EQ(errno, EAGAIN);

  // The same on a blocking socket, per call, with MSG_DONTWAIT; and O_NONBLOCK via fcntl.
  RawSocket blocking;
  open(blocking);
  errno = 0;
  EXPECT_EQ(::recv(blocking.fd(), &buffer, sizeof buffer, MSG_DONTWAIT), -1);
  EXPECT_EQ(errno, EAGAIN);
  ASSERT_EQ(::fcntl(blocking.fd(), F_SETFL, ::fcntl(blocking.fd(), F_GETFL) | O_NONBLOCK), 0);
  errno = 0;
  EXPECT_EQ(::read(blocking.fd(), &buffer, sizeof buffer), -1);
  EXPECT_EQ(errno, EAGAIN);
}

TEST_F(RawSocketCan, OwnMessagesComeBackMarkedAsOwn) {
  RawSocket tx, rx;
  open(tx);
  open(rx);
  const int on = 1;
  ASSERT_TRUE(tx.set(CAN_RAW_RECV_OWN_MSGS, on));
  ASSERT_GT(tx.send(classic(0x55, {5})), 0);

  canfd_frame got{};
  int flags = 0;
  ASSERT_GT(tx.receive(got, kReceiveTimeoutMs, &flags), 0);
  EXPECT_EQ(got.can_id, 0x55u);
  EXPECT_TRUE(flags & MSG_CONFIRM) << "the sender's copy carries MSG_CONFIRM";
  EXPECT_TRUE(flags & MSG_DONTROUTE) << "a locally sent frame carries MSG_DONTROUTE";
  ASSERT_GT(rx.receive(got, kReceiveTimeoutMs, &flags), 0);
  EXPECT_FALSE(flags & MSG_CONFIRM) << "another socket's copy is not the sender's";
  EXPECT_TRUE(flags & MSG_DONTROUTE);
}

TEST_F(RawSocketCan, LoopbackOffHidesFramesFromLocalSockets) {
  RawSocket quiet, loud, rx;
  open(quiet);
  open(loud);
  open(rx);
  const int off = 0;
  ASSERT_TRUE(quiet.set(CAN_RAW_LOOPBACK, off));
  ASSERT_GT(quiet.send(classic(0x66, {1})), 0);
  ASSERT_GT(loud.send(classic(0x67, {2})), 0);
  canfd_frame got{};
  ASSERT_GT(rx.receive(got), 0);
  EXPECT_EQ(got.can_id, 0x67u) << "the frame sent with loopback off reached a local socket";
}

TEST_F(RawSocketCan, ErrorFramesReachOnlySocketsThatAskForThem) {
  // vcan has no controller and never raises bus errors itself; a raw socket can still
  // put an error frame on it, which is how a test drives a reader's error handling.
  RawSocket tx, rx_errors, rx_plain;
  open(tx);
  open(rx_errors);
  open(rx_plain);
  const can_err_mask_t all = CAN_ERR_MASK;
  ASSERT_TRUE(rx_errors.set(CAN_RAW_ERR_FILTER, all));
  can_frame bus_off = classic(CAN_ERR_FLAG | CAN_ERR_BUSOFF, {0, 0, 0, 0, 0, 0, 0, 0});
  ASSERT_EQ(tx.send(bus_off), static_cast<ssize_t>(CAN_MTU)) << std::strerror(errno);
  ASSERT_GT(tx.send(classic(0x77, {1})), 0);

  canfd_frame got{};
  ASSERT_GT(rx_errors.receive(got), 0);
  EXPECT_EQ(got.can_id, CAN_ERR_FLAG | CAN_ERR_BUSOFF);
  ASSERT_GT(rx_errors.receive(got), 0);
  EXPECT_EQ(got.can_id, 0x77u);
  ASSERT_GT(rx_plain.receive(got), 0);
  EXPECT_EQ(got.can_id, 0x77u) << "a socket without an error mask received the error frame";
}

TEST_F(RawSocketCan, SecondInterfaceIsSeparateAndAnyBindSeesBoth) {
  if (::if_nametoindex(kSecondBus) == 0) GTEST_SKIP() << kSecondBus << " not configured for this run";
  RawSocket on0, on1, rx0, rx1, rx_any;
  open(on0);
  open(on1, kSecondBus);
  open(rx0);
  open(rx1, kSecondBus);
  open(rx_any, "");
  ASSERT_GT(on0.send(classic(0x10, {0})), 0);
  ASSERT_GT(on1.send(classic(0x11, {1})), 0);

  canfd_frame got{};
  ASSERT_GT(rx0.receive(got), 0);
  EXPECT_EQ(got.can_id, 0x10u);
  EXPECT_EQ(rx0.receive(got, 0), 0);
  ASSERT_GT(rx1.receive(got), 0);
  EXPECT_EQ(got.can_id, 0x11u);
  EXPECT_EQ(rx1.receive(got, 0), 0);

  int ifindex = 0;
  ASSERT_GT(rx_any.receive(got, kReceiveTimeoutMs, nullptr, &ifindex), 0);
  EXPECT_EQ(got.can_id, 0x10u);
  EXPECT_EQ(ifindex, static_cast<int>(::if_nametoindex(kBus)));
  ASSERT_GT(rx_any.receive(got, kReceiveTimeoutMs, nullptr, &ifindex), 0);
  EXPECT_EQ(got.can_id, 0x11u);
  EXPECT_EQ(ifindex, static_cast<int>(::if_nametoindex(kSecondBus)));
}

TEST_F(RawSocketCan, SendingOnADownedInterfaceFailsWithEnetdown) {
  if (::if_nametoindex(kSecondBus) == 0) GTEST_SKIP() << kSecondBus << " not configured for this run";
  RawSocket tx;
  open(tx, kSecondBus);
  std::string error = set_link_up(kSecondBus, false);
  ASSERT_TRUE(error.empty()) << error;
  errno = 0;
  EXPECT_EQ(tx.send(classic(0x12, {0})), -1);
  EXPECT_EQ(errno, ENETDOWN) << std::strerror(errno);
  error = set_link_up(kSecondBus, true);
  ASSERT_TRUE(error.empty()) << error;
  EXPECT_EQ(tx.send(classic(0x12, {0})), static_cast<ssize_t>(CAN_MTU)) << std::strerror(errno);
}

TEST_F(RawSocketCan, WritesOfAWrongSizeAreRefused) {
  RawSocket tx;
  open(tx);
  std::array<std::uint8_t, 10> junk{};
  errno = 0;
  EXPECT_EQ(::write(tx.fd(), junk.data(), junk.size()), -1);
  EXPECT_EQ(errno, EINVAL);
}

}  // namespace
}  // namespace pvg::vmtest
