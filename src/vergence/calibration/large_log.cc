// What a calibration will take, said before solving (calibrate.h: EstimateCalibration), and the
// choice between Ceres' problem and the streaming normal equations (streaming.h).
//
// The figures are measured on the development machine (reports/benchmarks.md, "Calibration of
// whole recordings"): the peak resident memory of the whole `vergence calibrate` command
// (reading the files included) per observation and per sample, and its CPU time per
// observation.
#include <cstdio>
#include <fstream>
#include <string>

#include "vergence/calibration/calibrate.h"
#include "vergence/util/format.h"
#include "vergence/util/suggest.h"

namespace vergence::calibration {
namespace {

// Streaming: the slopes of the peak resident memory of `calibrate --board --refine intrinsics`
// on the simulated board recordings of 1.44 M and 5.04 M observations (72 a pose; 145.2 MB and
// 462.1 MB): 88 bytes an observation, of which about 3 the robot pose of its sample, over
// about 20 MB for the program and its libraries.
constexpr double kStreamingBytesPerObservation = 85;
constexpr double kStreamingBytesPerSample = 200;
constexpr double kBaseBytes = 20e6;
// Time: the CPU time of the 5.04 M run, 86.8 s, is 17.2 µs an observation, divided among the
// threads (an idle machine; the run itself took 95.7 s on 2 threads beside other work).
constexpr double kStreamingCpuSecondsPerObservation = 17.2e-6;
// Ceres: 42 s for the 2 M observations of a 1 M-sample two-camera log, one thread.
constexpr double kCeresSecondsPerObservation = 21e-6;

// MemAvailable of /proc/meminfo in bytes; 0 when it cannot be read.
uint64_t MemAvailableBytes() {
  std::ifstream f("/proc/meminfo");
  std::string line;
  while (std::getline(f, line)) {
    unsigned long long kb = 0;
    if (std::sscanf(line.c_str(), "MemAvailable: %llu kB", &kb) == 1) return 1024ull * kb;
  }
  return 0;
}

constexpr Solver kAllSolvers[] = {Solver::kAuto, Solver::kCeres, Solver::kStreaming};

}  // namespace

Solver ParseSolver(const std::string& text) {
  std::vector<std::string> names;
  for (Solver s : kAllSolvers) names.push_back(ToString(s));
  return kAllSolvers[util::ParseChoice("solver", text, names)];
}

std::string ToString(Solver solver) {
  switch (solver) {
    case Solver::kAuto:
      return "auto";
    case Solver::kCeres:
      return "ceres";
    case Solver::kStreaming:
      return "streaming";
  }
  return "?";
}

CalibrationEstimate EstimateCalibration(const CalibrationData& data, const geometry::Rig* init,
                                        const CalibrateOptions& options) {
  CalibrationEstimate e;
  e.observations = static_cast<int64_t>(data.observations.size());
  e.samples = static_cast<int64_t>(data.positions.size());
  e.solver = options.solver;
  if (e.solver == Solver::kAuto) {
    // The clock offset, when estimated, is a parameter of the Ceres problem only.
    const bool timed = options.time_offset.mode == TimeOffsetMode::kEstimate;
    e.solver = !timed && e.observations >= options.streaming_min_observations ? Solver::kStreaming
                                                                              : Solver::kCeres;
  }
  bool all_intrinsics = init != nullptr;
  for (int i = 0; init && i < static_cast<int>(init->cameras.size()); ++i) {
    all_intrinsics = all_intrinsics && init->cameras[i].has_intrinsics;
  }
  const Refine refine =
      options.refine ? *options.refine : (all_intrinsics ? Refine::kNone : Refine::kAll);
  const bool k = refine == Refine::kIntrinsics || refine == Refine::kAll;
  const bool d = refine == Refine::kDistortion || refine == Refine::kAll;
  e.parameters = data.num_cameras * (6 + (k ? 4 : 0) + (d ? 5 : 0));
  if (!data.board_points.empty()) {
    e.parameters += 6;
  } else if (data.has_orientations) {
    e.parameters += 3 * data.num_points;
  }
  const double n = static_cast<double>(e.observations);
  const int threads = std::max(1, options.threads);
  if (e.solver == Solver::kStreaming) {
    e.bytes = kBaseBytes + kStreamingBytesPerObservation * n +
              kStreamingBytesPerSample * static_cast<double>(e.samples);
    e.seconds = kStreamingCpuSecondsPerObservation * n / threads;
  } else {
    // The Ceres path's own figure (CalibrateOptions::bytes_per_observation).
    e.bytes = options.bytes_per_observation * n;
    e.seconds = kCeresSecondsPerObservation * n;
  }
  e.limit = options.max_memory               ? options.max_memory
            : options.memory_available_bytes ? options.memory_available_bytes
                                             : MemAvailableBytes();
  return e;
}

std::string CalibrationEstimate::Describe() const {
  return std::to_string(observations) + " observations of " + std::to_string(samples) +
         " samples, up to " + std::to_string(parameters) + " parameters, " + ToString(solver) +
         " solver: about " + util::Format("%.3g", bytes / 1e9) + " GB and " +
         util::Format("%.2g", seconds) + " s" +
         (limit ? " (" + util::Format("%.3g", limit / 1e9) + " GB allowed)" : std::string());
}

}  // namespace vergence::calibration
