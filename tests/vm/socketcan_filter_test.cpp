// SocketCanPort's receive filters on a real CAN stack (runs in the VM, next to the
// backend's own tests from tests/can/socketcan_test.cpp): only frames whose identifier
// passes one of the filters arrive; the rest never reach the socket.
#include <gtest/gtest.h>

#include <vector>

#include "pvg/can/profile.hpp"
#include "pvg/target_host/socketcan.hpp"

namespace pvg::target_host {
namespace {

TEST(SocketCanFilters, OnlyTheAcceptedIdentifiersArrive) {
  SocketCanPort tx, rx;
  const std::string why = rx.open("vcan0", true);
  if (!why.empty()) GTEST_SKIP() << why;
  ASSERT_EQ(tx.open("vcan0", true), "");
  const canid_t exact = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
  const can_filter filters[] = {{0x080, exact}, {0x600, 0x780 | CAN_EFF_FLAG | CAN_RTR_FLAG}};  // SYNC; 0x600..0x67F
  ASSERT_EQ(rx.set_receive_filters(filters), "");
  for (std::uint32_t id : {0x181u, 0x080u, 0x605u, 0x585u, 0x081u, 0x67Fu}) {
    ASSERT_EQ(tx.send(can::classic_frame(id, 1)), hal::SendResult::ok) << id;
  }
  std::vector<std::uint32_t> got;
  hal::CanFrame f;
  while (rx.receive(f)) got.push_back(f.id);
  EXPECT_EQ(got, (std::vector<std::uint32_t>{0x080, 0x605, 0x67F}));
}

TEST(SocketCanFilters, OnAClosedSocketIsAnError) {
  SocketCanPort p;
  const can_filter all[] = {{0, 0}};
  EXPECT_NE(p.set_receive_filters(all), "");
}

}  // namespace
}  // namespace pvg::target_host
