// vergence plan-calibration: which robot poses to record for a calibration (docs/method.md,
// "Planning a calibration").
#include <cmath>
#include <cstdio>
#include <memory>
#include <numeric>
#include <optional>
#include <random>

#include "cli_common.h"
#include "commands.h"
#include "map_args.h"
#include "vergence/calibration/simulate.h"
#include "vergence/io/motions_csv.h"
#include "vergence/io/rig_json.h"
#include "vergence/planning/plan.h"
#include "vergence/planning/request.h"
#include "vergence/planning/task.h"
#include "vergence/report/calibration_report.h"
#include "vergence/report/plan_html.h"
#include "vergence/util/error.h"
#include "vergence/util/units.h"

namespace vergence::cli {
namespace {

struct PlanArgs {
  std::string estimate, box, candidates, target_std, target_rot, tool_offset, output, json, png;
  std::string html;  // the interactive page
  std::string criterion = "d-optimal";
  int poses = 12, candidates_count = 5000, min_cameras = 0, threads = 0;
  double noise_px = 0.3, glitch_rate = 0.0, image_margin = 0.0, max_tilt_deg = 30.0;
  double target_quantile = 0.9;
  bool orientations = false, poses_given = false, no_lattice = false, no_refine = false;
  uint64_t seed = 1;
  // The task: the loop's probability of stability over --region from the predicted covariance.
  std::string region;
  int region_samples = 5, p_samples = 200, task_directions = 240, task_screen = 32;
  double target_p_stable = 0;
  MapArgs map;  // --model, --period, --delay, --latency, --gain, --integral-gain
};

// The task (calibration/task.h): the loop's expected probability of stability over --region, the
// truth drawn around the nominal rig from a plan's predicted covariance.
std::optional<planning::StabilityTask> TaskOf(const PlanArgs& a, const geometry::Rig& nominal) {
  const bool task_criterion = a.criterion == "task-optimal";
  if (a.region.empty()) {
    Require(a.target_p_stable == 0, "--target-p-stable needs --region x=A:B,y=C:D,z=E:F");
    Require(!task_criterion,
            "--criterion task-optimal needs --region x=A:B,y=C:D,z=E:F (the set points whose "
            "probability of stability it maximises; with --model sampled --gain K)");
    return std::nullopt;
  }
  Require(nominal.cameras.size() == 2,
          "--region: the probability of stability needs a two-camera rig (" +
              std::to_string(nominal.cameras.size()) + " cameras in --estimate)");
  Require(a.target_p_stable >= 0 && a.target_p_stable < 1,
          "--target-p-stable: expected a probability in (0, 1), got " +
              std::to_string(a.target_p_stable));
  Require(a.region_samples >= 1 && a.region_samples <= 50, "--region-samples: must be in 1..50");
  Require(a.task_directions >= 2 && a.task_directions <= 100000,
          "--task-directions: must be in 2..100000");
  Require(a.task_screen >= 1, "--task-screen: must be >= 1");
  const calibration::Box box = calibration::ParseBox(a.region, Param("region"));
  planning::StabilityTask t =
      planning::StabilityTask::OfBox(nominal, box.min, box.max, a.region_samples);
  t.probability.samples = a.p_samples;
  t.probability.seed = a.seed;
  t.probability.threads = a.threads;
  ForParameter("p_samples", [&] { t.probability.Check(); });
  if (a.map.model == "sampled") t.sampled = SampledFrom(a.map);
  return t;
}

// "0.5mm", "0.0005m" or "0.0005" (metres).
double ParseLength(const std::string& text, const std::string& flag) {
  std::string t = text;
  double scale = 1.0;
  if (t.size() > 2 && t.compare(t.size() - 2, 2, "mm") == 0) {
    scale = 1e-3;
    t.resize(t.size() - 2);
  } else if (t.size() > 1 && t.back() == 'm') {
    t.pop_back();
  }
  const double v = ParseDouble(t, flag);
  Require(
      std::isfinite(v) && v > 0,
      flag + ": expected a positive length such as 0.5mm or 0.0005 (metres), got '" + text + "'");
  return v * scale;
}

void PrintSummary(const planning::CalibrationPlan& plan, const planning::PlanOptions& o,
                  const io::RigFile& rig, double p_stable, const PlanArgs& a) {
  const planning::PlanPrediction& p = plan.prediction;
  std::printf(
      "plan: %zu poses from %d candidates (%d usable: seen by %s), %s, %d exchange "
      "pass%s, %d swap%s, %.2f s\n",
      plan.poses.size(), plan.candidates, plan.usable,
      o.min_cameras > 0 ? (std::to_string(o.min_cameras) + " cameras").c_str() : "every camera",
      planning::ToString(o.criterion).c_str(), plan.exchange_passes,
      plan.exchange_passes == 1 ? "" : "es", plan.greedy_swaps, plan.greedy_swaps == 1 ? "" : "s",
      plan.seconds);
  if (plan.refined) {
    std::printf(
        "refined within the box: %d of %zu poses moved (%d sweeps, %d moves), criterion %.6g "
        "(unrefined %.6g); %d poses coincide with another within 1 mm\n",
        plan.moved_poses, plan.poses.size(), plan.refine_sweeps, plan.refine_moves,
        plan.criterion_value, plan.criterion_value_unrefined, plan.coincident_poses);
  }
  std::printf("path: %.3f m through the poses in order (nearest neighbour %.3f m, then 2-opt)\n",
              plan.path_length_m, plan.path_length_nearest_m);
  char lost[64] = "";
  if (o.lost_fraction > 0) {
    std::snprintf(lost, sizeof lost, ", %.3g %% of observations lost", 100 * o.lost_fraction);
  }
  std::printf("predicted sigma at %.3g px noise%s: log det %.4g, centre variance sum %.4g mm^2\n",
              o.noise_px, lost, p.log_det, p.centre_trace_mm2);
  const size_t cams = rig.rig.cameras.size();
  for (size_t i = 0; i < cams; ++i) {
    const int b = static_cast<int>(6 * i);
    std::printf(
        "  %-8s sees %2d poses  rotation (deg) %.4f %.4f %.4f  centre (mm) %.3f %.3f %.3f\n",
        rig.rig.cameras[i].name.c_str(), p.views[i], p.Sigma(b) * util::kRadToDeg,
        p.Sigma(b + 1) * util::kRadToDeg, p.Sigma(b + 2) * util::kRadToDeg, 1e3 * p.Sigma(b + 3),
        1e3 * p.Sigma(b + 4), 1e3 * p.Sigma(b + 5));
  }
  if (o.orientations) {
    const int b = static_cast<int>(6 * cams);
    std::printf("  tool point (mm) %.3f %.3f %.3f\n", 1e3 * p.Sigma(b), 1e3 * p.Sigma(b + 1),
                1e3 * p.Sigma(b + 2));
  }
  if (std::isfinite(p_stable)) {
    std::string target;
    if (a.target_p_stable > 0) {
      target = ", target " + std::to_string(a.target_p_stable) +
               (p_stable >= a.target_p_stable ? " met" : " NOT met");
    }
    std::printf("task: expected P(stable) %.4f over %s (%s model, gain %.3g, %d draws)%s\n",
                p_stable, a.region.c_str(), a.map.model.c_str(), a.map.gain, a.p_samples,
                target.c_str());
  }
  if (plan.target && o.target_rot_rad > 0) {
    std::printf("target: every rotation sigma <= %.4g deg: %s (largest %.4g deg, inflated %.4g)\n",
                util::kRadToDeg * o.target_rot_rad, plan.target_met ? "met" : "NOT met",
                util::kRadToDeg * p.max_rotation_std_rad,
                util::kRadToDeg * p.max_rotation_std_rad * plan.target_inflation);
  }
  if (plan.target && o.target_std_m > 0) {
    std::printf(
        "target: every centre coordinate sigma <= %.4g mm (x %.3f for the %.0f %% "
        "quantile of the noise estimate): %s with %zu poses (largest %.4g mm, inflated "
        "%.4g mm)\n",
        1e3 * o.target_std_m, plan.target_inflation, 100 * o.target_quantile,
        plan.target_met ? "met" : "NOT met", plan.poses.size(), 1e3 * p.max_centre_std_m,
        1e3 * p.max_centre_std_m * plan.target_inflation);
  }
}

// The planner's options from the flags (the candidates' and the task's are the request's).
planning::PlanOptions PlanOptionsOf(const PlanArgs& a, const io::RigFile& rig) {
  planning::PlanOptions o;
  o.poses = a.poses;
  o.noise_px = a.noise_px;
  o.lost_fraction = a.glitch_rate;
  o.criterion = planning::ParsePlanCriterion(a.criterion);
  o.image_margin_px = a.image_margin;
  o.min_cameras = a.min_cameras;
  o.threads = a.threads;
  o.target_quantile = a.target_quantile;
  if (!a.target_std.empty()) o.target_std_m = ParseLength(a.target_std, "--target-std");
  if (!a.target_rot.empty()) {
    std::string t = a.target_rot;
    if (t.size() > 3 && t.compare(t.size() - 3, 3, "deg") == 0) t.resize(t.size() - 3);
    const double deg = ParseDouble(t, "--target-rot");
    Require(std::isfinite(deg) && deg > 0,
            "--target-rot: expected a positive angle such as 0.05deg, got '" + a.target_rot + "'");
    o.target_rot_rad = deg * util::kDegToRad;
  }
  // With a target, --poses is the most poses tried (default 100).
  if ((o.target_std_m > 0 || o.target_rot_rad > 0) && !a.poses_given) o.poses = 100;
  if (!a.tool_offset.empty()) {
    const std::vector<double> t = ParseDoubleList(a.tool_offset, "--tool-offset", 3);
    o.tool_offset = Eigen::Vector3d(t[0], t[1], t[2]);
  } else if (rig.document.contains("tool_point") && rig.document["tool_point"].is_array() &&
             rig.document["tool_point"].size() == 3) {
    for (int k = 0; k < 3; ++k) o.tool_offset[k] = rig.document["tool_point"][k].get<double>();
  }
  return o;
}

// The candidates' box from the flags (--box and the sampling flags), checked.
planning::CandidateOptions BoxOf(const PlanArgs& a, const planning::PlanOptions& o) {
  const calibration::Box box = calibration::ParseBox(a.box);
  planning::CandidateOptions co;
  co.box_min = box.min;
  co.box_max = box.max;
  co.count = a.candidates_count;
  co.lattice = !a.no_lattice;
  co.orientations = a.orientations;
  co.max_tilt_deg = a.max_tilt_deg;
  co.tool_offset = o.tool_offset;
  co.seed = a.seed;
  ForParameter("box", [&] { co.Check(); });
  return co;
}

// The plan CSV's comment lines: what was planned, from which candidates, the path, and what
// refinement and coinciding poses mean.
std::vector<std::string> PlanComments(const PlanArgs& a, const planning::PlannedCalibration& pc) {
  const planning::CalibrationPlan& plan = pc.plan;
  const planning::PlanOptions& o = pc.options;
  std::string source;
  if (!a.candidates.empty()) {
    source = "candidates " + a.candidates;
  } else {
    source = (!a.no_lattice ? std::to_string(pc.candidates.size() - a.candidates_count) +
                                  " on the box's lattice and "
                            : std::string()) +
             std::to_string(a.candidates_count) + " candidates sampled in " + a.box +
             (a.orientations ? ", tool tilted up to " + std::to_string(a.max_tilt_deg) + " deg"
                             : std::string()) +
             ", seed " + std::to_string(a.seed);
  }
  char path[96];
  std::snprintf(path, sizeof path, "path length %.4f m", plan.path_length_m);
  std::vector<std::string> comments = {
      std::string(io::kMotionsFormat) +
          " plan by vergence plan-calibration: " + std::to_string(plan.poses.size()) + " poses, " +
          planning::ToString(o.criterion) + ", nominal rig " + a.estimate,
      source + "; " + path + "; x,y,z = " +
          (o.orientations ? "tool (flange) origin, qw..qz its orientation" : "tracked point") +
          " in the robot base (m)"};
  if (plan.refined) {
    comments.push_back("refined within the box: " + std::to_string(plan.moved_poses) + " of " +
                       std::to_string(plan.poses.size()) + " poses moved off their candidates (" +
                       std::to_string(plan.refine_sweeps) +
                       " sweeps); --no-refine keeps the candidates");
  }
  if (plan.coincident_poses > 0) {
    comments.push_back(std::to_string(plan.coincident_poses) +
                       " poses coincide with another within 1 mm and 1 deg (a robot revisiting "
                       "a pose repeats its own positioning error)");
  }
  return comments;
}

// The summary JSON: the plan's, with the task (null without --region).
std::string PlanJsonText(const PlanArgs& a, const planning::PlannedCalibration& pc, bool task) {
  nlohmann::json j = planning::PlanJson(pc.plan, pc.options);
  j["task"] = nullptr;
  if (task) {
    j["task"] = {{"region", a.region},
                 {"region_samples", a.region_samples},
                 {"model", a.map.model},
                 {"gain", a.map.gain},
                 {"draws", a.p_samples},
                 {"mean_p_stable", pc.mean_p_stable},
                 {"linearised_mean_p_stable",
                  pc.linear ? nlohmann::json(pc.plan.criterion_value) : nlohmann::json(nullptr)},
                 {"target_p_stable", a.target_p_stable > 0 ? nlohmann::json(a.target_p_stable)
                                                           : nlohmann::json(nullptr)}};
  }
  return j.dump(1) + "\n";
}

// The baseline the figure and the page compare the plan with: the mean σ of 20 random subsets
// of the candidates of its size, and its label.
struct Baseline {
  std::vector<double> sigma;
  std::string label;
};

Baseline BaselineOf(const PlanArgs& a, const io::RigFile& rig,
                    const planning::PlannedCalibration& pc) {
  const int n = static_cast<int>(pc.plan.poses.size());
  int used = 0;
  Baseline b;
  b.sigma =
      planning::RandomSubsetSigma(rig.rig, pc.candidates, n, pc.options,
                                  pc.plan.prediction.parameter_names.size(), a.seed + 1, 20, &used);
  b.label =
      "random " + std::to_string(n) + " of the candidates (mean of " + std::to_string(used) + ")";
  return b;
}

void Run(const PlanArgs& a) {
  Require(a.box.empty() != a.candidates.empty(),
          "give exactly one of --box (sample candidates) and --candidates FILE");
  CheckOutputPaths({a.output, a.json, a.png, a.html});
  const io::RigFile rig = ReadRigArg(a.estimate);
  planning::PlanRequest request;
  request.options = PlanOptionsOf(a, rig);
  const std::optional<planning::StabilityTask> task = TaskOf(a, rig.rig);
  if (task) {
    request.task = &*task;
    request.target_p_stable = a.target_p_stable;
    if (a.target_p_stable > 0 && !a.poses_given) request.options.poses = 100;
  }
  request.task_directions = a.task_directions;
  request.task_seed = a.seed;
  request.task_screen = a.task_screen;
  std::optional<io::MotionLog> log;
  if (!a.candidates.empty()) {
    io::MotionReadOptions ro;
    ro.require_pixels = false;
    log = io::ReadMotions(a.candidates, ro);
    Require(log->num_cameras == 0 || log->num_cameras == static_cast<int>(rig.rig.cameras.size()),
            a.candidates + ": the log has " + std::to_string(log->num_cameras) +
                " cameras' pixel columns, the rig " + a.estimate + " has " +
                std::to_string(rig.rig.cameras.size()) + " cameras");
    request.candidate_log = &*log;
  } else {
    request.box = BoxOf(a, request.options);
    request.refine = !a.no_refine;
  }
  const planning::PlannedCalibration pc = planning::PlanFromRequest(rig.rig, request);
  PendingOutputs files;
  files.Add(a.output, planning::PlanToCsv(pc.plan, pc.options.orientations, PlanComments(a, pc)));
  if (!a.json.empty()) files.Add(a.json, PlanJsonText(a, pc, task.has_value()));
  if (!a.png.empty() || !a.html.empty()) {
    const Baseline b = BaselineOf(a, rig, pc);
    if (!a.png.empty()) {
      files.Add(a.png, report::PlanFigurePng(rig.rig, pc.candidates, pc.plan, b.sigma, b.label));
    }
    if (!a.html.empty()) {
      report::PlanPageOptions page;
      page.title = "Calibration plan for " + a.estimate;
      page.summary = nlohmann::json::parse(PlanJsonText(a, pc, task.has_value()));
      page.baseline_sigma = b.sigma;
      page.baseline_label = b.label;
      files.Add(a.html, report::PlanHtml(rig.rig, pc.candidates, pc.plan, pc.options, page));
    }
  }
  PrintWarnings(pc.plan.warnings);
  if (a.output != "-" && a.json != "-") PrintSummary(pc.plan, pc.options, rig, pc.mean_p_stable, a);
  files.WriteAll();
  if (a.output != "-" && a.json != "-") std::printf("wrote %s\n", a.output.c_str());
}

}  // namespace

void RegisterPlanCalibration(CLI::App* app) {
  auto a = std::make_shared<PlanArgs>();
  CLI::App* cmd = app->add_subcommand(
      "plan-calibration",
      "Plan which robot poses to record for calibrate: from candidates sampled in --box (or\n"
      "the poses of --candidates), choose N (or the fewest that meet --target-std) that\n"
      "determine the rig best at the nominal rig --estimate (D-optimal: largest log det of the\n"
      "information; A-optimal: smallest sum of the camera centres' variances; MV-optimal: the\n"
      "smallest largest centre variance; task-optimal: the loop's largest expected probability\n"
      "of stability over --region), every pose\n"
      "visible in the cameras; with --box the chosen poses are then moved within the box while\n"
      "that improves the criterion (--no-refine: not), and ordered as a short path. Writes\n"
      "plan.csv (x,y,z[,qw,qx,qy,qz]), which simulate-log --plan and a robot script read, and\n"
      "prints the predicted sigma.");
  cmd->add_option("--estimate", a->estimate,
                  "nominal rig (vergence.rig/1 or another tool's rig file): intrinsics and rough "
                  "poses; its tool_point is the nominal tool offset")
      ->required();
  cmd->add_option("--box", a->box,
                  "x=A:B,y=C:D,z=E:F: the box (metres, robot base) the tracked point may move "
                  "through; candidates are sampled in it");
  cmd->add_option("--candidates", a->candidates,
                  "choose among these poses instead (vergence.motions/1, e.g. a recorded log: "
                  "with pixel columns a pose counts for the cameras that saw it; with "
                  "orientations the tool offset is planned for)");
  cmd->add_option("--candidates-count", a->candidates_count,
                  "candidates sampled uniformly in --box (default 5000), after the box's "
                  "3 x 3 x 3 lattice");
  cmd->add_flag("--no-lattice", a->no_lattice,
                "leave out the box's 3 x 3 x 3 lattice (corners, edge midpoints, face centres, "
                "centre; with --orientations each in up to 8 tilts) that comes before the uniform "
                "candidates: the extremes, where a pose tells the most, which uniform samples only "
                "approach");
  cmd->add_flag("--no-refine", a->no_refine,
                "with --box: keep the chosen candidates as they are; by default (except "
                "task-optimal) each planned pose is then moved continuously within the box (and "
                "the tilt range) while that improves the criterion, every constraint kept "
                "(compass search); poses may then coincide, which the plan's comments count");
  cmd->add_option("--seed", a->seed, "seed of the sampled candidates (default 1)");
  cmd->add_option("--poses", a->poses,
                  "N poses to plan (default 12; with --target-std the most tried, default 100)")
      ->each([a](const std::string&) { a->poses_given = true; });
  cmd->add_option("--target-std", a->target_std,
                  "plan the fewest poses whose predicted sigma of every camera centre coordinate "
                  "is at most this (0.5mm, or metres)");
  cmd->add_option("--target-rot", a->target_rot,
                  "plan the fewest poses whose predicted sigma of every camera rotation "
                  "component is at most this (0.05deg; degrees)");
  cmd->add_option("--target-quantile", a->target_quantile,
                  "with --target-std: inflate the predicted sigma to this quantile of "
                  "calibrate's noise estimate (default 0.9; 0: none)");
  cmd->add_option("--noise-px", a->noise_px, "pixel noise sigma per coordinate (default 0.3)");
  cmd->add_option("--glitch-rate", a->glitch_rate,
                  "expected fraction of observations lost to glitches and drops (default 0)");
  Choices(cmd->add_option("--criterion", a->criterion,
                          "d-optimal (log det of the information, default), a-optimal (sum "
                          "of the camera centres' variances), mv-optimal (the largest variance "
                          "of a camera-centre coordinate) or task-optimal (the loop's expected "
                          "probability of stability over --region at --gain, linearised; needs "
                          "--region, and --model sampled for a gain that matters)"),
          planning::PlanCriterionNames());
  cmd->add_option("--image-margin", a->image_margin,
                  "every pose's tracked point at least this many px inside the image of each "
                  "camera that must see it (default 0)");
  cmd->add_option("--min-cameras", a->min_cameras,
                  "cameras that must see every pose (default: all)");
  cmd->add_flag("--orientations", a->orientations,
                "plan tool orientations too (the tool offset is estimated): candidates tilted "
                "up to --max-tilt");
  cmd->add_option("--max-tilt", a->max_tilt_deg,
                  "largest tool tilt of sampled candidates, degrees (default 30)");
  cmd->add_option("--tool-offset", a->tool_offset,
                  "x,y,z nominal tracked point in the tool frame (metres; default: the rig's "
                  "tool_point, else 0)");
  cmd->add_option("--region", a->region,
                  "x=A:B,y=C:D,z=E:F: set points of the task; prints the loop's expected "
                  "probability of stability there, true rigs drawn from the plan's predicted "
                  "covariance (two-camera rigs; the map's drop4 reduction)");
  cmd->add_option("--region-samples", a->region_samples,
                  "grid samples per axis of --region (default 5)");
  cmd->add_option("--p-samples", a->p_samples, "covariance draws for P(stable) (default 200)");
  cmd->add_option("--task-directions", a->task_directions,
                  "task-optimal: fixed directions of the calibration error over which its "
                  "linearised P(stable) is averaged (random orthonormal frames and their "
                  "negatives, seeded by --seed; default 240)");
  cmd->add_option("--task-screen", a->task_screen,
                  "task-optimal: candidates evaluated exactly per exchange step, those that "
                  "lower the expected squared error of the closed-loop matrix most (default 32)");
  cmd->add_option(
      "--target-p-stable", a->target_p_stable,
      "plan the fewest poses whose expected P(stable) over --region is at least this "
      "(the task's target; the selection stays --criterion, which may be task-optimal)");
  AddSampledFlags(cmd, &a->map, true, true);
  cmd->add_option("--threads", a->threads, "threads (default 0: all cores)");
  cmd->add_option("-o,--output", a->output, "plan CSV ('-' for standard output)")->required();
  cmd->add_option("--json", a->json,
                  "summary JSON (vergence.calibration-plan/1: predicted sigma, path, poses)");
  cmd->add_option("--png", a->png,
                  "figure: the planned poses with the camera frusta (top and side views) above "
                  "the predicted sigma per parameter, planned against random subsets");
  cmd->add_option("--html", a->html,
                  "write an interactive page (one self-contained HTML file): the planned poses "
                  "in 3D in path order among the candidates, with the camera frusta (a pose's "
                  "position, orientation and the cameras that see it on hover), and the "
                  "predicted sigma per parameter beside the random subsets' of --png");
  cmd->callback([a] { Run(*a); });
}

}  // namespace vergence::cli
