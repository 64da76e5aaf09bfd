#include "vergence/util/progress.h"

#include <unistd.h>

#include <cstdio>

namespace vergence {

Progress::Progress(std::string label, int64_t total, bool enabled)
    : label_(std::move(label)),
      total_(total),
      active_(enabled && ::isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

Progress::~Progress() { Finish(); }

void Progress::Update(int64_t done) {
  if (!active_) return;
  const auto now = std::chrono::steady_clock::now();
  if (done < total_ && now - last_ < std::chrono::milliseconds(200)) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double frac = total_ > 0 ? static_cast<double>(done) / total_ : 1.0;
  const double eta = frac > 0 ? elapsed * (1 - frac) / frac : 0.0;
  std::fprintf(stderr, "\r%s: %lld/%lld (%3.0f%%) elapsed %.1fs eta %.1fs   ", label_.c_str(),
               static_cast<long long>(done), static_cast<long long>(total_), 100 * frac, elapsed,
               eta);
  std::fflush(stderr);
}

void Progress::Finish() {
  if (!active_) return;
  Update(total_);
  std::fprintf(stderr, "\n");
  active_ = false;
}

}  // namespace vergence
