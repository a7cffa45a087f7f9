#include "process.hpp"

#include <sched.h>
#include <sys/resource.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>

namespace pvg::cli {
namespace {
volatile std::sig_atomic_t g_stop = 0;
void request_stop(int) { g_stop = 1; }
double seconds(const timeval& t) { return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_usec) * 1e-6; }
}  // namespace

std::string set_rt_priority(int priority) {
  if (priority == 0) return {};
  sched_param sp{};
  sp.sched_priority = priority;
  if (::sched_setscheduler(0, SCHED_FIFO, &sp) == 0) return {};
  const int err = errno;
  return "--rt-priority " + std::to_string(priority) + ": sched_setscheduler(SCHED_FIFO): " + std::strerror(err) +
         (err == EPERM ? " (needs root or CAP_SYS_NICE)" : "");
}

void stop_on_signals() {
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
}

bool stop_requested() { return g_stop != 0; }

void print_cpu_used(const char* who) {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  std::printf("%s: CPU used: %.3f s user, %.3f s system\n", who, seconds(u.ru_utime), seconds(u.ru_stime));
}

}  // namespace pvg::cli
