#include "vergence/evidence/time_offset_evidence.h"

#include <chrono>
#include <cmath>
#include <memory>
#include <random>

#include "vergence/calibration/calibrate.h"
#include "vergence/calibration/simulate.h"
#include "vergence/calibration/trajectory.h"
#include "vergence/util/error.h"
#include "vergence/util/progress.h"

namespace vergence::evidence {
namespace {

// The indices of SeedUse::kSimulation this experiment draws from (the planner's logs use the
// low ones).
constexpr int kLogIndex = 62;
constexpr int kOffsetIndex = 63;

double MeanCentreErrorMm(const geometry::Rig& estimate, const geometry::Rig& truth) {
  double sum = 0;
  for (size_t i = 0; i < truth.cameras.size(); ++i) {
    sum += calibration::CentreError(estimate.cameras[i], truth.cameras[i]);
  }
  return 1e3 * sum / static_cast<double>(truth.cameras.size());
}

calibration::CalibrationData DataOf(const calibration::SimulatedLog& sim) {
  calibration::CalibrationData data = calibration::FromMotionLog(sim.log);
  data.trajectory = std::make_shared<const calibration::TrajectoryInterpolant>(sim.trajectory);
  return data;
}

}  // namespace

void TimeOffsetEvidenceOptions::Check() const {
  const EvidenceSeeds set = SeedsOf(seed_set);
  Require(seeds >= 1 && seeds <= set.count, Parameter{"seeds"},
          "must be within 1.." + std::to_string(set.count));
  Require(samples >= 20, Parameter{"samples"}, "must be >= 20");
  Require(std::isfinite(speed_m_s) && speed_m_s > 0, Parameter{"speed"}, "must be > 0 (m/s)");
  Require(std::isfinite(max_abs_offset_s) && max_abs_offset_s >= 0 && max_abs_offset_s < 0.2,
          Parameter{"max_abs_offset"}, "must be within [0, 0.2) s");
  Require(std::isfinite(trajectory_rate_hz) && trajectory_rate_hz > 0, Parameter{"trajectory_rate"},
          "must be > 0 (Hz)");
}

TimeOffsetEvidence MeasureTimeOffsetEvidence(const geometry::Rig& truth,
                                             const TimeOffsetEvidenceOptions& options) {
  options.Check();
  const auto t0 = std::chrono::steady_clock::now();
  TimeOffsetEvidence out;
  out.options = options;
  const EvidenceSeeds set = SeedsOf(options.seed_set);
  Progress progress("time offset", options.seeds, options.progress);
  double z2 = 0, est2 = 0, zero2 = 0;
  for (int e = 0; e < options.seeds; ++e) {
    const uint64_t experiment = set.first + static_cast<uint64_t>(e);
    const geometry::Rig nominal =
        EvidenceNominal(truth, EvidenceSeed(experiment, SeedUse::kNominal));
    std::mt19937_64 rng(EvidenceSeed(experiment, SeedUse::kSimulation, kOffsetIndex));
    TimeOffsetRow row;
    row.experiment = experiment;
    row.truth_s = std::uniform_real_distribution<double>(-options.max_abs_offset_s,
                                                         options.max_abs_offset_s)(rng);
    calibration::SimulateOptions so;
    so.samples = options.samples;
    so.noise_px = options.noise_px;
    so.trajectory_rate_hz = options.trajectory_rate_hz;
    so.speed_m_s = options.speed_m_s;
    so.seed = EvidenceSeed(experiment, SeedUse::kSimulation, kLogIndex);
    so.time_offset_s = row.truth_s;
    const calibration::SimulatedLog shifted = calibration::SimulateLog(truth, so);
    so.time_offset_s = 0;
    const calibration::SimulatedLog zero = calibration::SimulateLog(truth, so);
    calibration::CalibrateOptions co;
    co.time_offset.mode = calibration::TimeOffsetMode::kEstimate;
    const calibration::CalibrateSummary est = calibration::Calibrate(DataOf(shifted), &nominal, co);
    co.time_offset.mode = calibration::TimeOffsetMode::kNone;
    const calibration::CalibrateSummary ign = calibration::Calibrate(DataOf(shifted), &nominal, co);
    const calibration::CalibrateSummary z = calibration::Calibrate(DataOf(zero), &nominal, co);
    row.estimate_s = est.time_offset.seconds;
    row.std_s = est.time_offset.std_s;
    row.centre_estimated_mm = MeanCentreErrorMm(est.rig, truth);
    row.centre_zero_mm = MeanCentreErrorMm(z.rig, truth);
    row.centre_ignored_mm = MeanCentreErrorMm(ign.rig, truth);
    double bias = 0;
    for (double b : ign.time_offset.effect_mm) bias += b;
    row.bias_figure_mm = ign.time_offset.effect_mm.empty()
                             ? NAN
                             : bias / static_cast<double>(ign.time_offset.effect_mm.size());
    const double err = row.estimate_s - row.truth_s;
    out.max_error_ms = std::max(out.max_error_ms, 1e3 * std::abs(err));
    z2 += (err / row.std_s) * (err / row.std_s);
    est2 += row.centre_estimated_mm * row.centre_estimated_mm;
    zero2 += row.centre_zero_mm * row.centre_zero_mm;
    out.bias_within_30 +=
        std::abs(row.bias_figure_mm - row.centre_ignored_mm) <= 0.3 * row.centre_ignored_mm;
    out.rows.push_back(row);
    progress.Add();
  }
  progress.Finish();
  out.z_rms = std::sqrt(z2 / options.seeds);
  out.centre_ratio = std::sqrt(est2 / zero2);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace vergence::evidence
