#include "vergence/util/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

namespace vergence {

namespace {
int64_t NanosecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() -
                                                              start)
      .count();
}
}  // namespace

std::chrono::nanoseconds Progress::FirstDelay() {
  const std::chrono::nanoseconds standard = std::chrono::milliseconds(500);
  const char* text = std::getenv("VERGENCE_PROGRESS_DELAY");
  if (text == nullptr || *text == '\0') return standard;
  char* end = nullptr;
  const double seconds = std::strtod(text, &end);
  if (*end != '\0' || !(seconds >= 0) || seconds > 3600) return standard;  // not a delay
  return std::chrono::nanoseconds(static_cast<int64_t>(seconds * 1e9));
}

Progress::Progress(std::string label, int64_t total, bool enabled)
    : label_(std::move(label)),
      total_(total),
      active_(enabled && ::isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      next_draw_ns_(Active() ? FirstDelay().count() : 0) {
  MaybeDraw();  // the line at 0 when there is no delay
}

Progress::~Progress() { Finish(); }

void Progress::Add(int64_t n) {
  done_.fetch_add(n, std::memory_order_relaxed);
  MaybeDraw();
}

void Progress::Update(int64_t done) {
  done_.store(done, std::memory_order_relaxed);
  MaybeDraw();
}

void Progress::SetTotal(int64_t total) {
  total_.store(total, std::memory_order_relaxed);
  MaybeDraw();
}

void Progress::MaybeDraw() {
  if (!Active()) return;
  const int64_t now = NanosecondsSince(start_);
  int64_t due = next_draw_ns_.load(std::memory_order_relaxed);
  if (now < due) return;
  // The thread that moves the deadline draws; the others go back to work.
  const int64_t next = now + std::chrono::nanoseconds(kInterval).count();
  if (!next_draw_ns_.compare_exchange_strong(due, next, std::memory_order_relaxed)) return;
  const std::lock_guard<std::mutex> lock(draw_mutex_);
  if (Active()) {
    Draw();
    drawn_ = true;
  }
}

void Progress::Draw() {
  const int64_t done = Done(), total = Total();
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double frac = total > 0 ? std::min(1.0, static_cast<double>(done) / total) : 1.0;
  char eta[32] = "--";
  if (done > 0 && frac > 0) std::snprintf(eta, sizeof(eta), "%.1fs", elapsed * (1 - frac) / frac);
  std::fprintf(stderr, "\r%s: %lld/%lld (%3.0f%%) elapsed %.1fs eta %s   ", label_.c_str(),
               static_cast<long long>(done), static_cast<long long>(total), 100 * frac, elapsed,
               eta);
  std::fflush(stderr);
}

void Progress::Finish() {
  if (!Active()) return;
  const std::lock_guard<std::mutex> lock(draw_mutex_);
  if (!Active()) return;
  if (drawn_) {  // work done before the first delay leaves no line
    Draw();
    std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }
  active_.store(false, std::memory_order_relaxed);
}

}  // namespace vergence
