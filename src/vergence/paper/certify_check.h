// The certified rig volume that reports/benchmarks.md times (the paper rig with both cameras
// turned 8° inward and the left one pitched 1°, drop4, 64³ over x −0.5:0.6, y −0.4:0.4,
// z −0.2:0.2 m, continuous time, cells split down to 1/8 of the x step), checked against the
// float kernel on a dense map at `fine` times the resolution of its cells: `fine`³ samples at
// the centres of a regular subdivision of every cell. A proved cell proves M defined at every
// point and the verdict there, so a sample the kernel calls invalid or of the other verdict
// is a disagreement; a cell proved invalid lies behind a true camera, so a sample where the
// kernel finds M defined is one too. The reproduction report states the counts.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "vergence/geometry/rig.h"
#include "vergence/paper/report_text.h"
#include "vergence/stability/certify.h"

namespace vergence::paper {

struct CertifiedVolumeCheck {
  stability::MapProblem problem;
  stability::CertifiedMap certified;
  int fine = 4;
  int64_t points = 0;  // dense samples, fine³ a cell
  // Samples in cells of each label (index: stability::CellLabel); those in undecided cells are
  // not compared.
  std::array<int64_t, stability::kCellLabelCount> in_cells{};
  int64_t checked = 0;        // samples in proved stable, proved unstable or invalid cells
  int64_t disagreements = 0;  // of those, where the kernel contradicts the cell's label
  std::vector<std::string> first_disagreements;  // where (at most 5), for the report
};

// Certifies the volume (`threads`: 0 all) and compares it with the dense map. `rig` is the
// estimate (data/rigs/paper.json); the true rig is it perturbed as above.
CertifiedVolumeCheck CheckCertifiedRigVolume(const geometry::Rig& rig, int fine, int threads);

// The report's section: the volume, its labels and the counts (no timings: the section
// regenerates identically).
Section CertifiedVolumeSection(const std::string& rig_path, int threads);

}  // namespace vergence::paper
