#include "vergence/paper/certify_check.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "vergence/control/point_status.h"
#include "vergence/geometry/perturb.h"
#include "vergence/io/rig_json.h"
#include "vergence/stability/map.h"
#include "vergence/util/error.h"
#include "vergence/util/format.h"

namespace vergence::paper {
namespace {

using stability::CellBounds;
using stability::CellLabel;

constexpr const char* kPerturbation = "inward=8,left.pitch=1";
constexpr int kMaxListed = 5;

// `fine` samples per cell of the axis, at the centres of its cell split in `fine` equal parts
// (the axis of one sample unchanged).
GridAxis CellCentres(const GridAxis& a, int fine) {
  if (a.n == 1) return a;
  const double part = a.Step() / fine;
  return GridAxis{CellBounds(a, 0).lo + 0.5 * part, CellBounds(a, a.n - 1).hi - 0.5 * part,
                  a.n * fine};
}

// The cell of the coarse axis that holds sample k of CellCentres(a, fine).
int CellOfSample(const GridAxis& a, int fine, int k) { return a.n == 1 ? 0 : k / fine; }

}  // namespace

CertifiedVolumeCheck CheckCertifiedRigVolume(const geometry::Rig& rig, int fine, int threads) {
  VERGENCE_CHECK(fine >= 1, "at least one sample per cell along each axis");
  CertifiedVolumeCheck out;
  out.fine = fine;
  stability::MapProblem& p = out.problem;
  p.planar = false;
  p.estimate = rig;
  p.truth = geometry::ApplyPerturbation(rig, kPerturbation);
  p.projection = control::Reduction::kDrop4;
  p.x = GridAxis{-0.5, 0.6, 64};
  p.y = GridAxis{-0.4, 0.4, 64};
  p.z = GridAxis{-0.2, 0.2, 64};
  stability::CertifyOptions co;
  co.min_cell = p.x.Step() / 8;
  co.threads = threads;
  out.certified = stability::CertifyMap(p, co);

  stability::MapOptions mo;
  mo.visibility = false;  // the certificate is about M, not about what the images hold
  mo.threads = threads;
  const GridAxis fx = CellCentres(p.x, fine), fy = CellCentres(p.y, fine),
                 fz = CellCentres(p.z, fine);
  const stability::StabilityMap dense =
      stability::RigMap(p.truth, p.estimate, p.projection, fx, fy, fz, mo);
  out.points = dense.Points();
  for (int64_t i = 0; i < dense.Points(); ++i) {
    const int ix = static_cast<int>(i % fx.n), iy = static_cast<int>((i / fx.n) % fy.n),
              iz = static_cast<int>(i / (static_cast<int64_t>(fx.n) * fy.n));
    const int64_t cell =
        (static_cast<int64_t>(CellOfSample(p.z, fine, iz)) * p.y.n + CellOfSample(p.y, fine, iy)) *
            p.x.n +
        CellOfSample(p.x, fine, ix);
    const auto label = static_cast<CellLabel>(out.certified.label[cell]);
    ++out.in_cells[static_cast<int>(label)];
    if (label == CellLabel::kUndecided) continue;
    ++out.checked;
    const bool agrees =
        label == CellLabel::kInvalid
            ? !dense.valid[i]
            : dense.valid[i] && (dense.stable[i] != 0) == (label == CellLabel::kProvedStable);
    if (agrees) continue;
    ++out.disagreements;
    if (static_cast<int>(out.first_disagreements.size()) < kMaxListed) {
      double x, y, z;
      dense.Position(i, &x, &y, &z);
      out.first_disagreements.push_back(util::Format(
          "(%.6f, %.6f, %.6f) in a cell proved %s: the kernel says %s", x, y, z,
          stability::ToString(label),
          dense.valid[i] ? (dense.stable[i] ? "stable" : "unstable")
                         : control::ToString(static_cast<control::PointStatus>(dense.reason[i]))));
    }
  }
  return out;
}

Section CertifiedVolumeSection(const std::string& rig_path, int threads) {
  const CertifiedVolumeCheck c =
      CheckCertifiedRigVolume(io::ReadVergenceRig(rig_path).rig, 4, threads);
  const stability::CertifiedMap& m = c.certified;
  std::ostringstream md;
  md << "## The certified rig volume against a dense float map\n\n"
     << "The 64³ volume of `reports/benchmarks.md` (`BM_CertifiedRigVolume/0`): the rig of "
     << rig_path << " as the controller's calibration, the truth with `" << kPerturbation
     << "`, drop4, x −0.5:0.6, y −0.4:0.4, z −0.2:0.2 m, continuous time, cells split down to "
     << util::Format("%.5f", m.options.min_cell)
     << " m. Its cells are compared with the float kernel on a map " << c.fine
     << "× as fine along each axis (" << c.fine * c.fine * c.fine
     << " samples a cell, at the centres of its equal parts; `paper/certify_check.h`): a sample "
        "in a proved cell must be valid with the cell's verdict, one in an invalid cell must be "
        "invalid.\n\n"
     << "| label | cells | dense samples in them |\n|---|---|---|\n";
  for (int k = 0; k < stability::kCellLabelCount; ++k) {
    md << "| " << stability::ToString(static_cast<stability::CellLabel>(k)) << " | " << m.cells[k]
       << " | " << c.in_cells[k] << " |\n";
  }
  md << "\nDense samples: " << c.points << "; checked (in decided cells): " << c.checked
     << "; disagreements: "
     << (c.disagreements == 0 ? "0" : "**" + std::to_string(c.disagreements) + "**")
     << " (must be 0).\n\n";
  for (const std::string& d : c.first_disagreements) md << "- " << d << "\n";
  if (!c.first_disagreements.empty()) md << "\n";
  Section s;
  s.markdown = md.str();
  return s;
}

}  // namespace vergence::paper
