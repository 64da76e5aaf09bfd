// The clock offset's evidence for reports/calibration.md (docs/method.md, "Clock offset"):
// simulated continuous-motion logs of the paper-like rig with a known offset δ, calibrated with
// δ estimated, with δ ignored, and the same motion and noise recorded with δ = 0.
//
// Per experiment (seeds of `seed_set`, EvidenceSeed with the experiment's nominal rig as the
// planner's evidence draws it): δ uniform in [-max_abs_offset_s, max_abs_offset_s], a log of
// `samples` images every 0.054 s while the tracked point moves at `speed_m_s` along the
// simulator's Lissajous curve in the 24 cm cube, the trajectory at `trajectory_rate_hz`,
// `noise_px` pixel noise; each calibration from the nominal rig with known intrinsics.
#pragma once

#include <cstdint>
#include <vector>

#include "vergence/evidence/plan_evidence.h"
#include "vergence/geometry/rig.h"

namespace vergence::evidence {

struct TimeOffsetEvidenceOptions {
  int seeds = 20;
  EvidenceSeedSet seed_set = EvidenceSeedSet::kHeldOut;
  int samples = 300;
  double speed_m_s = 0.15;
  double max_abs_offset_s = 0.05;
  double trajectory_rate_hz = 250;
  double noise_px = 0.3;
  bool progress = false;
  void Check() const;  // InputError naming the field
};

struct TimeOffsetRow {
  uint64_t experiment = 0;
  double truth_s = 0, estimate_s = 0, std_s = 0;
  // Mean over the cameras of the centre error (mm): δ estimated, the δ = 0 log, δ ignored; and
  // the report's bias figure with δ ignored (the mean of its centre_effect_mm).
  double centre_estimated_mm = 0, centre_zero_mm = 0, centre_ignored_mm = 0, bias_figure_mm = 0;
};

struct TimeOffsetEvidence {
  TimeOffsetEvidenceOptions options;
  std::vector<TimeOffsetRow> rows;
  double max_error_ms = 0;  // max |estimate - truth|
  double z_rms = 0;         // RMS of (estimate - truth) / σ
  double centre_ratio = 0;  // RMS centre error estimated / RMS of the δ = 0 logs
  int bias_within_30 = 0;   // experiments whose bias figure is within 30 % of the error
  double seconds = 0;
};

TimeOffsetEvidence MeasureTimeOffsetEvidence(const geometry::Rig& truth,
                                             const TimeOffsetEvidenceOptions& options);

}  // namespace vergence::evidence
