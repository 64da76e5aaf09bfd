// The paper's experiments (its Experiments section) in simulation: the servo loop on the paper-like
// rig with rendered images, tracking, the robot's inner servo and latency (sim/), and the stability
// map validated by simulation. Writes its figures into out_dir and returns its section of the
// report with its rows of the claims table and the toolkit's own checks.
#pragma once

#include <string>
#include <vector>

#include "vergence/geometry/rig.h"
#include "vergence/paper/report_text.h"

namespace vergence::paper {

struct ServoExperimentInputs {
  geometry::Rig rig;  // the paper-like rig (exact calibration)
  std::string rig_path;
  std::string out_dir;
  double band_lo_deg = NAN, band_hi_deg = NAN;  // Figure 7 band of the sampled analysis
  int threads = 0;
};

Section ServoExperiments(const ServoExperimentInputs& in);

}  // namespace vergence::paper
