// Progress reporting for long runs: a live line on a terminal, silence in pipes.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace vergence {

class Progress {
 public:
  // Shows progress on stderr only when stderr is a terminal and `enabled`.
  Progress(std::string label, int64_t total, bool enabled = true);
  ~Progress();
  // Thread-compatible: call from one thread.
  void Update(int64_t done);
  void Finish();

 private:
  std::string label_;
  int64_t total_;
  bool active_;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace vergence
