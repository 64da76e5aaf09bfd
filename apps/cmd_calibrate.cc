// vergence calibrate: a rig from logged robot motions (docs/method.md, "Calibration").
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "cli_common.h"
#include "commands.h"
#include "rig_output.h"
#include "vergence/board/board_json.h"
#include "vergence/calibration/calibrate.h"
#include "vergence/calibration/quality.h"
#include "vergence/evidence/calibration_markdown.h"
#include "vergence/io/motions_csv.h"
#include "vergence/io/rig_json.h"
#include "vergence/report/calibration_report.h"
#include "vergence/util/error.h"

namespace vergence::cli {
namespace {

struct CalibrateArgs {
  std::string log, init, output, report, refine, loss = "cauchy", cameras, points, board, format,
                                                 camera_frame = "optical", base_frame = "base_link",
                                                 holdout = "auto", solver = "auto", max_memory;
  int bootstrap = -1;  // -1: the default (200, none above 5000 poses)
  uint64_t bootstrap_seed = 1;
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

bool IsMarkdown(const std::string& path) {
  return path.size() > 3 && path.compare(path.size() - 3, 3, ".md") == 0;
}

// The held-out figure beside a Markdown report: q.md -> q_held_out.png.
std::string FigureFile(const std::string& report) {
  return report.substr(0, report.size() - 3) + "_held_out.png";
}

// --max-memory: a number of bytes, or with a unit kB, MB, GB, TB (powers of 1000; "8GB").
uint64_t ParseMaxMemory(const std::string& text) {
  const size_t digits = text.find_first_not_of("0123456789.");
  const std::string number = text.substr(0, digits),
                    unit = text.substr(std::min(digits, text.size()));
  const char* units[] = {"", "kB", "MB", "GB", "TB"};
  double scale = 0;
  for (int k = 0; k < 5; ++k) {
    if (unit == units[k]) scale = std::pow(1000.0, k);
  }
  char* end = nullptr;
  const double v = number.empty() ? 0 : std::strtod(number.c_str(), &end);
  Require(scale > 0 && end && *end == 0 && v >= 1 && v * scale < 1.8e19, Parameter{"max_memory"},
          "expected a number of bytes, optionally with a unit kB, MB, GB or TB (e.g. 8GB), got '" +
              text + "'");
  return static_cast<uint64_t>(v * scale);
}

// VERGENCE_MEMORY_AVAILABLE (bytes): replaces /proc/meminfo's MemAvailable in the memory check
// before solving. For tests (a limit without allocating one); not for production use.
uint64_t MemoryAvailableOverride() {
  const char* v = std::getenv("VERGENCE_MEMORY_AVAILABLE");
  if (!v || !*v) return 0;
  const std::string s(v);
  Require(s.size() <= 19 && s.find_first_not_of("0123456789") == std::string::npos && s != "0",
          "VERGENCE_MEMORY_AVAILABLE: expected a positive number of bytes (got '" + s + "')");
  return std::stoull(s);
}

calibration::QualityOptions QualityArgs(const CalibrateArgs& a) {
  calibration::QualityOptions q;
  q.holdout = ForParameter("holdout", [&] { return calibration::ParseHoldout(a.holdout); });
  if (a.bootstrap >= 0) {
    q.bootstrap = a.bootstrap;
    q.bootstrap_forced = true;
  }
  q.bootstrap_seed = a.bootstrap_seed;
  q.progress = !a.quiet;
  ForParameter("bootstrap", [&] { q.Check(); });
  return q;
}

// The quality lines of the summary on stdout.
void PrintQuality(const calibration::CalibrationQuality& q) {
  const calibration::ObservabilityResult& ob = q.observability;
  if (ob.valid) {
    std::printf("  observability: grade %s (%s)\n", ob.grade.c_str(), ob.grade_reason.c_str());
    if (!ob.weakest.empty()) {
      std::printf("    weakest: %s\n", ob.weakest[0].description.c_str());
    }
  }
  if (q.held_out) {
    std::printf("  held-out error (%s, %d refits):", q.held_out->method.c_str(), q.held_out->folds);
    for (const calibration::HeldOutCamera& c : q.held_out->cameras) {
      std::printf(" %s %.3f px (training %.3f)", c.name.c_str(), c.held_out_rms_px,
                  c.training_rms_px);
    }
    std::printf("; %zu pose%s named\n", q.held_out->flagged.size(),
                q.held_out->flagged.size() == 1 ? "" : "s");
  } else {
    std::printf("  held-out error: %s\n", q.held_out_skipped.c_str());
  }
  if (q.bootstrap && q.bootstrap->resamples > 0) {
    std::printf("  bootstrap (%d resamples, seed %llu): spread / sigma mean %.2f, median %.2f\n",
                q.bootstrap->resamples, static_cast<unsigned long long>(q.bootstrap->seed),
                q.bootstrap->mean_ratio, q.bootstrap->median_ratio);
  } else {
    std::printf("  bootstrap: %s\n", q.bootstrap_skipped.c_str());
  }
}

void Run(const CalibrateArgs& a) {
  const interop::RigFormat format = OutputFormat(a.format, a.output, "--format");
  const bool side = format != interop::RigFormat::kVergence;
  const bool markdown = IsMarkdown(a.report);
  CheckOutputPaths(
      {a.output, a.report, side ? SideFile(a.output) : "", markdown ? FigureFile(a.report) : ""});
  const calibration::QualityOptions qo = QualityArgs(a);
  calibration::CalibrateOptions o;
  if (!a.refine.empty()) o.refine = calibration::ParseRefine(a.refine);
  o.loss = calibration::ParseLoss(a.loss);
  o.loss_scale_px = a.loss_scale;
  o.max_iterations = a.max_iterations;
  o.threads = a.threads;
  o.seed = a.seed;
  o.progress = !a.quiet;
  o.memory_available_bytes = MemoryAvailableOverride();
  if (!a.max_memory.empty()) o.max_memory = ParseMaxMemory(a.max_memory);
  o.solver = calibration::ParseSolver(a.solver);
  o.Check();
  Require(a.board.empty() || !a.points.empty(), Parameter{"board"},
          "needs " + Param("points") +
              " with the board's observations (track-markers --board writes them)");
  const io::MotionLog log = io::ReadMotions(a.log);
  calibration::CalibrationData data;
  if (a.points.empty()) {
    data = calibration::FromMotionLog(log);
  } else {
    const std::vector<io::PointObservation> points =
        io::ReadPointObservations(a.points, static_cast<int>(log.samples.size()), log.num_cameras);
    data = a.board.empty() ? calibration::FromPointObservations(log, points, a.points)
                           : calibration::FromBoardObservations(log, board::ReadBoard(a.board),
                                                                points, a.points, a.board);
  }
  geometry::RigCheckOptions check;
  check.require_extrinsics = false;
  io::RigFile init;
  if (!a.init.empty()) init = ReadRigArg(a.init, check);
  const nlohmann::json* base = a.init.empty() ? nullptr : &init.document;
  if (!a.cameras.empty()) {
    // A subset of the log's cameras, by 1-based number (or by name in --init).
    const std::vector<int> pick = calibration::CameraIndices(
        Split(a.cameras, ','), data.num_cameras, a.init.empty() ? nullptr : &init.rig);
    data = calibration::SelectCameras(data, pick);
    if (!a.init.empty()) {
      geometry::Rig sub;
      for (int i : pick) sub.cameras.push_back(init.rig.cameras[i]);
      init.rig = sub;
    }
    base = nullptr;
  }
  const geometry::Rig* init_rig = a.init.empty() ? nullptr : &init.rig;
  // What the solve will take, before it starts (on a terminal, beside the progress line).
  if (!a.quiet && isatty(STDERR_FILENO)) {
    std::fprintf(stderr, "calibrate: %s\n",
                 calibration::EstimateCalibration(data, init_rig, o).Describe().c_str());
  }
  const calibration::CalibrateSummary s = calibration::Calibrate(data, init_rig, o, a.init);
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
  const calibration::CalibrationQuality q = calibration::AnalyseQuality(data, s, qo);
  if (markdown) {
    const std::optional<report::Plot> fig = report::HeldOutFigure(q);
    const std::string figure = FigureFile(a.report);
    if (fig) files.Add(figure, fig->RenderPng());
    files.Add(a.report,
              report::CalibrationQualityMarkdown(
                  s, q, a.log, fig ? std::filesystem::path(figure).filename().string() : ""));
  } else if (!a.report.empty()) {
    nlohmann::json rep = calibration::CalibrationReportJson(s, a.log, a.init);
    rep["quality"] = calibration::QualityJson(q);
    files.Add(a.report, rep.dump(2) + "\n");
  }
  PrintWarnings(s.warnings);
  PrintWarnings(q.warnings);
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
  if (s.has_board) {
    const Eigen::AngleAxisd aa(s.board_rotation);
    const Eigen::Vector3d axis = aa.angle() * aa.axis() * 180.0 / M_PI;
    std::printf(
        "  board in tool: t %.4f %.4f %.4f m (sigma %.2f %.2f %.2f mm), rotation vector "
        "%.3f %.3f %.3f deg\n",
        s.board_translation.x(), s.board_translation.y(), s.board_translation.z(),
        s.board_std_translation_mm.x(), s.board_std_translation_mm.y(),
        s.board_std_translation_mm.z(), axis.x(), axis.y(), axis.z());
  }
  if (s.one_pixel.valid) {
    std::printf("  one pixel at the workspace centre: %.2f mm lateral, %.2f mm depth\n",
                s.one_pixel.lateral_mm, s.one_pixel.depth_mm);
  }
  PrintQuality(q);
}

struct CompareArgs {
  std::string truth, real, output;
  int seeds = 20, samples = 300;
  bool quiet = false;
};

void RunCompare(const CompareArgs& a) {
  CheckOutputPaths({a.output});
  const io::RigFile truth = ReadRigArg(a.truth);
  evidence::ComparisonOptions o;
  o.seeds = a.seeds;
  o.samples = a.samples;
  o.real_data_dir = a.real;
  o.progress = !a.quiet;
  PendingOutputs files;
  files.Add(a.output, evidence::CalibrationComparisonMarkdown(truth.rig, a.truth, o));
  files.WriteAll();
}

}  // namespace

void RegisterCalibrate(CLI::App* app) {
  auto c = std::make_shared<CompareArgs>();
  CLI::App* compare = app->add_subcommand(
      "compare-calibration",
      "Write reports/calibration.md: vergence's calibration against OpenCV (solvePnP,\n"
      "solvePnPRansac, calibrateCamera with fixed intrinsics) on simulated logs of --true,\n"
      "and the real recording in --real, with OpenCV's hand-eye solvers (calibrateHandEye,\n"
      "calibrateRobotWorldHandEye) on it and on simulated logs of its geometry.");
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
      "from a DLT (and everything is refined). Every calibration reports its quality: the\n"
      "observability grade and weakest directions, held-out errors naming bad poses, and the\n"
      "bootstrap spread beside the covariance sigma (docs/method.md, \"Calibration quality\").\n"
      "Degenerate motions are refused (exit 2) before solving. For tests only, the environment\n"
      "variable VERGENCE_MEMORY_AVAILABLE (bytes) replaces MemAvailable in the memory check.");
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
  cmd->add_option("--report", a->report,
                  "calibration report: JSON (vergence.calibration-report/1 with its quality "
                  "section), or, for a name ending in .md, the quality report in Markdown with "
                  "the held-out figure beside it (NAME_held_out.png)");
  cmd->add_option("--holdout", a->holdout,
                  "held-out error: auto (leave-one-out up to 300 poses, 10-fold above, none "
                  "above 20000 poses or 200000 observations), loo, kfold:K or none (default "
                  "auto)");
  cmd->add_option("--bootstrap", a->bootstrap,
                  "bootstrap resamples of the poses (default 200; none by default above 5000 "
                  "poses or 200000 observations; 0: none)");
  cmd->add_option("--bootstrap-seed", a->bootstrap_seed, "bootstrap seed (default 1)");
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
  cmd->add_option("--board", a->board,
                  "the calibration board (vergence.board/1) whose points --points observes "
                  "(point_id = the board's point id): one rigid target, its pose on the tool "
                  "estimated");
  cmd->add_option("--cameras", a->cameras, "calibrate only these cameras (numbers or names)");
  cmd->add_option("--threads", a->threads, "solver threads (default 1)");
  Choices(cmd->add_option("--solver", a->solver,
                          "auto|ceres|streaming: Ceres' problem, or the streaming normal "
                          "equations that store nothing per observation (default auto: "
                          "streaming from 100000 observations on)"),
          {"auto", "ceres", "streaming"});
  cmd->add_option("--max-memory", a->max_memory,
                  "the most memory the calibration may take, bytes or with a unit (8GB; "
                  "default: the machine's available memory); a log estimated to need more is "
                  "refused before solving");
  cmd->add_option("--seed", a->seed, "RANSAC seed (default 1)");
  AddQuietFlag(cmd, &a->quiet);
  cmd->callback([a] { Run(*a); });
}

}  // namespace vergence::cli
