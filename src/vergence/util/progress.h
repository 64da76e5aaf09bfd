// Progress reporting for long runs: one live line on a terminal, silence in pipes.
//
//   LABEL: DONE/TOTAL (P%) elapsed 1.2s eta 3.4s
//
// The line is drawn on stderr, only when it is a terminal and the progress is enabled
// (the library's `progress` options are off by default; the commands turn them on unless
// --quiet). It first shows once the work has run for FirstDelay() (so that a quick
// command leaves no line behind), then at most every kInterval, and Finish() ends it with
// a newline when one was drawn. Worker threads may count finished items: Add() is an
// atomic add and a clock read, and the one thread that finds the line due draws it.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace vergence {

class Progress {
 public:
  // The shortest time between two lines.
  static constexpr std::chrono::milliseconds kInterval{200};
  // How long work runs before its line first shows: 0.5 s, or the seconds in the
  // environment variable VERGENCE_PROGRESS_DELAY (0: at once, the line at 0 included).
  static std::chrono::nanoseconds FirstDelay();

  // Shows progress on stderr only when `enabled` and stderr is a terminal; otherwise
  // nothing is drawn (the count is kept all the same).
  Progress(std::string label, int64_t total, bool enabled);
  ~Progress();  // Finish()
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // Thread-safe: `n` more items are done.
  void Add(int64_t n = 1);
  // Thread-safe: `done` items are done (for a count kept by the caller).
  void Update(int64_t done);
  // Thread-safe: the total changes (an estimate refined as the work goes on).
  void SetTotal(int64_t total);
  // Draws the final line (the count as it stands) and a newline; later calls do
  // nothing. Call once the workers are done (the destructor calls it too).
  void Finish();

  bool Active() const { return active_.load(std::memory_order_relaxed); }
  int64_t Done() const { return done_.load(std::memory_order_relaxed); }
  int64_t Total() const { return total_.load(std::memory_order_relaxed); }

 private:
  void MaybeDraw();
  void Draw();  // with draw_mutex_ held

  const std::string label_;
  std::atomic<int64_t> done_{0}, total_;
  std::atomic<bool> active_;
  const std::chrono::steady_clock::time_point start_;
  std::atomic<int64_t> next_draw_ns_;  // since start_
  bool drawn_ = false;                 // with draw_mutex_ held
  std::mutex draw_mutex_;              // one thread draws at a time
};

}  // namespace vergence
