#include "vergence/util/progress.h"

#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "testing/shell.h"
#include "vergence/util/parallel.h"

namespace vergence {
namespace {

constexpr int kThreads = 8;
constexpr int64_t kPerThread = 20000;

// Adds kPerThread items from each of kThreads threads, one at a time.
void AddFromThreads(Progress* p) {
  std::vector<std::thread> pool;
  for (int t = 0; t < kThreads; ++t) {
    pool.emplace_back([p] {
      for (int64_t i = 0; i < kPerThread; ++i) p->Add();
    });
  }
  for (auto& th : pool) th.join();
}

int Count(const std::string& s, const std::string& what) {
  int n = 0;
  for (size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

// The count is kept whether or not a line is drawn (here stderr is not a terminal).
TEST(Progress, CountsItemsAddedFromManyThreads) {
  Progress p("work", kThreads * kPerThread, true);
  AddFromThreads(&p);
  EXPECT_EQ(p.Done(), kThreads * kPerThread);
  Progress chunks("chunks", 4099, true);
  util::ParallelFor(4099, 3, [&](int64_t b, int64_t e) { chunks.Add(e - b); });
  EXPECT_EQ(chunks.Done(), 4099);
}

TEST(Progress, DrawsOneThrottledLineOnATerminal) {
  const int64_t total = kThreads * kPerThread;
  const auto start = std::chrono::steady_clock::now();
  const testing::Result r = testing::InTerminal([&] {
    setenv("VERGENCE_PROGRESS_DELAY", "0", 1);  // the line at 0 at once
    Progress p("work", total, true);
    // Spread the work over ~0.6 s so that several lines are due.
    std::vector<std::thread> pool;
    for (int t = 0; t < kThreads; ++t) {
      pool.emplace_back([&p] {
        for (int64_t i = 0; i < kPerThread; ++i) {
          p.Add();
          if (i % 1000 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
      });
    }
    for (auto& th : pool) th.join();
    p.Finish();
    p.Add();  // after Finish: nothing more is drawn
    p.Finish();
    return p.Done() == total + 1 ? 0 : 3;
  });
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(r.code, 0) << r.out;
  // The line at 0 at once (no estimate yet), the final one with its newline, once.
  EXPECT_EQ(r.out.rfind("\rwork: 0/160000 (  0%) elapsed ", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("eta --"), std::string::npos) << r.out;
  const std::string last = "\rwork: 160000/160000 (100%) elapsed ";
  ASSERT_EQ(Count(r.out, last), 1) << r.out;
  const std::string tail = r.out.substr(r.out.rfind(last));
  EXPECT_NE(tail.find(" eta 0.0s"), std::string::npos) << tail;
  EXPECT_EQ(tail.substr(tail.size() - 2), "\r\n") << tail;  // the terminal's newline
  EXPECT_EQ(Count(r.out, "\n"), 1) << r.out;
  // Throttled: at most one line per interval (plus the first and the last), and every
  // line is whole (one thread draws at a time).
  const int lines = Count(r.out, "\r") - 1;  // the newline's "\r" is not a line
  EXPECT_GE(lines, 3) << r.out;
  EXPECT_LE(lines, wall / std::chrono::duration<double>(Progress::kInterval).count() + 2) << r.out;
  EXPECT_EQ(Count(r.out, "work: "), lines) << r.out;
}

TEST(Progress, DrawsNothingWhenDisabled) {
  const testing::Result r = testing::InTerminal([] {
    Progress p("work", 10, false);
    for (int i = 0; i < 10; ++i) p.Add();
    p.Finish();
    return p.Done() == 10 ? 0 : 3;
  });
  EXPECT_EQ(r.code, 0);
  EXPECT_EQ(r.out, "");
}

// Work that ends before the first delay leaves no line; longer work shows its first line
// only after the delay, never the line at 0.
TEST(Progress, QuickWorkLeavesNoLineAndTheFirstLineWaitsForTheDelay) {
  const testing::Result quick = testing::InTerminal([] {
    unsetenv("VERGENCE_PROGRESS_DELAY");  // the standard delay, 0.5 s
    Progress p("quick", 10, true);
    for (int i = 0; i < 10; ++i) p.Add();
    p.Finish();
    return 0;
  });
  EXPECT_EQ(quick.code, 0);
  EXPECT_EQ(quick.out, "");
  const testing::Result slow = testing::InTerminal([] {
    setenv("VERGENCE_PROGRESS_DELAY", "0.3", 1);
    Progress p("slow", 10, true);
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < 10; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(60));
      p.Add();
    }
    p.Finish();
    // Nothing can have been drawn before 0.3 s, i.e. before the fourth item.
    return std::chrono::steady_clock::now() - start >= std::chrono::milliseconds(600) ? 0 : 3;
  });
  ASSERT_EQ(slow.code, 0);
  EXPECT_EQ(slow.out.find("slow: 0/10"), std::string::npos) << slow.out;
  EXPECT_EQ(slow.out.find("slow: 1/10"), std::string::npos) << slow.out;
  EXPECT_NE(slow.out.find("\rslow: 10/10 (100%)"), std::string::npos) << slow.out;
  EXPECT_EQ(slow.out.substr(slow.out.size() - 2), "\r\n") << slow.out;
}

TEST(Progress, TotalsCanBeRefined) {
  const testing::Result r = testing::InTerminal([] {
    setenv("VERGENCE_PROGRESS_DELAY", "0", 1);
    Progress p("search", 10, true);
    p.Update(4);
    p.SetTotal(5);
    p.Update(5);
    return 0;  // the destructor finishes the line
  });
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("\rsearch: 5/5 (100%) elapsed "), std::string::npos) << r.out;
  EXPECT_EQ(r.out.substr(r.out.size() - 2), "\r\n") << r.out;
}

}  // namespace
}  // namespace vergence
