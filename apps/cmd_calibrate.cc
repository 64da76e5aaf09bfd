// vergence calibrate: a rig from logged robot motions (docs/method.md, "Calibration").
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli_common.h"
#include "commands.h"
#include "rig_output.h"
#include "vergence/calibration/calibrate.h"
#include "vergence/calibration/comparison.h"
#include "vergence/io/motions_csv.h"
#include "vergence/io/rig_json.h"
#include "vergence/report/calibration_report.h"
#include "vergence/util/error.h"

namespace vergence::cli {
namespace {

struct CalibrateArgs {
  std::string log, init, output, report, refine, loss = "cauchy", cameras, points, format,
                                                 camera_frame = "optical", base_frame = "base_link";
  double loss_scale = 1.0;
  int max_iterations = 100, threads = 1;
  uint64_t seed = 1;
  bool quiet = false;
};

// The side file of a calibration written in another tool's format: the whole calibrated
// vergence.rig/1 (std, covariance, statistics), which --covariance reads: cal.yaml ->
// cal.vergence.json.
std::string SideFile(const std::string& output) {
  std::string p = output;
  for (size_t at; (at = p.find("{camera}")) != std::string::npos;) p.replace(at, 8, "rig");
  const std::filesystem::path path(p);
  return (path.parent_path() / (path.stem().string() + ".vergence.json")).string();
}

void Run(const CalibrateArgs& a) {
  const interop::RigFormat format = OutputFormat(a.format, a.output, "--format");
  const bool side = format != interop::RigFormat::kVergence;
  CheckOutputPaths({a.output, a.report, side ? SideFile(a.output) : ""});
  calibration::CalibrateOptions o;
  if (!a.refine.empty()) o.refine = calibration::ParseRefine(a.refine);
  o.loss = calibration::ParseLoss(a.loss);
  o.loss_scale_px = a.loss_scale;
  o.max_iterations = a.max_iterations;
  o.threads = a.threads;
  o.seed = a.seed;
  o.progress = !a.quiet;
  o.Check();
  const io::MotionLog log = io::ReadMotions(a.log);
  calibration::CalibrationData data =
      a.points.empty() ? calibration::FromMotionLog(log)
                       : calibration::FromPointObservations(
                             log,
                             io::ReadPointObservations(
                                 a.points, static_cast<int>(log.samples.size()), log.num_cameras),
                             a.points);
  geometry::RigCheckOptions check;
  check.require_extrinsics = false;
  io::RigFile init;
  if (!a.init.empty()) init = ReadRigArg(a.init, check);
  const nlohmann::json* base = a.init.empty() ? nullptr : &init.document;
  if (!a.cameras.empty()) {
    // A subset of the log's cameras, by 1-based number (or by name in --init).
    std::vector<int> pick;
    for (const std::string& key : Split(a.cameras, ',')) {
      int idx = -1;
      if (!a.init.empty()) {
        idx = geometry::FindCamera(init.rig, key);
      } else if (!key.empty() && key.size() <= 9 &&
                 key.find_first_not_of("0123456789") == std::string::npos) {
        idx = std::stoi(key) - 1;  // at most 9 digits: fits an int; longer is no camera
      }
      Require(idx >= 0 && idx < data.num_cameras, "--cameras: no camera '" + key +
                                                      "' (the log has cameras 1.." +
                                                      std::to_string(data.num_cameras) + ")");
      pick.push_back(idx);
    }
    data = calibration::SelectCameras(data, pick);
    if (!a.init.empty()) {
      geometry::Rig sub;
      for (int i : pick) sub.cameras.push_back(init.rig.cameras[i]);
      init.rig = sub;
    }
    base = nullptr;
  }
  const calibration::CalibrateSummary s =
      calibration::Calibrate(data, a.init.empty() ? nullptr : &init.rig, o, a.init);
  PendingOutputs files;
  const nlohmann::json calibrated = calibration::CalibratedRigJson(s, base);
  std::string side_file;
  if (!side) {
    files.Add(a.output, calibrated.dump(1) + "\n");
  } else {
    interop::WriteOptions wo;
    wo.camera_frame = interop::ParseCameraFrame(a.camera_frame);
    wo.base_frame = a.base_frame;
    AddRigFiles(&files, s.rig, format, a.output, wo);
    side_file = SideFile(a.output);
    files.Add(side_file, calibrated.dump(1) + "\n");
  }
  if (!a.report.empty()) {
    files.Add(a.report, calibration::CalibrationReportJson(s, a.log, a.init).dump(2) + "\n");
  }
  PrintWarnings(s.warnings);
  files.WriteAll();
  if (a.output == "-" || a.report == "-") return;
  std::printf(
      "calibrated %zu camera%s from %s (%s loss, refine %s): %s after %d iterations, "
      "%.1f ms\n",
      s.cameras.size(), s.cameras.size() == 1 ? "" : "s", a.log.c_str(),
      calibration::ToString(s.loss).c_str(), calibration::ToString(s.refine).c_str(),
      s.termination.c_str(), s.iterations, 1e3 * s.total_seconds);
  if (side) {
    std::printf("  rig written as %s to %s; covariance and statistics in %s\n",
                interop::FormatName(format).c_str(), a.output.c_str(), side_file.c_str());
  }
  for (size_t i = 0; i < s.cameras.size(); ++i) {
    const calibration::CameraStats& c = s.cameras[i];
    std::printf(
        "  %-8s %4d used %3d rejected  RMS %.3f px  sigma rot %.4f %.4f %.4f deg  "
        "centre %.3f %.3f %.3f mm\n",
        c.name.c_str(), c.used, c.rejected, c.rms_px, c.std_rotation_deg[0], c.std_rotation_deg[1],
        c.std_rotation_deg[2], c.std_centre_mm[0], c.std_centre_mm[1], c.std_centre_mm[2]);
  }
  for (size_t p = 0; p < s.tool_points.size(); ++p) {
    std::printf("  tool point %.4f %.4f %.4f m (sigma %.2f %.2f %.2f mm)\n", s.tool_points[p].x(),
                s.tool_points[p].y(), s.tool_points[p].z(), 1e3 * s.tool_points_std[p].x(),
                1e3 * s.tool_points_std[p].y(), 1e3 * s.tool_points_std[p].z());
  }
  if (s.one_pixel.valid) {
    std::printf("  one pixel at the workspace centre: %.2f mm lateral, %.2f mm depth\n",
                s.one_pixel.lateral_mm, s.one_pixel.depth_mm);
  }
}

struct CompareArgs {
  std::string truth, real, output;
  int seeds = 20, samples = 300;
  bool quiet = false;
};

void RunCompare(const CompareArgs& a) {
  CheckOutputPaths({a.output});
  const io::RigFile truth = ReadRigArg(a.truth);
  calibration::ComparisonOptions o;
  o.seeds = a.seeds;
  o.samples = a.samples;
  o.real_data_dir = a.real;
  o.progress = !a.quiet;
  PendingOutputs files;
  files.Add(a.output, report::CalibrationComparisonMarkdown(truth.rig, a.truth, o));
  files.WriteAll();
}

}  // namespace

void RegisterCalibrate(CLI::App* app) {
  auto c = std::make_shared<CompareArgs>();
  CLI::App* compare = app->add_subcommand(
      "compare-calibration",
      "Write reports/calibration.md: vergence's calibration against OpenCV (solvePnP,\n"
      "solvePnPRansac, calibrateCamera with fixed intrinsics) on simulated logs of --true,\n"
      "and the real recording in --real.");
  compare->add_option("--true", c->truth, "true rig of the simulated logs")->required();
  compare->add_option("--real", c->real, "folder of the real recording (e.g. data/real)");
  compare->add_option("--seeds", c->seeds, "simulated logs (default 20)");
  compare->add_option("--samples", c->samples, "samples per log (default 300)");
  compare->add_option("-o,--output", c->output, "markdown file ('-' for standard output)")
      ->required();
  AddQuietFlag(compare, &c->quiet);
  compare->callback([c] { RunCompare(*c); });

  auto a = std::make_shared<CalibrateArgs>();
  CLI::App* cmd = app->add_subcommand(
      "calibrate",
      "Calibrate a rig from a vergence.motions/1 log: one Ceres problem over all cameras (and\n"
      "the tracked point's tool offset when orientations are logged), robust loss, outlier\n"
      "flagging, a final least-squares solve on the inliers and its covariance. --init with\n"
      "poses starts from them; with intrinsics only, from solvePnPRansac; without --init,\n"
      "from a DLT (and everything is refined).");
  cmd->add_option("--log", a->log, "logged motions (vergence.motions/1 CSV)")->required();
  cmd->add_option("--init", a->init,
                  "nominal rig, or an intrinsics-only rig (vergence.rig/1, or another tool's: "
                  "OpenCV, ROS camera_info, Kalibr, ...)");
  cmd->add_option("-o,--output", a->output,
                  "calibrated rig: vergence.rig/1 JSON, or the --format of another tool (with "
                  "{camera} in the name for one file per camera)")
      ->required();
  Choices(cmd->add_option("--format", a->format,
                          "format of --output (default: from its name, vergence for .json): "
                          "vergence, opencv, ros, kalibr, easy_handeye2, moveit, tf or urdf; "
                          "other than vergence, the full result (std, covariance) also goes to "
                          "NAME.vergence.json"),
          interop::FormatNames());
  AddFrameOptions(cmd, &a->camera_frame, &a->base_frame, false);
  cmd->add_option("--report", a->report, "calibration report (JSON)");
  Choices(cmd->add_option("--refine", a->refine,
                          "none|intrinsics|distortion|all (default none with --init "
                          "intrinsics, all without)"),
          calibration::RefineNames());
  Choices(cmd->add_option("--loss", a->loss, "cauchy|huber|none (default cauchy)"),
          calibration::LossNames());
  cmd->add_option("--loss-scale", a->loss_scale, "robust loss scale in pixels (default 1)");
  cmd->add_option("--max-iterations", a->max_iterations, "per solver stage (default 100)");
  cmd->add_option("--points", a->points,
                  "observations of several tracked points (CSV idx,cam,point_id,u,v; idx = 0-based "
                  "log row, cam 0-based) instead of the log's u/v; needs orientations");
  cmd->add_option("--cameras", a->cameras, "calibrate only these cameras (numbers or names)");
  cmd->add_option("--threads", a->threads, "Ceres threads (default 1)");
  cmd->add_option("--seed", a->seed, "RANSAC seed (default 1)");
  AddQuietFlag(cmd, &a->quiet);
  cmd->callback([a] { Run(*a); });
}

}  // namespace vergence::cli
