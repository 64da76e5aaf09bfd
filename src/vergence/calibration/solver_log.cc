#include "vergence/calibration/solver_log.h"

#include <glog/logging.h>

#include <algorithm>
#include <mutex>

namespace vergence::calibration {
namespace {

// glog, initialised once for a process that did not: quiet on stderr, no files.
void QuietGlogOnce() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (google::IsGoogleLoggingInitialized()) return;
    FLAGS_logtostderr = false;
    FLAGS_alsologtostderr = false;
    FLAGS_stderrthreshold = google::GLOG_FATAL;
    for (google::LogSeverity s :
         {google::GLOG_INFO, google::GLOG_WARNING, google::GLOG_ERROR, google::GLOG_FATAL}) {
      google::SetLogDestination(s, "");
    }
    google::InitGoogleLogging("vergence");
  });
}

}  // namespace

struct SolverLogCapture::Sink : google::LogSink {
  void send(google::LogSeverity severity, const char* /*full_filename*/, const char* base_filename,
            int line, const google::LogMessageTime& /*time*/, const char* message,
            size_t message_len) override {
    if (severity < google::GLOG_WARNING) return;
    std::lock_guard<std::mutex> lock(mutex);
    messages.push_back(std::string(base_filename) + ":" + std::to_string(line) + ": " +
                       std::string(message, message_len));
  }
  mutable std::mutex mutex;
  std::vector<std::string> messages;
};

SolverLogCapture::SolverLogCapture() : sink_(std::make_unique<Sink>()) {
  QuietGlogOnce();
  google::AddLogSink(sink_.get());
}

SolverLogCapture::~SolverLogCapture() { google::RemoveLogSink(sink_.get()); }

std::vector<std::string> SolverLogCapture::Messages() const {
  std::lock_guard<std::mutex> lock(sink_->mutex);
  return sink_->messages;
}

std::vector<std::string> SolverLogWarnings(const std::vector<std::string>& messages,
                                           bool covariance_failed) {
  std::vector<std::string> out;
  for (const std::string& m : messages) {
    if (covariance_failed && m.find("rank deficient") != std::string::npos) continue;
    std::string w = "the solver (Ceres) reported: " + m.substr(m.find(": ") + 2);
    if (std::find(out.begin(), out.end(), w) == out.end()) out.push_back(w);
  }
  return out;
}

}  // namespace vergence::calibration
