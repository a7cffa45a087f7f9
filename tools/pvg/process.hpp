// What `pvg app` and `pvg drives` share as long-running processes on a CAN interface:
// real-time scheduling, a stop request from SIGINT/SIGTERM, and a CPU report at exit.
#pragma once

#include <string>

namespace pvg::cli {

// SCHED_FIFO at `priority` (0: leave the scheduler alone). Returns "" or why not.
std::string set_rt_priority(int priority);

// SIGINT and SIGTERM set the flag stop_requested() reads; the loop checks it each wake.
void stop_on_signals();
bool stop_requested();

// "<who>: CPU used: U s user, S s system" on stdout.
void print_cpu_used(const char* who);

}  // namespace pvg::cli
