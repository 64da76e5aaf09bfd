#include "vergence/paper/paper_report.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <map>
#include <numbers>
#include <sstream>
#include <thread>
#include <vector>

#include "vergence/batch/manifest.h"
#include "vergence/batch/runner.h"
#include "vergence/calibration/calibrate.h"
#include "vergence/calibration/simulate.h"
#include "vergence/evidence/calibration_markdown.h"
#include "vergence/geometry/perturb.h"
#include "vergence/io/motions_csv.h"
#include "vergence/io/rig_json.h"
#include "vergence/paper/certify_check.h"
#include "vergence/paper/identified_robot.h"
#include "vergence/paper/index_page.h"
#include "vergence/paper/report_text.h"
#include "vergence/paper/servo_experiments.h"
#include "vergence/report/calibration_report.h"
#include "vergence/report/map_output.h"
#include "vergence/report/plot.h"
#include "vergence/stability/closed_loop.h"
#include "vergence/stability/compare.h"
#include "vergence/stability/discrete.h"
#include "vergence/stability/map.h"
#include "vergence/stability/margin.h"
#include "vergence/stability/probability.h"
#include "vergence/util/atomic_file.h"
#include "vergence/util/error.h"
#include "vergence/util/format.h"
#include "vergence/util/parallel.h"
#include "vergence/util/progress.h"
#include "vergence/util/units.h"

namespace vergence::paper {

using namespace vergence::report;  // figures and map outputs

namespace {

constexpr double kDeg = util::kDegToRad;

// The paper's Figure 2 grid (notes: 601 x 600 over x in [-3, 3], z in [0.05, 6], L = 2).
const GridAxis kFigX{-3, 3, 601};
const GridAxis kFigZ{0.05, 6, 600};

int ResolveThreadsForReport(int threads) { return util::ResolveThreads(threads); }

// Appends a section to the report, its claims to the paper's table and its checks to the
// toolkit's.
void AppendSection(Section section, std::ostringstream& md, Section* tables) {
  md << section.markdown;
  tables->claims.insert(tables->claims.end(), std::make_move_iterator(section.claims.begin()),
                        std::make_move_iterator(section.claims.end()));
  tables->checks.insert(tables->checks.end(), std::make_move_iterator(section.checks.begin()),
                        std::make_move_iterator(section.checks.end()));
}

// Figure 2: alpha = -15 (outward) and +15 (inward), with the analytic bounds.
Section Figure2Section(const PaperReportOptions& o) {
  std::ostringstream md;
  md << "## Figure 2: stability regions for rotated cameras\n\n"
     << "Cameras at x = -1 and x = +1 (baseline L = 2), optical axes along +z when unrotated; "
        "the true cameras are rotated by alpha (inward: theta = (alpha, -alpha)), the "
        "controller's calibration is unrotated. Colour: smallest real part of the eigenvalues "
        "of M; hatched: unstable; grey: M undefined (a point behind a camera). Dashed: the "
        "paper's analytic bound. Grid: x "
     << kFigX.ToString() << ", z " << kFigZ.ToString() << ".\n\n";
  struct Fig2 {
    double alpha_deg;
    std::string file;
  };
  const Fig2 figs[] = {{-15, "fig2_outward_15.png"}, {15, "fig2_inward_15.png"}};
  md << "| alpha | bound | agreement | IoU | disagreeing points | farthest from bound (L) |\n"
     << "|---|---|---|---|---|---|\n";
  std::vector<stability::CompareBoundsResult> fig_results;
  for (const Fig2& f : figs) {
    stability::CompareBoundsOptions co;
    co.baseline = 2.0;
    co.alpha = f.alpha_deg * kDeg;
    co.x = kFigX;
    co.z = kFigZ;
    co.map.threads = o.threads;
    co.map.eigenvalues = true;
    stability::CompareBoundsResult r = stability::CompareBounds(co);
    char title[160];
    std::snprintf(title, sizeof(title), "Figure 2: %s rotation alpha = %g deg (L = 2)",
                  f.alpha_deg > 0 ? "inward" : "outward", f.alpha_deg);
    const Plot plot = CompareBoundsPlot(r, co, title);
    WriteFigure(o.out_dir, f.file, plot.RenderPng(), {plot});
    md << "| " << f.alpha_deg << " deg | " << (f.alpha_deg > 0 ? "circle (21)" : "lines") << " | "
       << util::Format("%.6f", r.agreement) << " | " << util::Format("%.6f", r.iou) << " | "
       << r.disagreeing << " | " << util::Format("%.3g", r.disagreeing_max_distance) << " |\n";
    fig_results.push_back(std::move(r));
  }
  md << "\n![outward 15 deg](fig2_outward_15.png) ![inward 15 deg](fig2_inward_15.png)\n\n";
  return {md.str(), {}, {}};
}

// compare-bounds over alpha.
Section CompareBoundsSection(const PaperReportOptions& o) {
  std::ostringstream md;
  std::vector<Claim> claims;
  md << "## Numeric maps against the analytic bounds\n\n"
     << "`vergence compare-bounds --baseline 2 --alpha A --x=-3:3:601 --z 0.05:6:600` for each "
        "alpha. *Agreement*: fraction of grid points where the numeric criterion (every "
        "eigenvalue of M has a positive real part) and the analytic region agree. "
        "*Beyond one cell*: disagreeing points farther from the analytic boundary than one grid "
        "cell diagonal ("
     << util::Format("%.4f", std::hypot(kFigX.Step(), kFigZ.Step()) / 2.0) << " L).\n\n"
     << "| alpha (deg) | rotation | points | agreement | IoU | disagreeing | beyond one cell | "
        "farthest (L) |\n|---|---|---|---|---|---|---|---|\n";
  bool all_within_cell = true;
  bool exact_10_15 = true;
  for (double a : {-20.0, -15.0, -10.0, -5.0, 5.0, 10.0, 15.0, 20.0}) {
    stability::CompareBoundsOptions co;
    co.baseline = 2.0;
    co.alpha = a * kDeg;
    co.x = kFigX;
    co.z = kFigZ;
    co.map.threads = o.threads;
    const stability::CompareBoundsResult r = stability::CompareBounds(co);
    all_within_cell = all_within_cell && r.disagreeing_beyond_one_cell == 0;
    if (std::abs(a) == 10 || std::abs(a) == 15) exact_10_15 = exact_10_15 && r.disagreeing == 0;
    md << "| " << a << " | " << (a > 0 ? "inward" : "outward") << " | " << r.points << " | "
       << util::Format("%.6f", r.agreement) << " | " << util::Format("%.6f", r.iou) << " | "
       << r.disagreeing << " | " << r.disagreeing_beyond_one_cell << " | "
       << util::Format("%.3g", r.disagreeing_max_distance) << " |\n";
  }
  md << "\n";
  claims.push_back(
      {"Inward rotation alpha: stable exactly inside the circle (eq. 21); outward: "
       "above both lines",
       "Calibration Sensitivity (analysis), eq. 21, Figure 2",
       all_within_cell ? "every disagreement (if any) lies within one grid cell of "
                         "the analytic boundary, alpha = +-5..20 deg"
                       : "disagreements farther than one grid cell exist (see table)",
       all_within_cell});
  // The notes' sharper check: not one grid point disagrees at the angles Figure 2 uses.
  std::vector<ToolkitCheck> checks;
  checks.push_back(
      {"The numeric criterion (every eigenvalue of M with a positive real part) "
       "agrees with eq. 21 and the lines at every point of the 601 x 600 grid for "
       "alpha = +-10, +-15 deg",
       exact_10_15 ? "0 disagreeing points at +-10 and +-15 deg"
                   : "some grid points disagree (see table)",
       exact_10_15});
  return {md.str(), std::move(claims), std::move(checks)};
}

// The estimated baseline only scales M.
Section EstimatedBaselineSection(const PaperReportOptions& o) {
  std::ostringstream md;
  std::vector<Claim> claims;
  md << "## The estimated baseline does not change the stable set\n\n"
     << "The paper shows M = l_hat M' : the estimated baseline scales M and so cannot change the "
        "signs of the eigenvalues' real parts. Maps for inward alpha = 15 deg (true L = 2) with "
        "the controller's baseline l_hat varied:\n\n"
     << "| l_hat | stable points | points differing from l_hat = 2 |\n|---|---|---|\n";
  stability::PlanarProblem p;
  p.truth = {2.0, 15 * kDeg, -15 * kDeg};
  p.estimate = {2.0, 0, 0};
  stability::MapOptions mo;
  mo.threads = o.threads;
  const stability::StabilityMap ref = stability::PlanarMap(p, kFigX, kFigZ, mo);
  int64_t max_diff = 0;
  for (double lh : {0.5, 1.0, 2.0, 3.0, 8.0}) {
    p.estimate.baseline = lh;
    const stability::StabilityMap m = stability::PlanarMap(p, kFigX, kFigZ, mo);
    int64_t diff = 0;
    for (int64_t i = 0; i < m.Points(); ++i) diff += m.stable[i] != ref.stable[i];
    max_diff = std::max(max_diff, diff);
    md << "| " << lh << " | " << m.StablePoints() << " | " << diff << " |\n";
  }
  md << "\n";
  claims.push_back({"The estimated baseline l_hat does not change the stability region",
                    "Calibration Sensitivity (analysis), eq. 20 (M = l_hat M')",
                    std::to_string(max_diff) + " points differ over l_hat in {0.5, 1, 2, 3, 8}",
                    max_diff == 0});
  return {md.str(), std::move(claims), {}};
}

// Exact calibration: M = I everywhere (every reduction).
Section ExactCalibrationSection() {
  std::vector<Claim> claims;
  geometry::Rig rig;
  for (int i = 0; i < 2; ++i) {
    geometry::Camera c;
    c.name = i == 0 ? "left" : "right";
    // Diagonal baseline (x and y) so that every drop reduction keeps depth information.
    c.c = Eigen::Vector3d(i == 0 ? -0.15 : 0.15, i == 0 ? -0.1 : 0.1, 0);
    c.R =
        geometry::RotX((i == 0 ? 1 : -1) * 0.1) * geometry::RotY(-(i == 0 ? 1 : -1) * 9.46 * kDeg);
    c.has_extrinsics = true;
    rig.cameras.push_back(c);
  }
  const auto v = geometry::MakeViews(rig);
  double worst = 0;
  int64_t evaluated = 0;
  for (control::Reduction pr :
       {control::Reduction::kDrop1, control::Reduction::kDrop2, control::Reduction::kDrop3,
        control::Reduction::kDrop4, control::Reduction::kPosition, control::Reduction::kFull}) {
    for (int ix = 0; ix < 21; ++ix) {
      for (int iy = 0; iy < 21; ++iy) {
        for (int iz = 0; iz < 21; ++iz) {
          const Eigen::Vector3d r(-0.2 + 0.02 * ix, -0.2 + 0.02 * iy, 0.6 + 0.03 * iz);
          stability::ClosedLoop cl;
          if (!stability::ComputeClosedLoop(v, v, pr, r, &cl)) continue;
          ++evaluated;
          worst = std::max(worst, (cl.M() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff());
        }
      }
    }
  }
  claims.push_back({"Exact calibration gives e' = -k e (M = I) for every reduction",
                    "A Visual Feedback Controller, eqs. 10-12",
                    "max abs(M - I) = " + util::Format("%.2e", worst) + " over " +
                        std::to_string(evaluated) + " (point, reduction) pairs of a 0.3 m rig",
                    worst < 1e-9});
  return {"", std::move(claims), {}};
}

// Sampling and delay (eq. 22) at exact calibration.
Section SampledDelaySection() {
  std::ostringstream md;
  std::vector<Claim> claims;
  md << "## Sampling and delay (eq. 22)\n\n"
     << "Exact calibration (M = I), loop period T = 0.063 s (54 ms computing + 5 ms "
        "transmitting + 4 ms robot response), proportional control applied d samples late: "
        "characteristic polynomial x^(d+1) - x^d + T k. k_max: largest stable gain; k_osc: "
        "largest gain without oscillation (dominant roots real and non-negative). d <= 1 in "
        "closed form, d >= 2 by bracketing and bisection on the Schur-Cohn test.\n\n"
     << "| delay d (samples) | k_max (1/s) | k_osc (1/s) |\n|---|---|---|\n";
  double kosc_d1 = 0, kmax_d1 = 0;
  for (int d = 0; d <= 3; ++d) {
    stability::SampledOptions so;
    so.period = 0.063;
    so.delay = d;
    const std::complex<double> one(1.0, 0.0);
    const stability::GainBounds g = stability::ComputeGainBounds(so, &one, 1);
    if (d == 1) {
      kosc_d1 = g.k_osc;
      kmax_d1 = g.k_max;
    }
    md << "| " << d << " | " << util::Format("%.4f", g.k_max) << " | "
       << util::Format("%.4f", g.k_osc) << " |\n";
  }
  md << "\n";
  claims.push_back(
      {"t = 0.063 s, one sample of delay: no oscillation for k < 3.97 (t k <= 1/4); "
       "stable for t k < 1",
       "Experiments: Stability, eq. 22",
       "k_osc = " + util::Format("%.4f", kosc_d1) + ", k_max = " + util::Format("%.4f", kmax_d1),
       std::abs(kosc_d1 - 3.97) < 0.005 && std::abs(kmax_d1 - 1 / 0.063) < 1e-6});
  return {md.str(), std::move(claims), {}};
}

// Figure 7: inward rotation after calibration, gain 1.0 vs 0.5.
Section Figure7Section(const PaperReportOptions& o, double* band_lo, double* band_hi) {
  std::ostringstream md;
  std::vector<Claim> claims;
  const std::string rig_path = o.data_dir + "/rigs/paper.json";
  const io::RigFile rf = io::ReadVergenceRig(rig_path);
  stability::MapProblem base;
  base.planar = false;
  base.estimate = base.truth = rf.rig;
  stability::SampledOptions so;
  so.period = 0.063;
  so.delay = 1;
  // Eigenvalues of M at the target (the origin) with both cameras turned inward by a.
  auto eig_at = [&](double a_deg, std::array<std::complex<double>, 3>* ev) {
    stability::MapProblem p = base;
    geometry::PerturbInward(&p.truth, a_deg);
    int dim = 0;
    return stability::PointEigenvalues(p, 0, 0, 0, ev, &dim);
  };
  auto stable_with = [&](double a_deg, double gain) {
    std::array<std::complex<double>, 3> ev;
    if (!eig_at(a_deg, &ev)) return false;
    for (const auto& l : ev) {
      if (!(l.real() > 0)) return false;
    }
    stability::SampledOptions s = so;
    s.gain = gain;
    return stability::AnalyseEigenvalues(s, ev.data(), 3).stable;
  };
  auto in_band = [&](double a) { return !stable_with(a, 1.0) && stable_with(a, 0.5); };
  // Scan, then refine both edges by bisection.
  const double step = 0.01;
  double lo = NAN, hi = NAN;
  for (double a = 0; a <= 20; a += step) {
    if (in_band(a)) {
      if (std::isnan(lo)) lo = a;
      hi = a;
    } else if (!std::isnan(lo)) {
      break;
    }
  }
  auto refine = [&](double inside, double outside) {
    for (int it = 0; it < 40; ++it) {
      const double mid = 0.5 * (inside + outside);
      (in_band(mid) ? inside : outside) = mid;
    }
    return inside;
  };
  // Continuous-time limit: the target leaves the region where all Re(lambda) > 0.
  auto cont_stable = [&](double a) {
    std::array<std::complex<double>, 3> ev;
    if (!eig_at(a, &ev)) return false;
    return ev[0].real() > 0 && ev[1].real() > 0 && ev[2].real() > 0;
  };
  double c_in = 0, c_out = 30;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (c_in + c_out);
    (cont_stable(mid) ? c_in : c_out) = mid;
  }
  md << "## Figure 7: cameras rotated inward after calibration\n\n"
     << "The paper-like rig (`" << rig_path << "`: cameras 0.3 m apart, 0.9 m from the target "
     << "at the origin, verging on it) is calibrated exactly; then both cameras turn inward by "
        "alpha. At the target, with T = 0.063 s and one sample of delay, each eigenvalue "
        "lambda of M enters the sampled loop as T k lambda.\n\n";
  const bool found = !std::isnan(lo);
  if (found) {
    lo = lo > 0 ? refine(lo, lo - step) : 0.0;
    hi = refine(hi, hi + step);
    std::array<std::complex<double>, 3> e_lo, e_hi;
    eig_at(lo, &e_lo);
    eig_at(hi, &e_hi);
    md << "| quantity | value |\n|---|---|\n"
       << "| gain 1.0 unstable while gain 0.5 is stable | alpha in [" << util::Format("%.3f", lo)
       << ", " << util::Format("%.3f", hi) << "] deg |\n"
       << "| largest eigenvalue of M at the band's edges | " << util::Format("%.2f", e_lo[2].real())
       << " and " << util::Format("%.2f", e_hi[2].real())
       << " (1/T = " << util::Format("%.2f", 1 / 0.063)
       << ", 2/T = " << util::Format("%.2f", 2 / 0.063) << ") |\n"
       << "| continuous-time limit (target leaves the stable region) | alpha = "
       << util::Format("%.3f", c_in) << " deg (half the angle the baseline subtends: "
       << util::Format("%.3f", std::atan(0.15 / 0.9) * 180 / std::numbers::pi) << " deg) |\n\n"
       << "The paper reports the effect at about 10 deg of inward rotation on its rig. In this "
          "idealised geometry the continuous-time limit is at "
       << util::Format("%.2f", c_in)
       << " deg, and the sampled loop at gain 1.0 fails first, where the largest eigenvalue "
          "passes 1/(T k) = 15.87: the band above. The paper's rig, its calibration and its "
          "exact rotation are not known to better than \"about 10 deg\", so the location of "
          "the band differs; the mechanism (a large lambda scales T k) is the same.\n\n";
  } else {
    md << "No rotation makes gain 1.0 unstable while gain 0.5 stays stable (scan 0..20 deg).\n\n";
  }
  if (found) {
    // The claim's row comes with the simulated loop at the band's middle (servo_experiments).
    *band_lo = lo;
    *band_hi = hi;
  } else {
    claims.push_back({kFigure7Claim, kFigure7Section,
                      "sampled analysis: no inward rotation makes gain 1.0 unstable while gain "
                      "0.5 stays stable (scan 0..20 deg)",
                      false});
  }
  return {md.str(), std::move(claims), {}};
}

// Margin map: critical inward rotation over the planar workspace.
Section MarginSection(const PaperReportOptions& o) {
  std::ostringstream md;
  const GridAxis mx{-3, 3, 121}, mz{0.25, 6, 116};
  stability::MapProblem base;
  base.planar = true;
  base.planar_problem.truth = base.planar_problem.estimate = {2.0, 0, 0};
  const stability::PerturbationFamily fam = stability::ParseFamily("inward+", base);
  const stability::PerturbationFamily both = stability::ParseFamily("inward", base);
  double worst_both = 0;
  stability::MarginOptions mopt;
  std::vector<double> crit(static_cast<size_t>(mx.n) * mz.n);
  double worst_diff = 0;
  int64_t evaluations = 0;
  for (int j = 0; j < mz.n; ++j) {
    for (int i = 0; i < mx.n; ++i) {
      stability::Region region;
      region.points.emplace_back(mx.Value(i), 0, mz.Value(j));
      const stability::MarginResult r = stability::LargestStableRadius(base, region, fam, mopt);
      evaluations += r.evaluations;
      crit[static_cast<size_t>(j) * mx.n + i] = r.largest_radius;
      const double analytic =
          0.5 *
          (std::atan2(mx.Value(i) + 1, mz.Value(j)) - std::atan2(mx.Value(i) - 1, mz.Value(j))) *
          180 / std::numbers::pi;
      worst_diff = std::max(worst_diff, std::abs(r.largest_radius - analytic));
      // Symmetric family: outward rotation counts too; it loses the point when a
      // camera's focal plane (the analytic lines) passes above it.
      if (i % 4 == 0 && j % 4 == 0) {
        const double x = mx.Value(i), z = mz.Value(j);
        double outward = 90;
        if (x > -1) outward = std::min(outward, std::atan2(z, x + 1) * 180 / std::numbers::pi);
        if (x < 1) outward = std::min(outward, std::atan2(z, 1 - x) * 180 / std::numbers::pi);
        const stability::MarginResult rb = stability::LargestStableRadius(base, region, both, mopt);
        evaluations += rb.evaluations;
        worst_both =
            std::max(worst_both, std::abs(rb.largest_radius - std::min(analytic, outward)));
      }
    }
  }
  const Plot margin_plot =
      MarginPlot(crit, mx, mz, 2.0, {5, 10, 15, 20, 30},
                 "Critical inward rotation (margin, deg) over the planar workspace, L = 2");
  WriteFigure(o.out_dir, "margin_inward_planar.png", margin_plot.RenderPng(), {margin_plot});
  md << "## Calibration margin: critical inward rotation over the workspace\n\n"
     << "`vergence margin --planar 2 --region point:X,Z --family inward+` at every point of a "
     << mx.n << " x " << mz.n << " grid (x " << mx.ToString() << ", z " << mz.ToString()
     << "): the largest inward rotation of both cameras that keeps the point stable, by "
        "bisection on the rotation. Analytically it is half the angle the baseline subtends "
        "at the point; the largest difference is "
     << util::Format("%.2e", worst_diff) << " deg (" << evaluations
     << " evaluations). With the symmetric family `inward` (outward rotation "
        "allowed too) the margin is the smaller of that angle and the outward angle at which "
        "a camera's focal plane (the analytic lines) rises above the point; on every 4th grid "
        "point it differs from that closed form by at most "
     << util::Format("%.2e", worst_both)
     << " deg. Near the baseline, outward rotation is the limit.\n\n"
     << "![margin map](margin_inward_planar.png)\n\n";
  std::vector<ToolkitCheck> checks;
  checks.push_back(
      {"The margin by bisection against its closed form: the critical inward alpha at a point "
       "is half the angle the baseline subtends there ((0, 6) with L = 2: 9.462 deg)",
       "max deviation of the NLopt/bisection margin from the closed form: " +
           util::Format("%.2e", worst_diff) + " deg (inward+), " +
           util::Format("%.2e", worst_both) + " deg (inward, both signs)",
       worst_diff < 0.02 && worst_both < 0.02});
  return {md.str(), {}, std::move(checks)};
}

// Probability of stability for the covariance of a quick calibration.
Section ProbabilitySection(const PaperReportOptions& o) {
  std::ostringstream md;
  const std::string rig_path = o.data_dir + "/rigs/paper.json";
  const geometry::Rig truth = io::ReadVergenceRig(rig_path).rig;
  calibration::SimulateOptions so;
  so.samples = 25;
  so.box_min = Eigen::Vector3d::Constant(-0.03);
  so.box_max = Eigen::Vector3d::Constant(0.03);
  so.noise_px = 1.0;
  so.seed = 11;
  const calibration::SimulatedLog sim = calibration::SimulateLog(truth, so);
  calibration::CalibrateOptions co;
  const calibration::CalibrateSummary cal =
      calibration::Calibrate(calibration::FromMotionLog(sim.log), &truth, co, rig_path);
  VERGENCE_CHECK(cal.covariance_ok, "the report's calibration has no covariance");
  stability::RigCovariance cov;
  cov.parameters = cal.parameter_names;
  cov.matrix = cal.covariance;
  stability::MapProblem p;
  p.planar = false;
  p.estimate = p.truth = cal.rig;
  p.x = {-0.3, 0.6, 91};
  p.y = {-0.4, 0.4, 81};
  p.z = {0, 0, 1};
  stability::ProbabilityOptions po;
  po.samples = 200;
  po.seed = 5;
  po.threads = o.threads;
  stability::SampledOptions sampled;
  sampled.period = 0.063;
  sampled.delay = 1;
  sampled.gain = 15.0;
  const stability::ProbabilityMap pm = stability::StabilityProbability(p, cov, po, &sampled);
  stability::MapOptions mo;
  mo.eigenvalues = true;
  const stability::StabilityMap det = stability::ComputeMap(p, mo);
  MapFigureOptions fig;
  fig.title = "P(stable), sampled k = 15, T = 0.063 s, d = 1: 25-sample calibration";
  fig.h_label = "x [m]";
  fig.v_label = "y [m]";
  fig.field.values = pm.p_disc_stable;
  fig.field.hatch.resize(pm.p_disc_stable.size());
  double band = 0;
  for (size_t i = 0; i < pm.p_disc_stable.size(); ++i) {
    fig.field.hatch[i] = pm.p_disc_stable[i] < 0.5;
    band += pm.p_disc_stable[i] > 0.05 && pm.p_disc_stable[i] < 0.95;
  }
  fig.field.label = "P(stable), sampled";
  fig.field.hatch_label = "P(stable) < 0.5";
  fig.field.vmin = 0;
  fig.field.vmax = 1;
  fig.cameras = FigureCameras(truth, 0, 1);
  const Plot map_plot = MapPlot(det, fig);
  WriteFigure(o.out_dir, "probability_sampled_k15.png", map_plot.RenderPng(), {map_plot});
  double mean_c = 0, mean_d = 0, min_d = 1;
  for (size_t i = 0; i < pm.p_stable.size(); ++i) {
    mean_c += pm.p_stable[i];
    mean_d += pm.p_disc_stable[i];
    min_d = std::min(min_d, pm.p_disc_stable[i]);
  }
  mean_c /= pm.p_stable.size();
  mean_d /= pm.p_stable.size();
  const auto& s0 = cal.cameras[0];
  md << "## Probability of stability from calibration uncertainty\n\n"
     << "A quick calibration of the paper-like rig: " << so.samples << " samples in a "
     << util::Format("%.0f", 100 * (so.box_max.x() - so.box_min.x())) << " cm cube, "
     << util::Format("%.1f", so.noise_px) << " px noise (`vergence calibrate`, Cauchy loss); its "
     << "covariance (" << cov.parameters.size() << " parameters; camera 1 sigma "
     << util::Format("%.3f", s0.std_rotation_deg.maxCoeff()) << " deg, "
     << util::Format("%.2f", s0.std_centre_mm.maxCoeff()) << " mm at most) drives " << po.samples
     << " draws of the true rig. Plane z = 0 (the target's height), x " << p.x.ToString() << ", y "
     << p.y.ToString() << ".\n\n"
     << "| criterion | mean P(stable) over the plane | points with 0.05 < P < 0.95 |\n"
     << "|---|---|---|\n"
     << "| continuous time | " << util::Format("%.4f", mean_c) << " | - |\n"
     << "| sampled, k = 15 (k_max = 15.87 at exact calibration) | " << util::Format("%.4f", mean_d)
     << " | " << util::Format("%.0f", band) << " |\n\n"
     << "Monte Carlo standard error at most " << util::Format("%.3f", pm.max_standard_error)
     << " per point. Such a calibration keeps the whole plane stable in continuous time (the "
        "paper's point: stability depends on the calibration only weakly); only a gain close "
        "to the sampling limit exposes the uncertainty: at k = 15 the probability falls to "
     << util::Format("%.2f", min_d)
     << " on this plane.\n\n![probability map](probability_sampled_k15.png)\n\n";
  return {md.str(), {}, {}};
}

// Calibration of the committed simulated log (docs/method.md, "Calibration").
Section CalibrationLogSection(const PaperReportOptions& o) {
  std::ostringstream md;
  const std::string dir = o.data_dir + "/calibration";
  const geometry::Rig truth = io::ReadVergenceRig(dir + "/paper_true.json").rig;
  const geometry::RigCheckOptions loose;
  const geometry::Rig nominal = io::ReadVergenceRig(dir + "/paper_nominal.json", loose).rig;
  const io::MotionLog log = io::ReadMotions(dir + "/paper_log.csv");
  const calibration::CalibrationData data = calibration::FromMotionLog(log);
  const calibration::CalibrateSummary cal = calibration::Calibrate(
      data, &nominal, calibration::CalibrateOptions{}, dir + "/paper_nominal.json");
  // Residual figure: per observation, outliers marked.
  PlotOptions po;
  po.title = "Reprojection residuals after calibration (" + dir + "/paper_log.csv)";
  po.x_label = "observation";
  po.y_label = "residual [px]";
  po.equal_aspect = false;
  po.width = 1000;
  po.height = 520;
  double ymax = 1;
  for (double r : cal.residual_px) ymax = std::max(ymax, r);
  Plot plot(-1, static_cast<double>(cal.residual_px.size()), 0, ymax * 1.05, po);
  MarkerLayer in[2], out;
  const Rgb colors[2] = {{31, 119, 180}, {44, 160, 44}};
  for (int c = 0; c < 2; ++c) {
    in[c].color = colors[c];
    in[c].size = 3;
    in[c].label = "inlier, " + truth.cameras[c].name;
  }
  out.color = {214, 39, 40};
  out.shape = MarkerLayer::Shape::kCross;
  out.size = 6;
  out.label = "flagged outlier";
  int outliers = 0;
  for (size_t k = 0; k < cal.residual_px.size(); ++k) {
    const std::array<double, 2> pt{static_cast<double>(k), cal.residual_px[k]};
    if (cal.inlier[k]) {
      in[std::min(data.observations[k].camera, 1)].points.push_back(pt);
    } else {
      out.points.push_back(pt);
      ++outliers;
    }
  }
  plot.Add(std::move(in[0]));
  plot.Add(std::move(in[1]));
  plot.Add(std::move(out));
  WriteFigure(o.out_dir, "calibration_residuals.png", plot.RenderPng(), {plot});
  md << "## Calibration from logged motions\n\n"
     << "`vergence calibrate --log " << dir << "/paper_log.csv --init " << dir
     << "/paper_nominal.json` (simulated: " << log.samples.size()
     << " samples in a 24 cm cube, 0.3 px noise, 5 % glitches of 15-40 px, 5 % dropped; the "
        "nominal rig is 3 deg / 3 cm off; true rig "
     << dir << "/paper_true.json). " << outliers << " observations flagged as outliers.\n\n"
     << report::CalibrationResultMarkdown(cal, &truth) << "\n"
     << "![residuals](calibration_residuals.png)\n\n"
     << "The comparison with OpenCV and the real three-camera recording are in "
        "[`../calibration.md`](../calibration.md).\n\n";
  double worst_rot = 0, worst_c = 0;
  for (int c = 0; c < 2; ++c) {
    worst_rot =
        std::max(worst_rot, calibration::RotationErrorDeg(cal.rig.cameras[c], truth.cameras[c]));
    worst_c = std::max(worst_c, calibration::CentreError(cal.rig.cameras[c], truth.cameras[c]));
  }
  // The paper calibrates from known motions too but states no accuracy for it: the bounds
  // here are the toolkit's, checked against the simulator's true rig.
  std::vector<ToolkitCheck> checks;
  checks.push_back(
      {"Calibration from logged motions (simulated, true rig known): rotation error <= 0.08 "
       "deg and centre error <= 1 mm per camera on the paper-like rig",
       "worst camera: " + util::Format("%.4f", worst_rot) + " deg, " +
           util::Format("%.3f", 1000 * worst_c) + " mm",
       worst_rot <= 0.08 && worst_c <= 1e-3});
  return {md.str(), {}, std::move(checks)};
}

// reports/calibration.md: OpenCV comparison and the real recording.
void WriteCalibrationComparison(const PaperReportOptions& o) {
  evidence::ComparisonOptions co;
  co.real_data_dir = o.data_dir + "/real";
  const std::string path =
      !o.calibration_md.empty()
          ? o.calibration_md
          : (std::filesystem::path(o.out_dir).lexically_normal().parent_path() / "calibration.md")
                .string();
  WriteFileAtomic(path, evidence::CalibrationComparisonMarkdown(
                            io::ReadVergenceRig(o.data_dir + "/rigs/paper.json").rig,
                            o.data_dir + "/rigs/paper.json", co));
}

// The options of a batch the report runs (every figure and number comes from this run: no
// resume) into out_dir/SUBDIR.
batch::BatchOptions ReportBatchOptions(const PaperReportOptions& o, const std::string& subdir) {
  batch::BatchOptions bo;
  bo.out_dir = o.out_dir + "/" + subdir;
  bo.executable = o.executable;
  bo.entry = o.entry;
  bo.jobs = std::max(1, ResolveThreadsForReport(o.threads));
  bo.force = true;
  bo.progress = false;
  return bo;
}

// The same claims as a batch manifest with expectations, run into out_dir/manifest.
Section ManifestSection(const PaperReportOptions& o) {
  std::ostringstream md;
  const std::string manifest_path = o.data_dir + "/experiments/paper.json";
  const batch::Manifest m = batch::ReadManifest(manifest_path);
  const batch::BatchOptions bo = ReportBatchOptions(o, "manifest");
  std::ostringstream log;
  const batch::BatchSummary bs = batch::RunBatch(m, bo, log);
  md << "## The experiments as a batch manifest\n\n"
     << "`" << manifest_path
     << "` lists the experiments above as commands with their expected results; `vergence "
        "reproduce` runs it with `vergence batch` into "
        "[`manifest/`](manifest/report.md) (results in `manifest/results.csv`). "
     << bs.ok << " of " << bs.selected << " runs succeeded, " << bs.expectation_failures.size()
     << " expectations failed.\n\n";
  for (const auto& f : bs.expectation_failures) md << "- " << f.Message() << "\n";
  for (const auto& f : bs.failed_runs) md << "- failed run: " << f << "\n";
  std::vector<ToolkitCheck> checks;
  checks.push_back(
      {"The batch manifest: every run of " + manifest_path + " succeeds and meets its expectations",
       std::to_string(bs.ok) + "/" + std::to_string(bs.selected) + " runs ok, " +
           std::to_string(bs.expectation_failures.size()) + " expectations failed",
       bs.failed == 0 && bs.expectation_failures.empty() && bs.missing == 0});
  return {md.str(), {}, std::move(checks)};
}

constexpr double kPaperLatency = 0.063, kDefaultTau = 0.01;

// One robot model of the Figure 6 sweep: the runs of an experiment with the same parameters but
// the gain.
struct Figure6Model {
  std::string family, label;
  nlohmann::json key;  // the parameters of its runs but the gain
  double extra_latency = 0, response_lag = kDefaultTau, integral_gain = 0;
  double move = 0;
  struct Outcome {
    bool seen = false, converged = false;
    double overshoot = 0;
    int reversals = 0;
  } g3, g4;
  double ExtraLag() const { return extra_latency + response_lag - kDefaultTau; }
  bool Consistent() const {
    return g3.seen && g4.seen && g3.converged && g3.overshoot <= 0.02 * move &&
           g4.overshoot > 0.05 * move && g4.reversals >= 2;
  }
};

// The families of the sweep (the manifest's experiments) with their colours in the figure.
const std::vector<std::pair<std::string, Rgb>>& Figure6Families() {
  static const std::vector<std::pair<std::string, Rgb>> families = {
      {"delay", {31, 119, 180}},
      {"first-order", {44, 160, 44}},
      {"second-order", {255, 127, 14}},
      {"integral", {148, 103, 189}}};
  return families;
}

// A model from the parameters of one of its runs (`key`: without the gain): its extra latency,
// response lag, integral gain, move length and label.
Figure6Model Figure6ModelOf(const std::string& family, const nlohmann::json& key) {
  Figure6Model mo;
  mo.family = family;
  mo.key = key;
  const double latency = key.value("latency", kPaperLatency);
  mo.extra_latency = latency - kPaperLatency;
  std::ostringstream label;
  label << "delay +" << util::Format("%.0f", 1000 * mo.extra_latency) << " ms";
  if (key.value("robot-response", std::string("first-order")) == "second-order") {
    const double f = key.value("robot-bandwidth", 10.0), z = key.value("robot-damping", 1.0);
    mo.response_lag = 2 * z / (2 * std::numbers::pi * f);
    label << ", 2nd order " << util::Format("%g", f) << " Hz, damping " << util::Format("%g", z);
  } else {
    mo.response_lag = key.value("robot-time-constant", kDefaultTau);
    label << ", 1st order tau " << util::Format("%.0f", 1000 * mo.response_lag) << " ms";
  }
  mo.integral_gain = key.value("robot-integral-gain", 0.0);
  if (mo.integral_gain > 0) label << ", integral gain " << util::Format("%g", mo.integral_gain);
  mo.label = label.str();
  const std::vector<double> st = ParseDoubleList(key.at("start").get<std::string>(), "start", 3);
  const std::vector<double> gl = ParseDoubleList(key.at("goal").get<std::string>(), "goal", 3);
  mo.move = std::sqrt((st[0] - gl[0]) * (st[0] - gl[0]) + (st[1] - gl[1]) * (st[1] - gl[1]) +
                      (st[2] - gl[2]) * (st[2] - gl[2]));
  return mo;
}

// The batch's runs grouped into models (in the manifest's order), each with its outcomes at
// gains 3 and 4 read from the run records in `out_dir`.
std::vector<Figure6Model> GroupFigure6Runs(const batch::Manifest& m, const std::string& out_dir,
                                           const std::string& manifest_path) {
  std::vector<Figure6Model> models;
  std::map<std::string, size_t> by_key;
  for (const batch::Run* run : m.AllRuns()) {
    nlohmann::json key = run->params;
    const double gain = key.at("gain").get<double>();
    key.erase("gain");
    const std::string k = run->experiment + " " + key.dump();
    auto [it, added] = by_key.emplace(k, models.size());
    if (added) models.push_back(Figure6ModelOf(run->experiment, key));
    const auto rec = batch::ReadRecord(batch::RunDir(out_dir, *run), *run);
    VERGENCE_CHECK(rec && rec->status == "ok", run->experiment + "/" + run->id + ": no result");
    Figure6Model::Outcome& out = gain == 3 ? models[it->second].g3 : models[it->second].g4;
    VERGENCE_CHECK(gain == 3 || gain == 4, manifest_path + ": gains 3 and 4 only");
    out.seen = true;
    out.converged = rec->metrics.at("converged").get<bool>();
    out.overshoot = rec->metrics.at("overshoot_m").get<double>();
    out.reversals = rec->metrics.at("reversals").get<int>();
  }
  return models;
}

// The figure: overshoot at gains 3 and 4 against the extra lag, every model.
void DrawFigure6Robot(const std::vector<Figure6Model>& models, const std::string& dir,
                      const std::string& file) {
  double lag_max = 0, over_max = 10;
  for (const Figure6Model& mo : models) {
    lag_max = std::max(lag_max, 1000 * mo.ExtraLag());
    over_max = std::max(over_max, 100 * mo.g4.overshoot / mo.move);
  }
  PlotOptions po;
  po.title = "Figure 6: overshoot at gains 3 and 4 against the robot's extra lag";
  po.x_label = "extra lag: delay + response lag beyond the paper's [ms]";
  po.y_label = "overshoot [% of the move]";
  po.equal_aspect = false;
  po.width = 1000;
  po.height = 640;
  Plot plot(-5, lag_max * 1.05 + 5, -1, over_max * 1.1, po);
  for (const auto& [family, color] : Figure6Families()) {
    MarkerLayer g4, g3;
    for (const Figure6Model& mo : models) {
      if (mo.family != family) continue;
      g4.points.push_back({1000 * mo.ExtraLag(), 100 * mo.g4.overshoot / mo.move});
      g3.points.push_back({1000 * mo.ExtraLag(), 100 * mo.g3.overshoot / mo.move});
    }
    g4.color = g3.color = color;
    g4.label = family + ", gain 4";
    g3.label = family + ", gain 3";
    g3.shape = MarkerLayer::Shape::kCross;
    g3.size = 7;
    plot.Add(g4);
    plot.Add(g3);
  }
  MarkerLayer fits;
  for (const Figure6Model& mo : models) {
    if (mo.Consistent())
      fits.points.push_back({1000 * mo.ExtraLag(), 100 * mo.g4.overshoot / mo.move});
  }
  fits.shape = MarkerLayer::Shape::kSquare;
  fits.filled = false;
  fits.size = 12;
  fits.label = "gives the paper's picture (gain 4)";
  plot.Add(fits);
  PolylineLayer five, two;
  five.points = {{-5, 5}, {lag_max * 1.05 + 5, 5}};
  five.style = LineStyle::kDashed;
  five.label = "5 % (gain 4 must exceed)";
  two.points = {{-5, 2}, {lag_max * 1.05 + 5, 2}};
  two.style = LineStyle::kDotted;
  two.label = "2 % (gain 3 must stay below)";
  plot.Add(five);
  plot.Add(two);
  WriteFigure(dir, file, plot.RenderPng(), {plot});
}

// The swept robot of a model, as its runs have it (the servo command's defaults where the
// manifest leaves a parameter out), for its gain-3 run.
SweptRobot SweptRobotOf(const Figure6Model& mo) {
  const nlohmann::json& k = mo.key;
  SweptRobot s;
  s.label = mo.label;
  s.latency_s = k.value("latency", kPaperLatency);
  sim::RobotOptions& r = s.robot;
  r.servo_rate_hz = k.value("servo-rate", r.servo_rate_hz);
  r.response = sim::ParseRobotResponse(k.value("robot-response", std::string("first-order")));
  r.time_constant_s = k.value("robot-time-constant", r.time_constant_s);
  r.natural_frequency_hz = k.value("robot-bandwidth", r.natural_frequency_hz);
  r.damping = k.value("robot-damping", r.damping);
  r.integral_gain = k.value("robot-integral-gain", r.integral_gain);
  const std::vector<double> st = ParseDoubleList(k.at("start").get<std::string>(), "start", 3);
  const std::vector<double> gl = ParseDoubleList(k.at("goal").get<std::string>(), "goal", 3);
  s.start = Eigen::Vector3d(st[0], st[1], st[2]);
  s.goal = Eigen::Vector3d(gl[0], gl[1], gl[2]);
  s.gain = 3;
  s.duration_s = k.value("duration", 10.0);
  return s;
}

// The parameters a model changes from the stated robot (latency, the response's parameters,
// the integral gain).
int ParametersChanged(const Figure6Model& mo) {
  const int latency = std::abs(mo.extra_latency) > 1e-9 ? 1 : 0;
  if (mo.family == "second-order") return 2 + latency;
  if (mo.family == "first-order") return 1 + latency;
  return latency + (mo.integral_gain > 0 ? 1 : 0);
}

// The models ranked: those that give the paper's picture, the smallest extra lag per family
// that does, the stated robot, the simplest consistent explanation and what delay alone does.
struct Figure6Ranking {
  std::map<std::string, const Figure6Model*> best;  // per family
  int consistent = 0;
  const Figure6Model* stated = nullptr;  // the paper's timing and the default robot
  // The fewest parameters changed from the stated robot, then the smallest extra lag.
  const Figure6Model* simplest = nullptr;
  // Delay alone: from how much overshoot beyond 5 % with gain 3 still clean, and whether it
  // ever gyrates so.
  const Figure6Model* delay_overshoot = nullptr;
  int delay_reversals = 0;
};

Figure6Ranking RankFigure6Models(const std::vector<Figure6Model>& models,
                                 const std::string& manifest_path) {
  Figure6Ranking r;
  for (const Figure6Model& mo : models) {
    if (!mo.Consistent()) continue;
    ++r.consistent;
    const Figure6Model*& b = r.best[mo.family];
    if (!b || mo.ExtraLag() < b->ExtraLag()) b = &mo;
  }
  for (const Figure6Model& mo : models) {
    if (mo.family == "delay" && std::abs(mo.extra_latency) < 1e-9) r.stated = &mo;
  }
  VERGENCE_CHECK(r.stated != nullptr, manifest_path + ": the delay sweep must include 0.063 s");
  for (const Figure6Model& mo : models) {
    if (!mo.Consistent()) continue;
    const Figure6Model* s = r.simplest;
    if (!s || ParametersChanged(mo) < ParametersChanged(*s) ||
        (ParametersChanged(mo) == ParametersChanged(*s) && mo.ExtraLag() < s->ExtraLag())) {
      r.simplest = &mo;
    }
  }
  for (const Figure6Model& mo : models) {
    if (mo.family != "delay" || !mo.g3.converged || mo.g3.overshoot > 0.02 * mo.move) continue;
    r.delay_reversals = std::max(r.delay_reversals, mo.g4.reversals);
    if (mo.g4.overshoot > 0.05 * mo.move &&
        (!r.delay_overshoot || mo.extra_latency < r.delay_overshoot->extra_latency)) {
      r.delay_overshoot = &mo;
    }
  }
  return r;
}

// One row of the Figure 6 tables: a model's label, extra lag, overshoots and reversals.
std::string Figure6Row(const Figure6Model& mo) {
  return "| " + mo.label + " | " + util::Format("%.0f", 1000 * mo.ExtraLag()) + " | " +
         util::Format("%.1f", 100 * mo.g3.overshoot / mo.move) + " | " +
         util::Format("%.1f", 100 * mo.g4.overshoot / mo.move) + " | " +
         std::to_string(mo.g4.reversals) + " |\n";
}

// The section's text up to its conclusion: the sweep, the figure and the two tables.
void WriteFigure6Sweep(const std::vector<Figure6Model>& models, const Figure6Ranking& r,
                       const std::string& manifest_path, std::ostringstream& md) {
  md << "## Explanations\n\n"
     << "A claim the stated numbers do not reproduce, and the free parameter that would "
        "explain it. Fitting a parameter the paper does not give is not a reproduction: the "
        "claims table keeps such a claim as not reproduced.\n\n"
     << "### Figure 6: fitting the robot lag the paper does not state\n\n"
     << "At the paper's stated timing the simulated loop overshoots by "
     << util::Format("%.1f", 100 * r.stated->g4.overshoot / r.stated->move) << " % at gain 4 ("
     << r.stated->g4.reversals
     << " reversals), while the paper's robot overshoots and gyrates at 4.0 (Figure 6 above). "
        "The paper states its loop's delays (54 + 5 + 4 ms) and its 140 Hz joint servo, but "
        "not how the arm responds to a commanded velocity: that response, and any lag beyond "
        "the stated one, is a free parameter. `"
     << manifest_path << "` sweeps it, with `vergence batch` (" << models.size()
     << " robot models x gains 3 and 4, fast mode, Figure 6's "
     << util::Format("%.1f", 1000 * models.front().move)
     << " mm move; results in [`figure6_robot/`](figure6_robot/report.md)): extra transport "
        "delay; a slower first-order inner servo (time constant tau); a second-order one "
        "(natural frequency, damping); an integral gain in the 140 Hz servo. A model fits when "
        "it gives the paper's picture: **gain 3 converges with at most 2 % overshoot, gain 4 "
        "overshoots by more "
        "than 5 % and gyrates** (at least two reversals of the along-track error beyond 2 % of "
        "the move). The extra lag of a model is its extra delay plus the low-frequency lag of "
        "its response (tau, or 2 damping / (2 pi f)) beyond the default 10 ms.\n\n"
     << "![Figure 6 robot sweep](figure6_robot.png)\n\n"
     << "**" << r.consistent << " of " << models.size()
     << " swept models fit.** The smallest extra lag that fits, per kind of model:\n\n"
        "| model | extra lag (ms) | gain 3 overshoot (%) | gain 4 overshoot (%) | gain 4 "
        "reversals |\n|---|---|---|---|---|\n";
  for (const auto& [family, color] : Figure6Families()) {
    const auto it = r.best.find(family);
    if (it == r.best.end()) {
      md << "| " << family << ": none of the swept models | | | | |\n";
      continue;
    }
    md << Figure6Row(*it->second);
  }
  md << "\nEvery model that fits:\n\n| model | extra lag (ms) | gain 3 overshoot (%) | gain 4 "
        "overshoot (%) | gain 4 reversals |\n|---|---|---|---|---|\n";
  for (const Figure6Model& mo : models) {
    if (mo.Consistent()) md << Figure6Row(mo);
  }
}

// The conclusion: what delay alone does, and the simplest model that fits.
void WriteFigure6Conclusion(const std::vector<Figure6Model>& models, const Figure6Ranking& r,
                            std::ostringstream& md) {
  md << "\n";
  if (const Figure6Model* d = r.delay_overshoot) {
    md << "Extra delay alone makes gain 4 overshoot by more than 5 % from "
       << util::Format("%.0f", 1000 * d->extra_latency) << " ms on ("
       << util::Format("%.1f", 100 * d->g4.overshoot / d->move) << " %, gain 3 "
       << util::Format("%.1f", 100 * d->g3.overshoot / d->move)
       << " %), but while gain 3 stays clean the motion comes back at most " << r.delay_reversals
       << " time(s): an overshoot, not a gyration. ";
  }
  if (const Figure6Model* s = r.simplest) {
    md << "The simplest model that fits (fewest parameters changed from the stated robot, "
          "then the smallest lag): **"
       << s->label << "**, " << ParametersChanged(*s) << " parameter(s) changed, "
       << util::Format("%.0f", 1000 * s->ExtraLag())
       << " ms of lag more than the paper states: gain 3 overshoots "
       << util::Format("%.1f", 100 * s->g3.overshoot / s->move) << " % and gain 4 "
       << util::Format("%.1f", 100 * s->g4.overshoot / s->move) << " % with " << s->g4.reversals
       << " reversals. So Figure 6 can be fitted by an arm whose own response to its set "
          "point is slower and less damped than the 10 ms first-order servo simulated above. "
          "This is a fit of a free parameter ("
       << r.consistent << " of " << models.size()
       << " swept models fit), not a reproduction: the paper gives neither the arm's response "
          "nor its lag, and the Figure 6 row of the claims table stays as the stated numbers "
          "leave it. The paper even remarks (Experiments: Stability) that the robot's "
          "unmodelled dynamics \"do not appear to play a role at speeds of 5cm/sec\"; the "
          "models that fit give the arm's own response a role in this move.\n\n";
  } else {
    md << "None of the " << models.size() << " swept models fits.\n\n";
  }
}

// The report's explanations: which robot dynamics (the paper does not give them, so they are
// a free parameter fitted here) make Figure 6 what the paper saw: gain 3 settling without
// overshoot while gain 4 overshoots by more than 5 % and gyrates.
// data/experiments/figure6_robot.json sweeps extra delay and the inner servo's response with
// `vergence batch` into out_dir/figure6_robot.
Section Figure6RobotSection(const PaperReportOptions& o) {
  const std::string manifest_path = o.data_dir + "/experiments/figure6_robot.json";
  const batch::Manifest m = batch::ReadManifest(manifest_path);
  const batch::BatchOptions bo = ReportBatchOptions(o, "figure6_robot");
  std::ostringstream log;
  const batch::BatchSummary bs = batch::RunBatch(m, bo, log);
  VERGENCE_CHECK(bs.failed == 0 && bs.missing == 0, manifest_path + ": runs failed: " + log.str());

  const std::vector<Figure6Model> models = GroupFigure6Runs(m, bo.out_dir, manifest_path);
  DrawFigure6Robot(models, o.out_dir, "figure6_robot.png");
  const Figure6Ranking ranking = RankFigure6Models(models, manifest_path);
  std::ostringstream md;
  WriteFigure6Sweep(models, ranking, manifest_path, md);
  WriteFigure6Conclusion(models, ranking, md);
  if (ranking.simplest) {
    const SweptRobot swept = SweptRobotOf(*ranking.simplest);
    // The sweep's rig (the manifest's true and estimated rig): exact calibration.
    const geometry::Rig rig = io::ReadVergenceRig(o.data_dir + "/rigs/paper.json").rig;
    md << IdentifiedRobotParagraph(swept, IdentifyBack(rig, swept));
  }
  return {md.str(), {}, {}};
}

}  // namespace

void PaperReportOptions::Check() const {
  Require(!out_dir.empty(), Parameter{"out"}, "an output folder is required");
  Require(threads >= 0, Parameter{"threads"}, "must be >= 0");
  VERGENCE_CHECK(!executable.empty(), "the report needs the vergence executable (batch runs)");
}

PaperReportSummary WritePaperReport(const PaperReportOptions& o) {
  o.Check();
  const auto start = std::chrono::steady_clock::now();
  std::filesystem::create_directories(o.out_dir);
  Progress progress("reproduce", 12, o.progress);
  Section tables;  // the paper's claims and the toolkit's checks of every section
  std::ostringstream md;
  md << "# Reproduction of Hager, Chang & Morse: stereo hand-eye coordination\n\n"
     << "Generated by `vergence reproduce` (run `scripts/reproduce.sh`). Every number and figure "
        "below is computed by this run; nothing is typed in by hand.\n\n";

  // The sections in order; the progress line counts them (the servo experiments go with the
  // sixth).
  int step = 0;
  auto section = [&](Section s) {
    AppendSection(std::move(s), md, &tables);
    progress.Update(++step);
  };
  section(Figure2Section(o));
  section(CompareBoundsSection(o));
  section(EstimatedBaselineSection(o));
  section(ExactCalibrationSection());
  section(SampledDelaySection());
  double band_lo = NAN, band_hi = NAN;
  section(Figure7Section(o, &band_lo, &band_hi));

  // The servo loop in simulation: Figures 5-7, bumps, accuracy, speed, square task,
  // the validated map.
  {
    ServoExperimentInputs si;
    si.rig_path = o.data_dir + "/rigs/paper.json";
    si.rig = io::ReadVergenceRig(si.rig_path).rig;
    si.out_dir = o.out_dir;
    si.band_lo_deg = band_lo;
    si.band_hi_deg = band_hi;
    si.threads = o.threads;
    AppendSection(ServoExperiments(si), md, &tables);
  }

  section(MarginSection(o));
  AppendSection(CertifiedVolumeSection(o.data_dir + "/rigs/paper.json", o.threads), md, &tables);
  section(ProbabilitySection(o));
  section(CalibrationLogSection(o));
  WriteCalibrationComparison(o);
  progress.Update(++step);
  section(ManifestSection(o));
  section(Figure6RobotSection(o));
  progress.Finish();

  auto verdict = [](bool holds) { return holds ? "yes" : "**no**"; };
  int holding = 0, checks_holding = 0;
  for (const Claim& c : tables.claims) holding += c.holds;
  for (const ToolkitCheck& c : tables.checks) checks_holding += c.holds;
  md << "## Paper claims\n\n"
     << "What the paper states, each statement once, with the paper's section (its sections "
        "are unnumbered: named by their titles) and what this run finds. "
     << holding << " of " << tables.claims.size() << " hold.\n\n"
     << "| paper claim | paper section | reproduced | holds? |\n|---|---|---|---|\n";
  for (const Claim& c : tables.claims) {
    md << "| " << c.claim << " | " << c.paper_section << " | " << c.reproduced << " | "
       << verdict(c.holds) << " |\n";
  }
  md << "\n## The toolkit's own checks\n\n"
     << "Checks of the toolkit against independent references (closed forms, the simulator's "
        "truth, the simulated loop, the batch manifest's expectations). The paper states none "
        "of them, so they are not counted among its claims. "
     << checks_holding << " of " << tables.checks.size() << " hold.\n\n"
     << "| check | result | holds? |\n|---|---|---|\n";
  for (const ToolkitCheck& c : tables.checks) {
    md << "| " << c.check << " | " << c.result << " | " << verdict(c.holds) << " |\n";
  }
  const double secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // The only line of the report that changes from run to run; all else regenerates identically.
  md << "\nRun time: " << util::Format("%.1f", secs) << " s on "
     << std::thread::hardware_concurrency()
     << " hardware threads (timing: changes on every run, not part of the results).\n";
  WriteFileAtomic(o.out_dir + "/README.md", md.str());
  // The claims and checks as data, and the index page built from the folder (index_page.h).
  WriteFileAtomic(o.out_dir + "/claims.json",
                  ClaimsJson(tables.claims, tables.checks).dump(1) + "\n");
  WritePaperIndex(o.out_dir);
  PaperReportSummary s;
  s.claims = static_cast<int>(tables.claims.size());
  s.claims_holding = holding;
  s.checks = static_cast<int>(tables.checks.size());
  s.checks_holding = checks_holding;
  s.seconds = secs;
  return s;
}

}  // namespace vergence::paper
