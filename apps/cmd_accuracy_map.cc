// vergence accuracy-map: the predicted 1σ error of a triangulated point (pixel noise, the
// calibration's covariance, both) and the set-point precision of image-based servoing over a
// plane or a volume (stability/accuracy.h).
#include <cstdio>
#include <memory>

#include "cli_common.h"
#include "commands.h"
#include "map_args.h"
#include "vergence/io/covariance_json.h"
#include "vergence/io/rig_json.h"
#include "vergence/report/accuracy_output.h"
#include "vergence/stability/accuracy.h"
#include "vergence/util/error.h"

namespace vergence::cli {
namespace {

struct Args {
  MapArgs map;
  OutputFlags out;
  double noise_px = 1.0;
  bool quiet = false;
};

void PrintSummary(const stability::AccuracyMap& map, const nlohmann::json& summary) {
  std::printf("accuracy map, %s points (valid %s, visible %s), noise %g px\n",
              Thousands(map.Points()).c_str(),
              Thousands(summary["valid_points"].get<int64_t>()).c_str(),
              Thousands(summary["visible_points"].get<int64_t>()).c_str(),
              summary["noise_px"].get<double>());
  const nlohmann::json& s = summary["of_visible"];
  for (const char* name : {"depth_px_mm", "lateral_px_mm", "depth_cal_mm", "lateral_cal_mm",
                           "depth_total_mm", "lateral_total_mm", "servo_precision_mm"}) {
    const nlohmann::json& c = s[name];
    if (c["median"].is_null()) continue;
    std::printf("  %-19s median %.4g, min %.4g, max %.4g (valid visible points)\n", name,
                c["median"].get<double>(), c["min"].get<double>(), c["max"].get<double>());
  }
  std::printf("  computed in   %.4f s (%s, %d thread%s)\n", map.compute_seconds,
              Rate(map.PointsPerSecond()).c_str(), map.threads_used,
              map.threads_used == 1 ? "" : "s");
}

void Run(const Args& a) {
  ResolvedMap r;
  r.problem.planar = false;
  r.problem.estimate = LoadStereo(a.map.estimate, a.map.cameras);
  r.problem.truth = r.problem.estimate;  // the figure's cameras
  ResolveRigGrid(a.map, &r);
  Require(a.out.png.empty() || !r.volume, "--png needs --plane (a volume has no single figure)");
  CheckOutputPaths({a.out.csv, a.out.png, a.out.json});
  stability::AccuracyOptions o;
  o.noise_px = a.noise_px;
  Require(std::isfinite(o.noise_px) && o.noise_px > 0,
          "--noise-px: expected the pixel noise's standard deviation, > 0 px");
  o.projection =
      ForParameter("projection", [&] { return control::ParseReduction(a.map.projection); });
  o.image_margin_px = a.map.image_margin;
  o.threads = a.map.threads;
  o.progress = !a.quiet;
  ForParameter("image_margin",
               [&] { stability::CheckImageMargin(r.problem.estimate, o.image_margin_px); });
  for (const geometry::Camera& cam : r.problem.estimate.cameras) {
    Require(cam.has_intrinsics, "--estimate " + a.map.estimate + ": camera " + cam.name +
                                    " has no K: pixel noise needs the intrinsics");
  }
  geometry::RigCovariance cov;
  if (!a.map.covariance.empty()) cov = io::ReadCovariance(a.map.covariance, &r.problem.estimate);
  const stability::AccuracyModel model = ForParameter("covariance", [&] {
    return stability::AccuracyModel(r.problem.estimate, a.map.covariance.empty() ? nullptr : &cov,
                                    o);
  });
  const stability::AccuracyMap map =
      stability::ComputeAccuracyMap(model, r.problem.x, r.problem.y, r.problem.z);
  nlohmann::json inputs = {{"estimate_file", a.map.estimate},
                           {"estimate", io::RigToJson(r.problem.estimate)},
                           {"slice", SliceJson(a.map)}};
  const nlohmann::json summary = report::AccuracyMapJson(map, model, inputs, a.map.covariance);
  if (!a.out.Any()) {
    PrintSummary(map, summary);
    return;
  }
  PendingOutputs files;
  if (!a.out.csv.empty()) files.Add(a.out.csv, report::AccuracyCsv(map));
  if (!a.out.png.empty()) {
    char title[200];
    std::snprintf(title, sizeof(title), "Depth error (1 sigma): %g px noise%s", o.noise_px,
                  model.has_covariance() ? " + calibration covariance" : "");
    r.figure.title = title;
    files.Add(a.out.png, report::RenderAccuracyPng(map, r.figure));
  }
  if (!a.out.json.empty()) files.Add(a.out.json, summary.dump(2) + "\n");
  files.WriteAll();
}

}  // namespace

void RegisterAccuracyMap(CLI::App* app) {
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app->add_subcommand(
      "accuracy-map",
      "Map the predicted 1-sigma error of a triangulated point over a plane or volume: depth "
      "(along the mean viewing direction) and lateral, from pixel noise (--noise-px), from the "
      "calibration's covariance (--covariance) and both; and the set-point precision of "
      "image-based servoing (pixel noise only).");
  cmd->add_option("--estimate", a->map.estimate,
                  "the calibrated rig (a rig file with intrinsics: vergence.rig/1 or another "
                  "tool's, docs/formats.md)")
      ->required();
  cmd->add_option("--cameras", a->map.cameras,
                  "pick two cameras A,B (names or numbers) of a larger rig");
  cmd->add_option("--covariance", a->map.covariance,
                  "the calibration's covariance (rig JSON written by vergence calibrate): adds "
                  "the _cal columns and the total");
  cmd->add_option("--noise-px", a->noise_px,
                  "standard deviation of each image coordinate (px, default 1)");
  Choices(cmd->add_option("--projection", a->map.projection,
                          "the servo's reduction for servo_precision_mm: "
                          "drop1|drop2|drop3|drop4|position|full (default drop4)"),
          control::ReductionNames());
  AddGridFlags(cmd, &a->map);
  AddImageMarginFlag(cmd, &a->map);
  cmd->add_option("-o,--csv", a->out.csv,
                  "write the map as CSV (x,y,z,valid,visible,reason, then the errors in mm)");
  AddOutputFlags(cmd, &a->out, /*with_csv=*/false);
  AddQuietFlag(cmd, &a->quiet);
  cmd->callback([a] { Run(*a); });
}

}  // namespace vergence::cli
