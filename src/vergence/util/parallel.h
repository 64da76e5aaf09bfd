// Data-parallel loops over an index range on a pool of std::threads.
#pragma once

#include <cstdint>
#include <functional>

namespace vergence::util {

// Runs fn(begin, end) over [0, count) split into contiguous chunks on `threads` threads
// (at most `count`; 1 runs fn(0, count) on the calling thread). Chunks are handed out in
// order as threads become free, so rows of uneven cost balance. The first exception a
// worker throws stops the others from taking new chunks and is rethrown on the caller.
void ParallelFor(int64_t count, int threads, const std::function<void(int64_t, int64_t)>& fn);

// Resolves a thread-count option: 0 means the environment's VERGENCE_THREADS when it is a
// whole number >= 1 (a batch with --jobs N sets it to cores / N for its runs), else all
// hardware threads (at least 1).
int ResolveThreads(int threads);

// The name of that environment variable.
inline constexpr char kThreadsEnv[] = "VERGENCE_THREADS";

}  // namespace vergence::util
