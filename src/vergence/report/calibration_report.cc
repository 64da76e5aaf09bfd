#include "vergence/report/calibration_report.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <optional>

#include "vergence/calibration/handeye_baseline.h"
#include "vergence/calibration/simulate.h"
#include "vergence/util/error.h"
#include "vergence/util/format.h"
#include "vergence/util/units.h"

namespace vergence::report {
namespace {

using calibration::CalibrateSummary;
using calibration::CameraStats;

}  // namespace

std::string CalibrationResultMarkdown(const CalibrateSummary& s, const geometry::Rig* truth) {
  Require(!truth || truth->cameras.size() == s.rig.cameras.size(),
          "calibration table: the true rig has another camera count");
  auto v3 = [](const Eigen::Vector3d& v, const char* fmt, double scale) {
    return "(" + util::Format(fmt, scale * v.x()) + ", " + util::Format(fmt, scale * v.y()) + ", " +
           util::Format(fmt, scale * v.z()) + ")";
  };
  std::string md =
      "| camera | used / rejected | RMS (px) | estimated c (m) | σ(c) (mm) | σ(rot) (°) |";
  if (truth) md += " true c (m) | rotation error (°) | centre error (mm) | centre error / σ |";
  md += "\n|---|---|---|---|---|---|";
  if (truth) md += "---|---|---|---|";
  md += "\n";
  for (size_t i = 0; i < s.rig.cameras.size(); ++i) {
    const CameraStats& c = s.cameras[i];
    const geometry::Camera& e = s.rig.cameras[i];
    md += "| " + c.name + " | " + std::to_string(c.used) + " / " + std::to_string(c.rejected) +
          " | " + util::Format("%.3f", c.rms_px) + " | " + v3(e.c, "%.4f", 1) + " | " +
          v3(c.std_centre_mm, "%.3f", 1) + " | " + v3(c.std_rotation_deg, "%.4f", 1) + " |";
    if (truth) {
      const geometry::Camera& t = truth->cameras[i];
      const Eigen::Vector3d err = 1e3 * (e.c - t.c);
      md += " " + v3(t.c, "%.4f", 1) + " | " +
            util::Format("%.4f", calibration::RotationErrorDeg(e, t)) + " | " +
            util::Format("%.3f", err.norm()) + " | " +
            v3(err.cwiseQuotient(c.std_centre_mm), "%.2f", 1) + " |";
    }
    md += "\n";
  }
  for (size_t p = 0; p < s.tool_points.size(); ++p) {
    md += "\nTracked point " + std::to_string(p + 1) +
          " in the tool frame: " + v3(s.tool_points[p], "%.2f", 1e3) + " mm, σ " +
          v3(s.tool_points_std[p], "%.2f", 1e3) + " mm.";
  }
  if (s.one_pixel.valid) {
    md += "\nOne pixel at the workspace centre " + v3(s.one_pixel.at, "%.3f", 1) +
          " m: " + util::Format("%.2f", s.one_pixel.lateral_mm) + " mm lateral, " +
          util::Format("%.2f", s.one_pixel.depth_mm) + " mm in depth.";
  }
  md += "\nSolver: " + s.termination + ", " + std::to_string(s.iterations) + " iterations in " +
        std::to_string(s.stages) + " stages; noise estimate " + util::Format("%.3f", s.sigma_px) +
        " px.\n";
  for (const std::string& w : s.warnings) md += "\n- warning: " + w;
  if (!s.warnings.empty()) md += "\n";
  return md;
}

std::string HeldOutTableMarkdown(const calibration::HeldOutResult& h) {
  std::string md =
      "| camera | poses | training RMS (px) | held-out RMS (px) | held-out / training | "
      "threshold (px) | named poses |\n|---|---|---|---|---|---|---|\n";
  for (size_t i = 0; i < h.cameras.size(); ++i) {
    const calibration::HeldOutCamera& c = h.cameras[i];
    std::string named;
    for (const calibration::FlaggedPose& f : h.flagged) {
      if (f.camera != static_cast<int>(i)) continue;
      named += (named.empty() ? "" : ", ") + std::to_string(f.pose) + " (" +
               util::Format("%.2f", f.error_px) + " px" + (f.rejected ? ", rejected" : "") + ")";
    }
    md += "| " + c.name + " | " + std::to_string(c.poses) + " | " +
          util::Format("%.3f", c.training_rms_px) + " | " +
          util::Format("%.3f", c.held_out_rms_px) + " | " +
          util::Format("%.2f", c.held_out_rms_px / c.training_rms_px) + " | " +
          util::Format("%.2f", c.threshold_px) + " | " +
          (named.empty() ? std::string("none") : named) + " |\n";
  }
  return md;
}

std::string BootstrapTableMarkdown(const calibration::BootstrapResult& b) {
  std::string md =
      "| parameter | unit | covariance σ | bootstrap spread | spread / σ |\n"
      "|---|---|---|---|---|\n";
  for (const calibration::SpreadParameter& p : b.parameters) {
    const char* fmt = p.unit == "deg" ? "%.4f" : p.unit == "1" ? "%.3g" : "%.3f";
    md += "| " + p.name + " | " + p.unit + " | " + util::Format(fmt, p.sigma) + " | " +
          util::Format(fmt, p.spread) + " | " + util::Format("%.2f", p.ratio) +
          (p.flagged ? " **model error?**" : "") + " |\n";
  }
  return md;
}

std::string ObservabilityMarkdown(const calibration::ObservabilityResult& ob) {
  if (!ob.valid) return "No observability analysis (no free parameters or residuals).\n";
  std::string md = "Grade **" + ob.grade + "** (" + ob.grade_reason +
                   "). Weakest directions of the information matrix in scaled units (mm, mrad, "
                   "px):\n\n";
  for (const calibration::WeakDirection& w : ob.weakest) {
    md += "- " + w.description + ": " + w.advice + ".\n";
  }
  return md;
}

// The clock offset between the images and the robot, and what it does to the centres.
static std::string TimeOffsetMarkdown(const calibration::TimeOffsetResult& r,
                                      const CalibrateSummary& s) {
  std::string md;
  const double effect =
      r.effect_mm.empty() ? NAN : *std::max_element(r.effect_mm.begin(), r.effect_mm.end());
  if (r.mode == calibration::TimeOffsetMode::kEstimate) {
    md += util::Format(
        "Estimated: δ = %.2f ± %.2f ms (an image stamped t saw the tool at the robot's t + δ; "
        "started at %.1f ms from the speed profiles' cross-correlation, r = %.2f). At this "
        "log's RMS tool speed of %.3f m/s, δ's σ alone moves a camera centre by up to %.2f mm.\n",
        1e3 * r.seconds, 1e3 * r.std_s, 1e3 * r.initial_s, r.initial_correlation, r.speed_m_s,
        effect);
  } else {
    md += util::Format(
        "Assumed: δ = %.2f ms (%s). The data point to δ = %.2f ± %.2f ms (one Gauss-Newton step "
        "with δ free); at this log's RMS tool speed of %.3f m/s the difference biases the camera "
        "centres by up to %.2f mm.\n",
        1e3 * r.seconds, calibration::ToString(r.mode).c_str(), 1e3 * r.indicated_s,
        1e3 * r.indicated_std_s, r.speed_m_s, effect);
  }
  if (!r.sensitivity_mm_per_ms.empty()) {
    md += "\n| camera | centre shift per ms of δ (mm) | effect (mm) |\n|---|---|---|\n";
    for (size_t i = 0; i < r.sensitivity_mm_per_ms.size() && i < s.cameras.size(); ++i) {
      md += "| " + s.cameras[i].name + " | " + util::Format("%.3f", r.sensitivity_mm_per_ms[i]) +
            " | " + util::Format("%.3f", r.effect_mm[i]) + " |\n";
    }
  }
  return md;
}

std::string CalibrationQualityMarkdown(const CalibrateSummary& s,
                                       const calibration::CalibrationQuality& q,
                                       const std::string& log_name, const std::string& figure) {
  std::string md = "# Calibration quality: `" + log_name + "`\n\n";
  md +=
      "Generated by `vergence calibrate --report` (library: "
      "`vergence::calibration::AnalyseQuality`; docs/method.md, \"Calibration quality\").\n\n";
  md += "## The calibration\n\n" + CalibrationResultMarkdown(s) + "\n";
  md += "## Observability\n\n" + ObservabilityMarkdown(q.observability) + "\n";
  md += "## Held-out error\n\n";
  if (q.held_out) {
    const calibration::HeldOutResult& h = *q.held_out;
    md += "Each pose left out in turn (" + h.method + ", " + std::to_string(h.folds) + " refits" +
          (h.failed ? ", " + std::to_string(h.failed) + " could not be made" : "") +
          "), the others refitted by least squares on the inliers; a pose is named when its "
          "held-out error exceeds the camera's threshold (3 × its robust held-out RMS).\n\n" +
          HeldOutTableMarkdown(h);
    if (!figure.empty()) md += "\n![held-out error per pose](" + figure + ")\n";
  } else {
    md += "Not run: " + q.held_out_skipped + ".\n";
  }
  md += "\n## Bootstrap\n\n";
  if (q.bootstrap && q.bootstrap->resamples > 0) {
    const calibration::BootstrapResult& b = *q.bootstrap;
    md += std::to_string(b.resamples) + " resamples of the poses with replacement (seed " +
          std::to_string(b.seed) + (b.failed ? ", " + std::to_string(b.failed) + " unusable" : "") +
          "); spread / σ: mean " + util::Format("%.2f", b.mean_ratio) + ", median " +
          util::Format("%.2f", b.median_ratio) +
          ". Above 2 the poses disagree more than the pixel noise explains (model "
          "error).\n\n" +
          BootstrapTableMarkdown(b);
  } else {
    md += "Not run: " + q.bootstrap_skipped + ".\n";
  }
  if (q.time_offset.present) md += "\n## Clock offset\n\n" + TimeOffsetMarkdown(q.time_offset, s);
  md += "\n## Warnings\n\n";
  if (q.warnings.empty()) md += "None.\n";
  for (const std::string& w : q.warnings) md += "- " + w + "\n";
  return md;
}

std::optional<Plot> HeldOutFigure(const calibration::CalibrationQuality& q) {
  if (!q.held_out || q.held_out->cameras.empty()) return std::nullopt;
  const calibration::HeldOutResult& h = *q.held_out;
  const Rgb colours[] = {{31, 119, 180},  {214, 39, 40},  {44, 160, 44},
                         {148, 103, 189}, {255, 127, 14}, {140, 86, 75}};
  double y_max = 0;
  size_t n = 0;
  for (const auto& per : h.pose_error_px) {
    n = std::max(n, per.size());
    for (double e : per) {
      if (std::isfinite(e)) y_max = std::max(y_max, e);
    }
  }
  for (const calibration::HeldOutCamera& c : h.cameras) {
    if (std::isfinite(c.threshold_px)) y_max = std::max(y_max, c.threshold_px);
  }
  if (!(y_max > 0) || n == 0) return std::nullopt;
  PlotOptions po;
  po.width = 900;
  po.height = 420;
  po.equal_aspect = false;
  po.title = "held-out reprojection error per pose (" + h.method + ")";
  po.x_label = "pose";
  po.y_label = "held-out error [px]";
  Plot plot(0.5, n + 0.5, 0, 1.1 * y_max, po);
  for (size_t i = 0; i < h.cameras.size(); ++i) {
    const Rgb col = colours[i % 6];
    MarkerLayer m;
    m.color = col;
    m.size = 5;
    m.label = h.cameras[i].name;
    for (size_t s = 0; s < h.pose_error_px[i].size(); ++s) {
      if (std::isfinite(h.pose_error_px[i][s]))
        m.points.push_back({s + 1.0, h.pose_error_px[i][s]});
    }
    plot.Add(m);
    PolylineLayer thr;
    thr.color = col;
    thr.style = LineStyle::kDashed;
    thr.thickness = 1.5;
    const double t = h.cameras[i].threshold_px;
    thr.points = {{0.5, t}, {n + 0.5, t}};
    thr.label = h.cameras[i].name + " threshold";
    plot.Add(thr);
  }
  return plot;
}

namespace {

// One view of the plan: axes (a, b) of W (0 x, 1 y, 2 z).
std::vector<uint8_t> PlanViewPng(const geometry::Rig& rig,
                                 const std::vector<planning::PlanPose>& candidates,
                                 const planning::CalibrationPlan& plan, int a, int b) {
  const char* axis = "xyz";
  std::vector<std::array<double, 2>> pts;
  for (const planning::PlanPose& p : plan.poses) pts.push_back({p.position[a], p.position[b]});
  // Frusta: from each centre to the image corners at the depth of the poses' centre.
  std::vector<PolylineLayer> frusta;
  for (const geometry::Camera& cam : rig.cameras) {
    // To just beyond the farthest planned pose.
    double depth = 0.05;
    for (const planning::PlanPose& p : plan.poses) {
      depth = std::max(depth, 1.1 * (cam.R * (p.position - cam.c)).z());
    }
    const double w = cam.width > 0 ? cam.width : 2 * cam.K(0, 2);
    const double h = cam.height > 0 ? cam.height : 2 * cam.K(1, 2);
    std::vector<Eigen::Vector3d> far;
    for (const auto& [u, v] :
         std::vector<std::pair<double, double>>{{0, 0}, {w, 0}, {w, h}, {0, h}}) {
      const Eigen::Vector3d ray = cam.K.inverse() * Eigen::Vector3d(u, v, 1.0);
      far.push_back(cam.c + cam.R.transpose() * (depth * ray));
    }
    PolylineLayer l;
    l.color = {90, 90, 200};
    l.thickness = 1.5;
    const double nan = std::nan("");
    for (const Eigen::Vector3d& f : far) {
      l.points.push_back({cam.c[a], cam.c[b]});
      l.points.push_back({f[a], f[b]});
      l.points.push_back({nan, nan});
    }
    for (int k = 0; k <= 4; ++k) l.points.push_back({far[k % 4][a], far[k % 4][b]});
    frusta.push_back(l);
    pts.push_back({cam.c[a], cam.c[b]});
    for (const Eigen::Vector3d& f : far) pts.push_back({f[a], f[b]});
  }
  double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
  for (const auto& p : pts) {
    for (int k = 0; k < 2; ++k) {
      lo[k] = std::min(lo[k], p[k]);
      hi[k] = std::max(hi[k], p[k]);
    }
  }
  for (int k = 0; k < 2; ++k) {
    const double pad = 0.08 * std::max(0.05, hi[k] - lo[k]);
    lo[k] -= pad;
    hi[k] += pad;
  }
  PlotOptions po;
  po.width = 640;
  po.height = 560;
  po.title =
      std::string(a == 0 && b == 1 ? "top" : "side") + " view (" + axis[a] + "-" + axis[b] + ")";
  po.x_label = std::string(1, axis[a]) + " [m]";
  po.y_label = std::string(1, axis[b]) + " [m]";
  Plot plot(lo[0], hi[0], lo[1], hi[1], po);
  MarkerLayer cand;
  cand.color = {190, 190, 190};
  cand.size = 2;
  cand.label = "candidates";
  const size_t step = std::max<size_t>(1, candidates.size() / 1500);
  for (size_t k = 0; k < candidates.size(); k += step) {
    cand.points.push_back({candidates[k].position[a], candidates[k].position[b]});
  }
  plot.Add(cand);
  bool first = true;
  for (PolylineLayer& l : frusta) {
    if (first) l.label = "camera frusta";
    first = false;
    plot.Add(l);
  }
  PolylineLayer path;
  path.color = {44, 160, 44};
  path.thickness = 1.5;
  path.label = "path";
  MarkerLayer planned;
  planned.color = {214, 39, 40};
  planned.size = 6;
  planned.label = "planned poses (path order)";
  // Poses that fall on one spot of this view (a corner planned twice, or two poses one above the
  // other) get one marker whose label lists their numbers ("3,8"), not labels drawn over each
  // other.
  const double near = 0.004 * std::max(hi[0] - lo[0], hi[1] - lo[1]);
  for (size_t k = 0; k < plan.poses.size(); ++k) {
    const Eigen::Vector3d& p = plan.poses[k].position;
    path.points.push_back({p[a], p[b]});
    size_t at = 0;
    while (at < planned.points.size() &&
           std::hypot(planned.points[at][0] - p[a], planned.points[at][1] - p[b]) > near) {
      ++at;
    }
    if (at < planned.points.size()) {
      planned.names[at] += "," + std::to_string(k + 1);
    } else {
      planned.points.push_back({p[a], p[b]});
      planned.names.push_back(std::to_string(k + 1));
    }
  }
  plot.Add(path);
  plot.Add(planned);
  MarkerLayer cams;
  cams.color = {31, 119, 180};
  cams.shape = MarkerLayer::Shape::kSquare;
  cams.size = 8;
  cams.label = "cameras";
  for (const geometry::Camera& cam : rig.cameras) {
    cams.points.push_back({cam.c[a], cam.c[b]});
    cams.names.push_back(cam.name);
  }
  plot.Add(cams);
  return plot.RenderPng();
}

}  // namespace

std::vector<uint8_t> PlanFigurePng(const geometry::Rig& nominal,
                                   const std::vector<planning::PlanPose>& candidates,
                                   const planning::CalibrationPlan& plan,
                                   const std::vector<double>& random_sigma,
                                   const std::string& random_label) {
  const std::vector<uint8_t> views = ComposePngs(
      {PlanViewPng(nominal, candidates, plan, 0, 1), PlanViewPng(nominal, candidates, plan, 0, 2)},
      true);
  const planning::PlanPrediction& p = plan.prediction;
  const int n = static_cast<int>(p.parameter_names.size());
  double y_max = 0;
  MarkerLayer planned, random;
  planned.color = {214, 39, 40};
  planned.size = 6;
  planned.label = "planned (" + std::to_string(plan.poses.size()) + " poses)";
  random.color = {31, 119, 180};
  random.shape = MarkerLayer::Shape::kTriangle;
  random.size = 6;
  random.label = random_label;
  for (int j = 0; j < n; ++j) {
    const double s = 1e3 * p.Sigma(j);  // mm or mrad
    planned.points.push_back({j + 1.0, s});
    y_max = std::max(y_max, s);
    if (j < static_cast<int>(random_sigma.size()) && std::isfinite(random_sigma[j])) {
      random.points.push_back({j + 1.0, 1e3 * random_sigma[j]});
      y_max = std::max(y_max, 1e3 * random_sigma[j]);
    }
  }
  PlotOptions po;
  po.width = 1280;
  po.height = 420;
  po.equal_aspect = false;
  po.title = "predicted sigma per parameter (rotations in mrad, positions in mm)";
  po.x_label = "parameter";
  po.y_label = "sigma [mm or mrad]";
  po.x_categories = p.parameter_names;  // a tick per parameter, named
  Plot sigma(0.5, n + 0.5, 0, 1.15 * std::max(y_max, 1e-9), po);
  sigma.Add(planned);
  if (!random.points.empty()) sigma.Add(random);
  return ComposePngs({views, sigma.RenderPng()}, false);
}

}  // namespace vergence::report
