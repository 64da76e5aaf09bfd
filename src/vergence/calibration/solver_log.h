// Ceres logs through glog; a command line must show vergence's own words, not "WARNING: Logging
// before InitGoogleLogging() ..." lines. SolverLogCapture collects what the solver logs while it
// is alive (a glog LogSink) so the caller can turn it into warnings. The first capture in a
// process where nobody has initialised glog initialises it quietly: nothing to stderr below
// FATAL and no log files. A host program that initialised glog itself keeps its settings (its
// own destinations still receive the messages; the capture sees them too).
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace vergence::calibration {

class SolverLogCapture {
 public:
  SolverLogCapture();
  ~SolverLogCapture();
  SolverLogCapture(const SolverLogCapture&) = delete;
  SolverLogCapture& operator=(const SolverLogCapture&) = delete;

  // WARNING and above, as "FILE:LINE: MESSAGE" (the solver's source file), in order.
  std::vector<std::string> Messages() const;

 private:
  struct Sink;
  std::unique_ptr<Sink> sink_;
};

// The captured messages as vergence warnings: rank-deficiency reports dropped when
// `covariance_failed` (the covariance warning already says it, in words), every other one
// prefixed "the solver (Ceres) reported: ". Repeats are reported once.
std::vector<std::string> SolverLogWarnings(const std::vector<std::string>& messages,
                                           bool covariance_failed);

}  // namespace vergence::calibration
