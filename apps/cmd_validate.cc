// vergence validate: run the servo loop (fast mode) at sampled points of a stability
// map and compare what happens with the continuous and the sampled prediction.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli_common.h"
#include "commands.h"
#include "map_args.h"
#include "vergence/report/map_output.h"
#include "vergence/report/servo_figure.h"
#include "vergence/report/summary_json.h"
#include "vergence/report/validate_html.h"
#include "vergence/sim/validate.h"
#include "vergence/util/error.h"

namespace vergence::cli {
namespace {

struct Args {
  MapArgs map;
  sim::ValidateOptions v;
  std::string robot = "ideal";
  OutputFlags out;
  std::string html;  // the interactive page
  bool quiet = false;
};

void PrintConfusion(const char* title, const sim::Confusion& c) {
  std::printf("  %s: agreement %.2f %% (%lld of %lld points)\n", title, 100 * c.Agreement(),
              static_cast<long long>(c.Agreeing()), static_cast<long long>(c.Total()));
  std::printf("      %-20s %10s %12s %9s %10s\n", "", "converged", "oscillating", "diverged",
              "undecided");
  const char* names[] = {"predicted stable", "predicted unstable"};
  for (int p = 0; p < 2; ++p) {
    std::printf("      %-20s %10lld %12lld %9lld %10lld\n", names[p],
                static_cast<long long>(c.counts[p][0]), static_cast<long long>(c.counts[p][1]),
                static_cast<long long>(c.counts[p][2]), static_cast<long long>(c.counts[p][3]));
  }
}

void Run(Args a) {
  ResolvedMap r = ResolveRig(a.map);
  Require(a.out.png.empty() || !r.volume, "--png needs --plane (a volume has no single figure)");
  a.v.servo.robot.ideal = a.robot == "ideal";
  // The identified loop's robot (its period and latency reach the runs through the map's).
  if (!a.map.loop.empty()) {
    a.v.servo.robot = ReadLoopArg(a.map.loop, SampledFrom(a.map), a.v.servo.robot).timing.robot;
  }
  a.v.threads = a.map.threads;
  a.v.progress = !a.quiet;
  if (!a.html.empty()) {
    // The page draws each run's path: 200 frames a run, fewer for many runs (at most 80 000
    // frames in all, about 1.5 MB of the page; at least 20 a run).
    a.v.trajectory_samples = std::clamp(80000 / std::max(1, a.v.samples * a.v.offsets), 20, 200);
  }
  a.v.Check();
  CheckOutputPaths({a.out.csv, a.out.png, a.out.json, a.html});
  const stability::SampledOptions so = SampledFrom(a.map);
  stability::MapOptions mo;
  mo.threads = a.map.threads;
  const stability::StabilityMap map = stability::ComputeSampledMap(r.problem, mo, so);
  const sim::ValidationResult res = sim::Validate(r.problem, map, a.v);
  const bool sampled_view = a.map.model == "sampled";
  if (!a.out.Any() && a.html.empty()) {
    std::printf(
        "validate: %zu points x %d runs, %lld frames in %.2f s (T = %g s, latency %.4g s, "
        "gain %g)\n",
        res.points.size(), a.v.offsets, static_cast<long long>(res.steps), res.seconds, so.period,
        so.Latency(), so.gain);
    PrintConfusion("continuous prediction, away from its boundary", res.continuous_away);
    PrintConfusion("sampled prediction, away from its boundary", res.sampled_away);
    PrintConfusion("continuous prediction, all points", res.continuous_all);
    PrintConfusion("sampled prediction, all points", res.sampled_all);
    return;
  }
  PendingOutputs files;
  if (!a.out.csv.empty()) {
    std::string csv =
        "x,y,z,continuous_stable,sampled_stable,near_continuous_boundary,"
        "near_sampled_boundary,observed\n";
    char line[256];
    for (const sim::ValidationPoint& p : res.points) {
      std::snprintf(line, sizeof(line), "%.9g,%.9g,%.9g,%d,%d,%d,%d,%s\n", p.r.x(), p.r.y(),
                    p.r.z(), p.continuous_stable, p.sampled_stable, p.near_continuous,
                    p.near_sampled, sim::ToString(p.observed));
      csv += line;
    }
    files.Add(a.out.csv, csv);
  }
  if (!a.out.png.empty()) {
    files.Add(a.out.png, report::RenderValidationPng(map, r.figure, res, sampled_view));
  }
  const report::ValidationSettings settings{so, a.v.servo.robot.ideal ? "ideal" : "servo",
                                            r.inputs};
  nlohmann::json j = report::ValidationJson(res, a.v, settings);
  AddLoopJson(&j, a.map, /*simulated=*/true, a.v.servo.robot);
  if (!a.out.json.empty()) files.Add(a.out.json, j.dump(2) + "\n");
  if (!a.html.empty()) {
    report::ValidatePageOptions page;
    page.title = "Validation of the " + r.headline + " of " + a.map.estimate;
    page.cameras = report::MapPageCameras(r.problem.truth);
    page.summary = j;
    page.sampled_first = sampled_view;
    if (report::MapPageStride(map, page.max_display_points) > 1) {
      // A decimated map links the full map: FILE.map.csv beside the page.
      const std::string csv = std::filesystem::path(a.html).replace_extension(".map.csv").string();
      CheckOutputPaths({a.out.csv, a.out.png, a.out.json, a.html, csv});
      files.Add(csv, report::MapCsv(map));
      page.map_csv_href = report::RelativeHref(a.html, csv);
    }
    files.Add(a.html, report::ValidateHtml(map, res, a.v, page));
  }
  files.WriteAll();
}

}  // namespace

void RegisterValidate(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand(
      "validate",
      "Validate a stability map by simulation: at --samples random valid points of the map\n"
      "the servo loop (fast mode, sampled every --period s, --delay samples late, --gain)\n"
      "starts --offset m away in --offsets random directions and servos to the point. The\n"
      "outcome (converged / oscillating / diverged / undecided) is compared with the\n"
      "continuous prediction (eigenvalues of M) and the sampled one, in confusion matrices\n"
      "for all points and for those away (more than one grid cell) from each boundary.\n"
      "The map is a stereo rig's (--plane or --volume grid), as for stability-map rig.");
  auto a = std::make_shared<Args>();
  AddRigFlags(cmd, &a->map);
  AddSampledFlags(cmd, &a->map, /*with_model=*/true, /*with_gain=*/true);
  cmd->add_option("--samples", a->v.samples, "map points to run (default 200)");
  cmd->add_option("--offsets", a->v.offsets, "runs per point (default 2)");
  cmd->add_option("--offset", a->v.offset_m, "start distance from the point (m, default 0.002)");
  cmd->add_option("--duration", a->v.duration_s, "simulated time per run (s, default 30)");
  Choices(
      cmd->add_option("--robot", a->robot, "ideal (default: the sampled model's robot) or servo"),
      {"ideal", "servo"});
  cmd->get_option("--loop")->excludes("--robot");
  cmd->add_option("--seed", a->v.seed, "seed of the points and offsets (default 1)");
  AddOutputFlags(cmd, &a->out);
  cmd->add_option("--html", a->html,
                  "write an interactive page (one self-contained HTML file): the map's "
                  "prediction (continuous or sampled) with the points over it, marked by what "
                  "their runs did and whether that agrees; the confusion matrices; hovering a "
                  "point shows each run's start, outcome, final error and settling time, "
                  "clicking it draws the runs' paths (maps over 62 500 points are drawn "
                  "decimated, with the full map written beside the page as FILE.map.csv)");
  AddQuietFlag(cmd, &a->quiet);
  cmd->get_option("--csv")->description(
      "write the sampled points (x,y,z, predictions, near-boundary flags, observed)");
  cmd->get_option("--png")->description("write the map with the validation points (--plane)");
  cmd->get_option("--model")->description(
      "the prediction the figure shows: continuous (default) or sampled; both are always "
      "compared");
  cmd->callback([a] { Run(*a); });
}

}  // namespace vergence::cli
