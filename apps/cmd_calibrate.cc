// vergence calibrate: a rig from logged robot motions (docs/method.md, "Calibration").
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <numeric>
#include <optional>

#include "cli_common.h"
#include "commands.h"
#include "rig_output.h"
#include "vergence/board/board_json.h"
#include "vergence/calibration/board_views.h"
#include "vergence/calibration/calibrate.h"
#include "vergence/calibration/quality.h"
#include "vergence/calibration/trajectory.h"
#include "vergence/evidence/calibration_markdown.h"
#include "vergence/io/motions_csv.h"
#include "vergence/io/rig_json.h"
#include "vergence/recording/import.h"
#include "vergence/report/calibration_html.h"
#include "vergence/report/calibration_report.h"
#include "vergence/report/map_html.h"
#include "vergence/util/atomic_file.h"
#include "vergence/util/error.h"

namespace vergence::cli {
namespace {
// A calibration estimated to take at least this long says so before it starts.
constexpr double kAnnouncedSeconds = 2.0;

struct CalibrateArgs {
  std::string log, init, output, report, html, residuals, refine,
      loss = "cauchy", cameras, points, board, format, camera_frame = "optical",
      base_frame = "base_link", holdout = "auto", trajectory, time_offset = "none", solver = "auto",
      max_memory, update_import;
  double max_time_offset = 0.2;
  int bootstrap = -1;  // -1: the default (200, none above 5000 poses)
  uint64_t bootstrap_seed = 1;
  double loss_scale = 1.0;
  int max_iterations = 100, threads = 1;
  uint64_t seed = 1;
  bool quiet = false, no_robot = false;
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

bool IsHtml(const std::string& path) {
  return path.size() > 5 && path.compare(path.size() - 5, 5, ".html") == 0;
}

// The interactive page: --html, or --report with a name ending in .html.
std::string PageFile(const CalibrateArgs& a) {
  Require(a.html.empty() || !IsHtml(a.report), Parameter{"html"},
          "gives the page that " + Param("report") + " '" + a.report +
              "' names already: give one of them");
  return a.html.empty() && IsHtml(a.report) ? a.report : a.html;
}

// The residuals CSV beside a page when --residuals is not given: cal.html -> cal_residuals.csv.
std::string ResidualsBeside(const std::string& page) {
  return std::filesystem::path(page).replace_extension("").string() + "_residuals.csv";
}

// Whether the calibration writes a page or a residuals CSV: only then are the residuals of every
// observation computed (a whole recording has millions of them).
bool WantsResiduals(const CalibrateArgs& a) { return !a.residuals.empty() || !PageFile(a).empty(); }

// The page and the residuals CSV of a calibration: --residuals when given, and beside a page
// that shows its observations decimated (the page links it).
void AddPageFiles(const CalibrateArgs& a, const report::CalibrationPageInput& in,
                  PendingOutputs* files) {
  const std::string page = PageFile(a);
  report::CalibrationPageOptions po;
  std::string residuals = a.residuals;
  if (!page.empty() && residuals.empty() &&
      report::CalibrationPageStride(*in.summary, po.max_display_observations) > 1) {
    residuals = ResidualsBeside(page);
  }
  if (!residuals.empty()) files->Add(residuals, report::CalibrationResidualsCsv(in));
  if (page.empty()) return;
  po.log = a.log;
  po.init = a.init;
  po.points = a.points;
  po.board = a.board;
  po.title = "Calibration of " +
             std::filesystem::path(a.log.empty() ? a.points : a.log).filename().string();
  if (!residuals.empty() && residuals != "-")
    po.residuals_href = report::RelativeHref(page, residuals);
  files->Add(page, report::CalibrationHtml(in, po));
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

// The calibrated rig in --output (vergence.rig/1, or --format with the whole result in the side
// file, whose name is returned; empty for vergence.rig/1).
std::string AddCalibratedRig(const CalibrateArgs& a, interop::RigFormat format,
                             const calibration::CalibrateSummary& s, const nlohmann::json* base,
                             PendingOutputs* files) {
  const nlohmann::json calibrated = calibration::CalibratedRigJson(s, base);
  if (format == interop::RigFormat::kVergence) {
    files->Add(a.output, calibrated.dump(1) + "\n");
    return "";
  }
  interop::WriteOptions wo;
  wo.camera_frame = interop::ParseCameraFrame(a.camera_frame);
  wo.base_frame = a.base_frame;
  AddRigFiles(files, s.rig, format, a.output, wo);
  const std::string side_file = SideFile(a.output);
  files->Add(side_file, calibrated.dump(1) + "\n");
  return side_file;
}

void PrintCameras(const calibration::CalibrateSummary& s) {
  for (size_t i = 0; i < s.cameras.size(); ++i) {
    const calibration::CameraStats& c = s.cameras[i];
    std::printf(
        "  %-8s %4d used %3d rejected  RMS %.3f px  sigma rot %.4f %.4f %.4f deg  "
        "centre %.3f %.3f %.3f mm\n",
        c.name.c_str(), c.used, c.rejected, c.rms_px, c.std_rotation_deg[0], c.std_rotation_deg[1],
        c.std_rotation_deg[2], c.std_centre_mm[0], c.std_centre_mm[1], c.std_centre_mm[2]);
  }
}

// The solver's options of both calibrations (with and without robot poses).
calibration::CalibrateOptions SolverArgs(const CalibrateArgs& a) {
  calibration::CalibrateOptions o;
  if (!a.refine.empty()) o.refine = calibration::ParseRefine(a.refine);
  o.loss = calibration::ParseLoss(a.loss);
  o.loss_scale_px = a.loss_scale;
  o.max_iterations = a.max_iterations;
  o.threads = a.threads;
  o.Check();
  return o;
}

// The largest image index of --points without robot poses (idx bounds the per-image board
// poses that are allocated).
constexpr int kMaxBoardImages = 100000;

// calibrate --board --points --no-robot: intrinsics and relative poses, one board pose an image.
void RunNoRobot(const CalibrateArgs& a, interop::RigFormat format) {
  Require(a.log.empty(), Parameter{"log"},
          "is not read with " + Param("no_robot") +
              " (a board moved by hand has no robot poses); leave it out, or leave out " +
              Param("no_robot") + " for a board on the tool");
  Require(!a.board.empty() && !a.points.empty(), Parameter{"no_robot"},
          "needs " + Param("board") + " and " + Param("points") +
              " (the board's points in each image, as track-markers --board writes them)");
  Require(!a.init.empty(), Parameter{"no_robot"},
          "needs " + Param("init") +
              " with each camera's image size and nominal intrinsics (the starting point; "
              "--refine none keeps them and calibrates the cameras' relative poses alone)");
  Require((a.report.empty() || IsHtml(a.report)) && a.cameras.empty(), Parameter{"no_robot"},
          "calibrates every camera of " + Param("init") +
              " and writes the rig, the page and the residuals alone: " + Param("report") +
              " in JSON or Markdown (its quality analysis) and " + Param("cameras") +
              " need robot poses");
  const calibration::CalibrateOptions o = SolverArgs(a);
  geometry::RigCheckOptions check;
  check.require_extrinsics = false;
  const io::RigFile init = ReadRigArg(a.init, check);
  const int nc = static_cast<int>(init.rig.cameras.size());
  const board::Board board = board::ReadBoard(a.board);
  const std::vector<io::PointObservation> points =
      io::ReadPointObservations(a.points, kMaxBoardImages, nc);
  int images = 0;
  for (const io::PointObservation& p : points) images = std::max(images, p.sample + 1);
  const calibration::CalibrationData data =
      calibration::FromBoardViews(board, points, a.points, a.board, nc, images);
  const calibration::BoardViewsSummary r =
      calibration::CalibrateBoardViews(data, init.rig, o, a.init);
  const calibration::CalibrateSummary& s = r.calibration;
  PendingOutputs files;
  const std::string side_file = AddCalibratedRig(a, format, s, &init.document, &files);
  if (WantsResiduals(a)) {
    const std::vector<calibration::ObservationResidual> residuals =
        calibration::ObservationResiduals(data, r);
    AddPageFiles(a, {&data, &s, &residuals, nullptr, false}, &files);
  }
  PrintWarnings(s.warnings);
  files.WriteAll();
  if (a.output == "-") return;
  int placed = 0;
  for (const auto& b : r.board_in_W) placed += b.has_value();
  std::printf(
      "calibrated %zu camera%s from %s without robot poses (the board placed in %d of %d images, "
      "refine %s, %s loss): %s after %d iterations, %.1f ms; poses relative to '%s'\n",
      s.cameras.size(), s.cameras.size() == 1 ? "" : "s", a.points.c_str(), placed, images,
      calibration::ToString(s.refine).c_str(), calibration::ToString(s.loss).c_str(),
      s.termination.c_str(), s.iterations, 1e3 * s.total_seconds, s.cameras[0].name.c_str());
  if (!side_file.empty()) {
    std::printf("  rig written as %s to %s; covariance and statistics in %s\n",
                interop::FormatName(format).c_str(), a.output.c_str(), side_file.c_str());
  }
  PrintCameras(s);
  for (size_t i = 0; i < s.cameras.size(); ++i) {
    const Eigen::Matrix3d& K = s.rig.cameras[i].K;
    std::printf("  %-8s fx %.2f fy %.2f u0 %.2f v0 %.2f px", s.cameras[i].name.c_str(), K(0, 0),
                K(1, 1), K(0, 2), K(1, 2));
    for (const auto& [name, v] : s.cameras[i].std_intrinsics) {
      std::printf("  sigma %s %.3g", name.c_str(), v);
    }
    std::printf("\n");
  }
}

void Run(const CalibrateArgs& a) {
  const interop::RigFormat format = OutputFormat(a.format, a.output, "--format");
  const bool side = format != interop::RigFormat::kVergence;
  const bool markdown = IsMarkdown(a.report);
  const std::string page = PageFile(a);
  const std::string import_json =
      a.update_import.empty() ? ""
                              : (std::filesystem::path(a.update_import) / "import.json").string();
  CheckOutputPaths({a.output, a.report, side ? SideFile(a.output) : "",
                    markdown ? FigureFile(a.report) : "", IsHtml(a.report) ? "" : a.html,
                    a.residuals, !page.empty() && a.residuals.empty() ? ResidualsBeside(page) : "",
                    import_json});
  Require(a.update_import.empty() || a.time_offset != "none", Parameter{"update_import"},
          "writes the clock offset: give " + Param("time_offset") + " estimate or SECONDS with " +
              Param("trajectory"));
  if (a.no_robot) return RunNoRobot(a, format);
  Require(!a.log.empty(), Parameter{"log"},
          "is required: the logged robot motions (without robot poses, a board moved by hand: " +
              Param("board") + " " + Param("points") + " " + Param("no_robot") + ")");
  const calibration::QualityOptions qo = QualityArgs(a);
  calibration::CalibrateOptions o = SolverArgs(a);
  o.seed = a.seed;
  o.progress = !a.quiet;
  o.memory_available_bytes = MemoryAvailableOverride();
  o.time_offset = calibration::ParseTimeOffset(a.time_offset);
  o.max_time_offset_s = a.max_time_offset;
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
  std::vector<int> columns(data.num_cameras);  // the log's cameras calibrated (0-based)
  std::iota(columns.begin(), columns.end(), 0);
  if (!a.cameras.empty()) {
    // A subset of the log's cameras, by 1-based number (or by name in --init).
    const std::vector<int> pick = calibration::CameraIndices(
        Split(a.cameras, ','), data.num_cameras, a.init.empty() ? nullptr : &init.rig);
    data = calibration::SelectCameras(data, pick);
    columns = pick;
    if (!a.init.empty()) {
      geometry::Rig sub;
      for (int i : pick) sub.cameras.push_back(init.rig.cameras[i]);
      init.rig = sub;
    }
    base = nullptr;
  }
  if (!a.trajectory.empty()) {
    data.trajectory = std::make_shared<const calibration::TrajectoryInterpolant>(
        io::ReadTrajectoryCsv(a.trajectory));
  }
  const geometry::Rig* init_rig = a.init.empty() ? nullptr : &init.rig;
  // What the solve will take, before it starts (on a terminal, above the progress line), for
  // a log that takes long enough to ask (the JSON report holds the estimate always).
  if (!a.quiet && isatty(STDERR_FILENO)) {
    const calibration::CalibrationEstimate estimate =
        calibration::EstimateCalibration(data, init_rig, o);
    if (estimate.seconds >= kAnnouncedSeconds ||
        estimate.solver == calibration::Solver::kStreaming) {
      std::fprintf(stderr, "calibrate: %s\n", estimate.Describe().c_str());
    }
  }
  const calibration::CalibrateSummary s = calibration::Calibrate(data, init_rig, o, a.init);
  PendingOutputs files;
  const std::string side_file = AddCalibratedRig(a, format, s, base, &files);
  const calibration::CalibrationQuality q = calibration::AnalyseQuality(data, s, qo);
  if (markdown) {
    const std::optional<report::Plot> fig = report::HeldOutFigure(q);
    const std::string figure = FigureFile(a.report);
    if (fig) files.Add(figure, fig->RenderPng());
    files.Add(a.report,
              report::CalibrationQualityMarkdown(
                  s, q, a.log, fig ? std::filesystem::path(figure).filename().string() : ""));
  } else if (!a.report.empty() && !IsHtml(a.report)) {
    nlohmann::json rep = calibration::CalibrationReportJson(s, a.log, a.init);
    rep["quality"] = calibration::QualityJson(q);
    files.Add(a.report, rep.dump(2) + "\n");
  }
  if (WantsResiduals(a)) {
    const std::vector<calibration::ObservationResidual> residuals =
        calibration::ObservationResiduals(data, s);
    AddPageFiles(a, {&data, &s, &residuals, &q, true}, &files);
  }
  if (!import_json.empty()) {
    // The clock offset into the import the log was tracked from, written with the rig.
    const calibration::TimeOffsetResult& t = s.time_offset;
    const bool estimated = t.mode == calibration::TimeOffsetMode::kEstimate;
    files.Add(import_json, recording::ImportWithTimeOffset(
                               ReadFile(import_json), import_json, columns, t.seconds,
                               estimated ? t.std_s : NAN, calibration::ToString(t.mode), a.output)
                                   .dump(1) +
                               "\n");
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
  PrintCameras(s);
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
  if (s.time_offset.present) {
    const calibration::TimeOffsetResult& t = s.time_offset;
    if (t.mode == calibration::TimeOffsetMode::kEstimate) {
      std::printf(
          "  clock offset %.2f ms (sigma %.2f ms; started at %.1f ms), tool speed %.3f m/s\n",
          1e3 * t.seconds, 1e3 * t.std_s, 1e3 * t.initial_s, t.speed_m_s);
    } else {
      std::printf("  clock offset %.2f ms (%s); the data point to %.2f ms (sigma %.2f ms)\n",
                  1e3 * t.seconds, calibration::ToString(t.mode).c_str(), 1e3 * t.indicated_s,
                  1e3 * t.indicated_std_s);
    }
  }
  if (s.one_pixel.valid) {
    std::printf("  one pixel at the workspace centre: %.2f mm lateral, %.2f mm depth\n",
                s.one_pixel.lateral_mm, s.one_pixel.depth_mm);
  }
  PrintQuality(q);
}

struct CompareArgs {
  std::string truth, real, output, only;
  int seeds = 20, samples = 300;
  bool quiet = false;
};

void RunCompare(const CompareArgs& a) {
  if (!a.only.empty()) {
    // One section rewritten between its markers in the existing report (or added to it).
    Require(a.output != "-", Parameter{"output"},
            "with " + Param("only") + ": the report to rewrite (not standard output)");
    const io::RigFile truth = ReadRigArg(a.truth);
    std::string section;
    const char* begin = evidence::kTimeOffsetBegin;
    const char* end = evidence::kTimeOffsetEnd;
    if (a.only == "board") {
      evidence::BoardComparisonOptions bo;
      bo.seeds = a.seeds;
      section =
          evidence::BoardComparisonMarkdown(evidence::CompareBoardCalibrations(truth.rig, bo));
      begin = evidence::kBoardSectionBegin;
      end = evidence::kBoardSectionEnd;
    } else {
      evidence::TimeOffsetEvidenceOptions to;
      to.seeds = a.seeds;
      to.progress = !a.quiet;
      section =
          evidence::TimeOffsetEvidenceMarkdown(evidence::MeasureTimeOffsetEvidence(truth.rig, to));
    }
    PendingOutputs files;
    files.Add(a.output,
              evidence::ReplaceSection(ReadFile(a.output), begin, end, section, a.output));
    files.WriteAll();
    return;
  }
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
  Choices(compare->add_option("--only", c->only,
                              "rewrite only this section of the existing -o report, between "
                              "its marker lines: board (the calibration boards against OpenCV) "
                              "or clock-offset (the clock offset's simulated logs)"),
          {"board", "clock-offset"});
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
  cmd->add_option("--log", a->log,
                  "logged motions (vergence.motions/1 CSV); required but with --no-robot");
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
                  "section); for a name ending in .md, the quality report in Markdown with "
                  "the held-out figure beside it (NAME_held_out.png); for a name ending in "
                  ".html, the interactive page (as --html)");
  cmd->add_option("--html", a->html,
                  "the interactive page, one self-contained HTML file (beside a JSON or "
                  "Markdown --report): per camera the residual vectors over the image and "
                  "their histogram with the noise model, per pose the held-out error "
                  "(sortable), sigma beside the bootstrap spread, the observability, and the "
                  "cameras, tool positions and points in 3D; with more than 40000 "
                  "observations the arrows are decimated and the page links the residuals CSV "
                  "(--residuals, else NAME_residuals.csv beside the page)");
  cmd->add_option("--residuals", a->residuals,
                  "every observation's residual as CSV: pose,cam,point,u,v,du,dv,residual_px,"
                  "inlier,held_out_px (du, dv = projected - observed px; held_out_px = the "
                  "pose's held-out RMS error in that camera)");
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
  cmd->add_flag("--no-robot", a->no_robot,
                "with --board and --points, no --log: a board moved by hand in front of the "
                "cameras (idx = the image): each camera's intrinsics and its pose relative to the "
                "first camera (whose frame the rig is in), one board pose per image, as OpenCV's "
                "calibrateCamera and stereoCalibrate; --init gives the image sizes and nominal "
                "intrinsics; --refine defaults to intrinsics (none: the relative poses alone)");
  cmd->add_option("--cameras", a->cameras, "calibrate only these cameras (numbers or names)");
  cmd->add_option("--trajectory", a->trajectory,
                  "the robot's tool trajectory at its own rate (robot.csv as import-recording "
                  "writes it: t,x,y,z,qw,qx,qy,qz, the clock of the log's t), for --time-offset");
  cmd->add_option("--time-offset", a->time_offset,
                  "clock offset delta between the images and the robot (an image stamped t saw the "
                  "tool at the robot's t + delta): estimate (a parameter of the calibration, with "
                  "its sigma), none (default: the logged poses) or SECONDS; estimate and SECONDS "
                  "need --trajectory");
  cmd->add_option("--update-import", a->update_import,
                  "the import-recording folder the log was tracked from (track-markers "
                  "--recording DIR): the clock offset of --time-offset (estimate: with its sigma) "
                  "is written into DIR/import.json's cameras, with the rig");
  cmd->add_option("--max-time-offset", a->max_time_offset,
                  "bound on |delta| for --time-offset estimate, seconds (default 0.2)");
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
