// Work spread over the machine's cores with std::thread. Items are taken one at a time
// from a shared counter, so uneven items still keep every core busy. Each item writes
// only its own output, which makes every result independent of the thread count and
// of the scheduling: runs are reproducible bit for bit.
#pragma once

#include <cstddef>
#include <functional>

namespace pvg::host::train {

// 0 means every core the machine reports (at least 1).
int resolve_threads(int requested);

// Calls fn(i) for every i in [0, count) on up to `threads` workers (the caller is one of
// them). The first exception thrown by fn is rethrown here after all workers stop.
void parallel_for(std::size_t count, int threads, const std::function<void(std::size_t)>& fn);

}  // namespace pvg::host::train
