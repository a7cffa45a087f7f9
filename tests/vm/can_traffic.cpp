// Guest-side traffic for the harness's VM tests (see traffic.hpp). Statically linked.
//
//   can_traffic vocabulary IFACE                 send every frame of the vocabulary
//   can_traffic injected                         print the frames to inject, one a line
//   can_traffic expect-injected IFACE READY      listen, create READY, then require the
//                                                injected frames, in order, and nothing else
//   can_traffic drives IFACE READY               the toy protocol's drives (until STOP)
//   can_traffic master IFACE                     the toy protocol's master
//
// Exit 0 when everything went as the protocol says; 1 with a message otherwise.
#include <fcntl.h>
#include <time.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "pvg/canlog/parse.hpp"
#include "raw_can.hpp"
#include "traffic.hpp"

namespace pvg::vmtest {
namespace {

namespace t = traffic;

int fail(const std::string& message) {
  std::fprintf(stderr, "can_traffic: %s\n", message.c_str());
  return 1;
}

canlog::Frame parsed(std::string_view text) {
  canlog::Frame f;
  if (auto e = canlog::parse_frame(text, f)) {
    std::fprintf(stderr, "can_traffic: bad built-in frame %.*s: %s\n", static_cast<int>(text.size()), text.data(),
                 e->message.c_str());
    std::exit(1);
  }
  return f;
}

canfd_frame to_kernel(const canlog::Frame& f) {
  canfd_frame k{};
  k.can_id = f.id;
  if (f.extended) k.can_id |= CAN_EFF_FLAG;
  if (f.remote) k.can_id |= CAN_RTR_FLAG;
  if (f.error) k.can_id |= CAN_ERR_FLAG;
  k.len = f.length;
  if (f.fd) k.flags = static_cast<std::uint8_t>((f.bit_rate_switch ? CANFD_BRS : 0) | (f.error_passive ? CANFD_ESI : 0));
  std::copy(f.data.begin(), f.data.begin() + f.length, k.data);
  return k;
}

canlog::Frame from_kernel(const canfd_frame& k, ssize_t size) {
  canlog::Frame f;
  f.error = (k.can_id & CAN_ERR_FLAG) != 0;
  f.extended = !f.error && (k.can_id & CAN_EFF_FLAG) != 0;
  f.remote = (k.can_id & CAN_RTR_FLAG) != 0;
  f.id = k.can_id & (f.extended || f.error ? CAN_EFF_MASK : CAN_SFF_MASK);
  f.fd = size == static_cast<ssize_t>(CANFD_MTU);
  f.bit_rate_switch = f.fd && (k.flags & CANFD_BRS);
  f.error_passive = f.fd && (k.flags & CANFD_ESI);
  f.length = k.len;
  std::copy(k.data, k.data + k.len, f.data.begin());
  return f;
}

bool send(const RawSocket& s, const canlog::Frame& f) {
  canfd_frame k = to_kernel(f);
  ssize_t n = -1;
  if (f.fd) {
    n = s.send(k);
  } else {
    can_frame c{};
    c.can_id = k.can_id;
    c.len = k.len;
    std::copy(k.data, k.data + CAN_MAX_DLEN, c.data);
    n = s.send(c);
  }
  if (n > 0) return true;
  std::fprintf(stderr, "can_traffic: sending %s: %s\n", canlog::format_frame(f).c_str(), std::strerror(errno));
  return false;
}

std::string open_fd_socket(RawSocket& s, const char* iface) {
  std::string error = s.open(iface);
  const int on = 1;
  if (error.empty() && !s.set(CAN_RAW_FD_FRAMES, on)) error = "CAN_RAW_FD_FRAMES: " + std::string(std::strerror(errno));
  return error;
}

bool touch(const char* path) {
  int fd = ::open(path, O_CREAT | O_WRONLY, 0644);
  if (fd < 0) return false;
  ::close(fd);
  return true;
}

canlog::Frame frame(std::uint32_t id, std::uint8_t length, bool fd = false) {
  canlog::Frame f;
  f.id = id;
  f.length = length;
  f.fd = fd;
  f.bit_rate_switch = fd;
  return f;
}

long now_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec * 1'000'000L + ts.tv_nsec / 1000;
}

// Waits for the next frame that `want` accepts; frames it rejects are a protocol error.
template <typename Want>
bool receive_expected(const RawSocket& s, const char* what, long timeout_us, Want want, canlog::Frame& out) {
  canfd_frame k{};
  ssize_t n = s.receive(k, static_cast<int>(timeout_us / 1000));
  if (n <= 0) {
    std::fprintf(stderr, "can_traffic: no %s within %ld µs\n", what, timeout_us);
    return false;
  }
  out = from_kernel(k, n);
  if (!want(out)) {
    std::fprintf(stderr, "can_traffic: expected %s, got %s\n", what, canlog::format_frame(out).c_str());
    return false;
  }
  return true;
}

int vocabulary(const char* iface) {
  RawSocket s;
  if (auto e = open_fd_socket(s, iface); !e.empty()) return fail(e);
  for (std::string_view text : t::kVocabulary) {
    if (!send(s, parsed(text))) return 1;
  }
  std::printf("sent %zu frames on %s\n", t::kVocabulary.size(), iface);
  return 0;
}

int expect_injected(const char* iface, const char* ready) {
  RawSocket s;
  if (auto e = open_fd_socket(s, iface); !e.empty()) return fail(e);
  if (!touch(ready)) return fail(std::string("cannot create ") + ready);
  for (std::string_view text : t::kInjected) {
    canlog::Frame want = parsed(text), got;
    if (!receive_expected(s, "the injected frame", 5'000'000, [&](const canlog::Frame& f) { return f == want; }, got)) {
      return 1;
    }
    std::printf("received injected %s\n", canlog::format_frame(got).c_str());
  }
  canfd_frame extra{};
  if (s.receive(extra, 200) > 0) return fail("a frame after the injected ones: " + canlog::format_frame(from_kernel(extra, CANFD_MTU)));
  return 0;
}

int drives(const char* iface, const char* ready) {
  RawSocket s;
  if (auto e = open_fd_socket(s, iface); !e.empty()) return fail(e);
  if (!touch(ready)) return fail(std::string("cannot create ") + ready);
  bool operational = false;
  std::uint32_t syncs = 0, commands = 0;
  for (;;) {
    canfd_frame k{};
    ssize_t n = s.receive(k, 10'000);
    if (n <= 0) return fail("drives: bus silent for 10 s");
    canlog::Frame f = from_kernel(k, n);
    auto kind = t::classify(f);
    if (!kind) return fail("drives: undefined frame " + canlog::format_frame(f));
    if (kind->name == "REQUEST") {
      canlog::Frame reply = f;
      reply.id = t::kResponseBase + kind->node;
      if (!send(s, reply)) return 1;
    } else if (kind->name == "START") {
      operational = true;
    } else if (kind->name == "SYNC" && operational) {
      ++syncs;
      for (unsigned node = 1; node <= t::kNodes; ++node) {
        canlog::Frame fb = frame(t::kFeedbackBase + node, t::kFeedbackLength);
        for (int b = 0; b < 4; ++b) fb.data[b] = static_cast<std::uint8_t>(syncs >> (8 * b));
        if (!send(s, fb)) return 1;
      }
    } else if (kind->name == "COMMAND") {
      ++commands;
    } else if (kind->name == "STOP") {
      std::printf("drives: %u SYNC answered, %u commands received\n", syncs, commands);
      return syncs == t::kCycles && commands == t::kCycles ? 0 : fail("drives: cycle count differs from the master's");
    }
  }
}

int master(const char* iface) {
  RawSocket s;
  if (auto e = open_fd_socket(s, iface); !e.empty()) return fail(e);
  canlog::Frame got;
  for (unsigned node = 1; node <= t::kNodes; ++node) {
    canlog::Frame request = frame(t::kRequestBase + node, t::kRequestLength);
    request.data = {0x2F, 0x60, 0x60, 0x00, 0x0A, 0, 0, 0};  // like an SDO write of a mode
    if (!send(s, request)) return 1;
    auto answer = [&](const canlog::Frame& f) {
      canlog::Frame want = request;
      want.id = t::kResponseBase + node;
      return f == want;
    };
    if (!receive_expected(s, "the drive's response", 1'000'000, answer, got)) return 1;
  }
  canlog::Frame start = frame(t::kNmt, 2);
  start.data[0] = t::kNmtStart;
  if (!send(s, start)) return 1;

  long next = now_us();
  long worst_wait_us = 0;
  for (unsigned cycle = 0; cycle < t::kCycles; ++cycle) {
    // Absolute deadlines, as a controller keeps its period. Running more than half a
    // period late, it restarts the schedule from now rather than catching up with SYNCs
    // closer together than that.
    long now = now_us();
    if (now > next + t::kPeriodUs / 2) next = now;
    if (next > now) {
      timespec ts{next / 1'000'000, (next % 1'000'000) * 1000};
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    }
    next += t::kPeriodUs;
    long sent = now_us();
    if (!send(s, frame(t::kSync, 0))) return 1;
    for (unsigned node = 1; node <= t::kNodes; ++node) {
      auto feedback = [&](const canlog::Frame& f) {
        auto k = t::classify(f);
        return k && k->name == "FEEDBACK" && k->node == node;
      };
      if (!receive_expected(s, "feedback", 1'000'000, feedback, got)) return 1;
    }
    worst_wait_us = std::max(worst_wait_us, now_us() - sent);
    canlog::Frame command = frame(t::kCommand, t::kCommandLength, true);
    command.data[0] = static_cast<std::uint8_t>(cycle);
    if (!send(s, command)) return 1;
  }
  canlog::Frame stop = frame(t::kNmt, 2);
  stop.data[0] = t::kNmtStop;
  if (!send(s, stop)) return 1;
  std::printf("master: %u cycles of %ld µs, slowest feedback round trip %ld µs\n", t::kCycles, t::kPeriodUs,
              worst_wait_us);
  return 0;
}

}  // namespace
}  // namespace pvg::vmtest

int main(int argc, char** argv) {
  using namespace pvg::vmtest;
  std::string cmd = argc > 1 ? argv[1] : "";
  if (cmd == "vocabulary" && argc == 3) return vocabulary(argv[2]);
  if (cmd == "injected" && argc == 2) {
    for (std::string_view f : traffic::kInjected) std::printf("%.*s\n", static_cast<int>(f.size()), f.data());
    return 0;
  }
  if (cmd == "expect-injected" && argc == 4) return expect_injected(argv[2], argv[3]);
  if (cmd == "drives" && argc == 4) return drives(argv[2], argv[3]);
  if (cmd == "master" && argc == 3) return master(argv[2]);
  std::fprintf(stderr,
               "usage: can_traffic vocabulary IFACE | injected | expect-injected IFACE READY |\n"
               "       drives IFACE READY | master IFACE\n");
  return 2;
}
