// libFuzzer target: core's ISO-TP endpoint (core/include/pvg/can/isotp.hpp) receiving any
// sequence of frames on its receive identifier, classic or FD, at any times.
// Input: records of [flags][length][time step, 1 byte: × 100 µs][payload...]; flags bit 0
// FD, bit 1 a frame on another identifier (to be ignored), bit 2 the receiver not ready.
// Properties: no crash or undefined behaviour; the message held never exceeds the buffer
// and a complete one is exactly as long as announced; frames the endpoint sends are its
// own flow control, on its transmit identifier, within the frame length; and after any
// input the endpoint still receives a fresh message and a message sent by a second
// endpoint comes back the same.
#include <array>
#include <cstdint>
#include <cstring>

#include "fuzz_require.hpp"
#include "pvg/can/isotp.hpp"

namespace {

using pvg::fuzz::require;
namespace can = pvg::can;
namespace hal = pvg::hal;

constexpr std::uint32_t kRx = 0x6A0, kTx = 0x6A1;
constexpr std::size_t kCapacity = 300;

can::IsoTpConfig config(bool fd, std::uint32_t tx, std::uint32_t rx) {
  can::IsoTpConfig c;
  c.tx_id = tx;
  c.rx_id = rx;
  c.fd = fd;
  c.tx_dl = fd ? 64 : 8;
  c.block_size = 4;
  c.n_bs_us = 50'000;
  c.n_cr_us = 50'000;
  c.wait_period_us = 10'000;
  return c;
}

void check_sent(const can::IsoTpLink& link, const hal::CanFrame& f) {
  require(f.id == link.config().tx_id, "frames go out on the transmit identifier");
  require(f.length <= (link.config().fd ? hal::kMaxFdLength : 8u), "frame length within the link's");
}

void check_held(const can::IsoTpLink& link) {
  require(link.message().size() <= kCapacity, "a message fits the buffer");
  if (link.rx_state() == can::IsoTpRxState::complete) {
    require(link.message().size() == link.rx_expected(), "a complete message is as long as announced");
  }
}

// A message from a second endpoint to `rx`, over an ideal bus: it must arrive whole.
void round_trip(can::IsoTpLink& rx, hal::Micros& now) {
  can::IsoTpEndpoint<8> peer(config(rx.config().fd, kRx, kTx));
  std::array<std::uint8_t, 200> msg{};
  for (std::size_t i = 0; i < msg.size(); ++i) msg[i] = static_cast<std::uint8_t>(i * 7 + 3);
  require(peer.start_send(msg) == can::IsoTpStartError::ok, "the peer starts");
  for (int step = 0; step < 10'000 && rx.rx_state() != can::IsoTpRxState::complete; ++step) {
    now += 100;
    hal::CanFrame f;
    while (peer.poll(now, f)) rx.on_frame(f);
    while (rx.poll(now, f)) {
      check_sent(rx, f);
      peer.on_frame(f);
    }
  }
  require(rx.rx_state() == can::IsoTpRxState::complete, "a fresh message arrives after any input");
  require(rx.message().size() == msg.size() && std::memcmp(rx.message().data(), msg.data(), msg.size()) == 0,
          "the fresh message is the one sent");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const bool fd = size > 0 && (data[0] & 0x80u) != 0;  // the link's kind, for the whole input
  can::IsoTpEndpoint<kCapacity> rx(config(fd, kTx, kRx));
  hal::Micros now = 0;
  std::size_t at = size > 0 ? 1 : 0;
  while (at + 3 <= size) {
    const std::uint8_t flags = data[at], length = static_cast<std::uint8_t>(data[at + 1] % (hal::kMaxFdLength + 1));
    now += std::uint64_t{data[at + 2]} * 100;
    at += 3;
    hal::CanFrame f;
    f.id = (flags & 2u) != 0 ? kRx + 1 : kRx;
    f.fd = (flags & 1u) != 0;
    f.length = length;
    const std::size_t n = size - at < length ? size - at : length;
    if (n > 0) std::memcpy(f.data.data(), data + at, n);
    at += n;
    rx.set_receive_ready((flags & 4u) == 0);
    rx.on_frame(f);
    hal::CanFrame out;
    while (rx.poll(now, out)) check_sent(rx, out);
    check_held(rx);
    if (rx.rx_state() == can::IsoTpRxState::complete && (flags & 8u) != 0) rx.release_message();
  }
  rx.set_receive_ready(true);
  rx.release_message();
  now += 1'000'000;  // every timeout of the fuzzed exchange has passed
  hal::CanFrame out;
  while (rx.poll(now, out)) check_sent(rx, out);
  rx.release_message();
  round_trip(rx, now);
  return 0;
}
