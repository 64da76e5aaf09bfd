#include "vergence/util/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "vergence/util/error.h"

namespace vergence::util {
namespace {

// Every index of [0, count) is visited exactly once, for counts below, at and far above
// the thread count (and the empty range).
TEST(ParallelFor, VisitsEveryIndexExactlyOnce) {
  for (const int threads : {1, 2, 3, 8}) {
    for (const int64_t count : {0, 1, 2, 7, 100, 4099}) {
      std::vector<std::atomic<int>> hits(static_cast<size_t>(count));
      for (auto& h : hits) h = 0;
      ParallelFor(count, threads, [&](int64_t b, int64_t e) {
        ASSERT_LE(0, b);
        ASSERT_LE(b, e);
        ASSERT_LE(e, count);
        for (int64_t i = b; i < e; ++i) hits[static_cast<size_t>(i)].fetch_add(1);
      });
      for (int64_t i = 0; i < count; ++i) {
        ASSERT_EQ(hits[static_cast<size_t>(i)].load(), 1)
            << "index " << i << " of " << count << " on " << threads << " threads";
      }
    }
  }
}

TEST(ParallelFor, OneThreadRunsTheWholeRangeOnTheCaller) {
  std::mutex m;
  std::vector<std::thread::id> ids;
  ParallelFor(64, 1, [&](int64_t, int64_t) {
    const std::lock_guard<std::mutex> lock(m);
    ids.push_back(std::this_thread::get_id());
  });
  ASSERT_EQ(ids.size(), 1u);  // one call with the whole range
  EXPECT_EQ(ids[0], std::this_thread::get_id());
}

TEST(ParallelFor, AWorkersExceptionReachesTheCaller) {
  // An exception in a worker thread is rethrown on the calling thread (not std::terminate).
  EXPECT_THROW(ParallelFor(1000, 2,
                           [](int64_t b, int64_t e) {
                             if (b <= 500 && 500 < e) throw InputError("bad point 500");
                           }),
               InputError);
  int64_t sum = 0;
  std::mutex m;
  ParallelFor(1000, 2, [&](int64_t b, int64_t e) {
    const std::lock_guard<std::mutex> lock(m);
    sum += e - b;
  });
  EXPECT_EQ(sum, 1000);
}

TEST(ParallelFor, RethrowsTheExceptionWithItsTypeAndMessage) {
  try {
    ParallelFor(100, 4, [](int64_t b, int64_t) {
      if (b >= 0) throw std::out_of_range("worker failed");
    });
    FAIL() << "no exception";
  } catch (const std::out_of_range& e) {
    EXPECT_STREQ(e.what(), "worker failed");
  }
  // On the calling thread too (one thread).
  EXPECT_THROW(ParallelFor(10, 1, [](int64_t, int64_t) { throw std::out_of_range("x"); }),
               std::out_of_range);
}

TEST(ResolveThreads, ZeroMeansAllHardwareThreads) {
  EXPECT_GE(ResolveThreads(0), 1);
  EXPECT_EQ(ResolveThreads(0), static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  EXPECT_EQ(ResolveThreads(1), 1);
  EXPECT_EQ(ResolveThreads(5), 5);
}

}  // namespace
}  // namespace vergence::util
