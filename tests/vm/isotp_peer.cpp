// pvg's ISO-TP endpoint (core, pvg/can/isotp.hpp) on a SocketCAN interface, as the app
// side of the host-link pair (sends on 0x6A1, receives on 0x6A0), for the interop test
// against the Linux kernel's can-isotp and can-utils' isotpsend/isotprecv (socketcan.vm.sh).
// Statically linked; runs in the VM (or on any Linux box with vcan).
//
//   isotp_peer send IFACE [OPTIONS] SIZE SEED         send one message of the test pattern
//   isotp_peer recv IFACE [OPTIONS] SIZE SEED READY   create READY when listening, then
//                                                     require one message equal to the pattern
//   isotp_peer hex SIZE SEED                          print the pattern as isotpsend reads it
//   isotp_peer check-hex FILE SIZE SEED               compare isotprecv's output with it
// OPTIONS: --fd (CAN FD, TX_DL 64 unless --tx-dl N), --brs, --no-padding, --bs N and
// --stmin RAW (the flow control the receiver asks for), --timeout-ms N (default 10000).
// Exit 0 when the message went through byte for byte; 1 with the reason otherwise.
#include <poll.h>
#include <sys/socket.h>
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "pvg/can/ids.hpp"
#include "pvg/can/isotp.hpp"
#include "pvg/target_host/socketcan.hpp"

namespace {

using namespace pvg;

hal::Micros now_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<hal::Micros>(ts.tv_sec) * 1'000'000u + static_cast<hal::Micros>(ts.tv_nsec) / 1000u;
}

std::vector<std::uint8_t> pattern(std::size_t n, unsigned seed) {
  std::vector<std::uint8_t> v(n);
  std::uint32_t x = seed * 2654435761u + 1u;
  for (auto& b : v) {
    x = x * 1664525u + 1013904223u;
    b = static_cast<std::uint8_t>(x >> 24);
  }
  return v;
}

int fail(const std::string& why) {
  std::fprintf(stderr, "isotp_peer: %s\n", why.c_str());
  return 1;
}

const char* to_string(can::IsoTpError e) {
  switch (e) {
    case can::IsoTpError::none: return "none";
    case can::IsoTpError::timeout_bs: return "timeout_bs";
    case can::IsoTpError::timeout_cr: return "timeout_cr";
    case can::IsoTpError::wrong_sequence: return "wrong_sequence";
    case can::IsoTpError::invalid_flow_status: return "invalid_flow_status";
    case can::IsoTpError::overflow: return "overflow";
    case can::IsoTpError::too_large: return "too_large";
    case can::IsoTpError::wait_limit: return "wait_limit";
    case can::IsoTpError::unexpected_frame: return "unexpected_frame";
    case can::IsoTpError::message_dropped: return "message_dropped";
  }
  return "?";
}

struct Options {
  can::IsoTpConfig config;
  int timeout_ms = 10'000;
  std::vector<std::string> positional;
};

bool parse(int argc, char** argv, int first, Options& o, std::string& error) {
  o.config.tx_id = can::id::kIsoTpAppToHost;
  o.config.rx_id = can::id::kIsoTpHostToApp;
  bool tx_dl_given = false;
  for (int i = first; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](long& out) {
      if (i + 1 >= argc) return false;
      char* end = nullptr;
      out = std::strtol(argv[++i], &end, 0);
      return *end == '\0';
    };
    long v = 0;
    if (a == "--fd") {
      o.config.fd = true;
    } else if (a == "--brs") {
      o.config.bit_rate_switch = true;
    } else if (a == "--no-padding") {
      o.config.padding = false;
    } else if (a == "--tx-dl" && value(v)) {
      o.config.tx_dl = static_cast<std::uint8_t>(v);
      tx_dl_given = true;
    } else if (a == "--bs" && value(v)) {
      o.config.block_size = static_cast<std::uint8_t>(v);
    } else if (a == "--stmin" && value(v)) {
      o.config.st_min = static_cast<std::uint8_t>(v);
    } else if (a == "--timeout-ms" && value(v)) {
      o.timeout_ms = static_cast<int>(v);
    } else if (a.rfind("--", 0) == 0) {
      error = "unknown or incomplete option " + a;
      return false;
    } else {
      o.positional.push_back(a);
    }
  }
  if (o.config.fd && !tx_dl_given) o.config.tx_dl = 64;
  if (!can::is_valid(o.config)) {
    error = "invalid link configuration (tx-dl " + std::to_string(o.config.tx_dl) + ")";
    return false;
  }
  return true;
}

// Runs the endpoint on the port until `done` says so or the time is up.
template <typename Endpoint, typename Done>
bool run(target_host::SocketCanPort& port, Endpoint& ep, int timeout_ms, Done done) {
  const hal::Micros end = now_us() + static_cast<hal::Micros>(timeout_ms) * 1000u;
  hal::CanFrame f;
  bool have_unsent = false;
  hal::CanFrame unsent;
  while (!done()) {
    const hal::Micros now = now_us();
    if (now >= end) return false;
    while (port.receive(f)) ep.on_frame(f);
    for (;;) {
      if (!have_unsent && !ep.poll(now_us(), unsent)) break;
      have_unsent = false;
      const hal::SendResult r = port.send(unsent);
      if (r == hal::SendResult::queue_full) {
        have_unsent = true;  // again after a short wait
        break;
      }
      if (r != hal::SendResult::ok) {
        std::fprintf(stderr, "isotp_peer: send failed: %s\n", hal::to_string(r));
        return false;
      }
      ep.confirm_sent(now_us());  // STmin counts from here: this process may have been preempted since poll
      while (port.receive(f)) ep.on_frame(f);
    }
    if (done()) break;
    // Sleep until a frame arrives or the endpoint's next deadline (STmin, a timeout).
    hal::Micros wake = std::min(ep.next_due_us(), end);
    if (have_unsent) wake = now_us() + 100;  // the socket's queue was full
    const hal::Micros t = now_us();
    if (wake > t) {
      const hal::Micros us = wake - t;
      const timespec ts{static_cast<time_t>(us / 1'000'000u), static_cast<long>(us % 1'000'000u) * 1000};
      pollfd p{port.native_handle(), POLLIN, 0};
      ::ppoll(&p, 1, &ts, nullptr);
    }
  }
  return true;
}

int open_port(target_host::SocketCanPort& port, const std::string& iface, const can::IsoTpConfig& c) {
  if (const std::string e = port.open(iface, c.fd); !e.empty()) return fail(e);
  const can_filter only_ours[] = {target_host::exact_standard_id(c.rx_id)};
  if (const std::string e = port.set_receive_filters(only_ours); !e.empty()) return fail(e);
  // A burst of consecutive frames must not overflow the socket's receive queue.
  const int bytes = 4 << 20;
  setsockopt(port.native_handle(), SOL_SOCKET, SO_RCVBUFFORCE, &bytes, sizeof bytes);
  return 0;
}

int send_mode(const std::string& iface, const Options& o) {
  if (o.positional.size() != 2) return fail("send: SIZE SEED expected");
  const auto msg = pattern(std::stoul(o.positional[0]), static_cast<unsigned>(std::stoul(o.positional[1])));
  target_host::SocketCanPort port;
  if (int rc = open_port(port, iface, o.config)) return rc;
  static can::IsoTpEndpoint<64> ep(o.config);
  if (auto e = ep.start_send(msg); e != can::IsoTpStartError::ok) return fail("start_send refused");
  const hal::Micros t0 = now_us();
  if (!run(port, ep, o.timeout_ms, [&] { return !ep.sending(); })) return fail("timed out while sending");
  if (ep.tx_state() != can::IsoTpTxState::done) return fail(std::string("send failed: ") + to_string(ep.tx_error()));
  std::printf("sent %zu bytes in %llu us (%u WAIT received)\n", msg.size(),
              static_cast<unsigned long long>(now_us() - t0), ep.counters().wait_received);
  return 0;
}

int recv_mode(const std::string& iface, const Options& o) {
  if (o.positional.size() != 3) return fail("recv: SIZE SEED READY expected");
  const auto want = pattern(std::stoul(o.positional[0]), static_cast<unsigned>(std::stoul(o.positional[1])));
  target_host::SocketCanPort port;
  if (int rc = open_port(port, iface, o.config)) return rc;
  static can::IsoTpEndpoint<8192> ep(o.config);
  std::ofstream(o.positional[2]).put('\n');
  if (!run(port, ep, o.timeout_ms, [&] { return ep.rx_state() == can::IsoTpRxState::complete; })) {
    return fail(std::string("no whole message (last error: ") + to_string(ep.rx_error()) + ", " +
                std::to_string(ep.counters().ignored) + " frames ignored)");
  }
  const auto got = ep.message();
  if (got.size() != want.size()) {
    return fail("received " + std::to_string(got.size()) + " bytes, expected " + std::to_string(want.size()));
  }
  for (std::size_t i = 0; i < got.size(); ++i) {
    if (got[i] != want[i]) return fail("byte " + std::to_string(i) + " differs");
  }
  std::printf("received %zu bytes, equal (%u frames ignored)\n", got.size(), ep.counters().ignored);
  return 0;
}

int check_hex(const std::string& file, std::size_t size, unsigned seed) {
  const auto want = pattern(size, seed);
  std::FILE* in = std::fopen(file.c_str(), "r");
  if (in == nullptr) return fail("cannot read " + file);
  std::vector<std::uint8_t> got;
  unsigned byte = 0;
  while (std::fscanf(in, "%x", &byte) == 1) got.push_back(static_cast<std::uint8_t>(byte));
  std::fclose(in);
  if (got != want) {
    return fail(file + ": " + std::to_string(got.size()) + " bytes received, " + std::to_string(want.size()) +
                " sent" + (got.size() == want.size() ? ", contents differ" : ""));
  }
  std::printf("isotprecv got %zu bytes, equal\n", got.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return fail("usage: isotp_peer send|recv|hex|check-hex ...");
  const std::string mode = argv[1];
  if (mode == "hex" && argc == 4) {
    for (std::uint8_t b : pattern(std::stoul(argv[2]), static_cast<unsigned>(std::stoul(argv[3])))) {
      std::printf("%02X ", b);
    }
    std::printf("\n");
    return 0;
  }
  if (mode == "check-hex" && argc == 5) return check_hex(argv[2], std::stoul(argv[3]), static_cast<unsigned>(std::stoul(argv[4])));
  if ((mode == "send" || mode == "recv") && argc >= 3) {
    Options o;
    std::string error;
    if (!parse(argc, argv, 3, o, error)) return fail(error);
    return mode == "send" ? send_mode(argv[2], o) : recv_mode(argv[2], o);
  }
  return fail("usage: isotp_peer send|recv|hex|check-hex ...");
}
