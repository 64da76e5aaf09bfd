#include "map_args.h"

#include <algorithm>
#include <cstdio>
#include <limits>

#include "cli_common.h"
#include "vergence/control/reduction.h"
#include "vergence/geometry/perturb.h"
#include "vergence/io/rig_json.h"
#include "vergence/util/error.h"

namespace vergence::cli {

const char* const kPlanarHelp =
    "The paper's planar problem: cameras at x = -L/2 and +L/2, optical axes along +z,\n"
    "theta > 0 turns an axis toward +x (inward rotation alpha is theta = alpha,-alpha).";
const char* const kRigHelp =
    "A stereo rig in vergence.rig/1 JSON: the controller uses --estimate; the cameras\n"
    "that measure are --true, or the estimate changed by --perturb CAM.PARAM=VALUE,...\n"
    "(PARAM yaw|pitch|roll degrees about the camera's own y|x|z, x|y|z metres along its\n"
    "own axes, f focal factor; or inward=DEG for both cameras toward each other).";

CLI::App* AddGeometrySubcommand(CLI::App* cmd, bool planar, MapArgs* a) {
  CLI::App* sub = cmd->add_subcommand(planar ? "planar" : "rig", planar ? kPlanarHelp : kRigHelp);
  if (planar) {
    AddPlanarFlags(sub, a);
  } else {
    AddRigFlags(sub, a);
    AddImageMarginFlag(sub, a);
  }
  return sub;
}

void AddImageMarginFlag(CLI::App* app, MapArgs* a) {
  app->add_option("--image-margin", a->image_margin,
                  "visible: the point's pixel at least PX inside both true images (default 0; "
                  "cameras without image_size: in front of the camera only)");
}

stability::MapOptions MapOptionsFrom(const MapArgs& a, const stability::MapProblem& problem) {
  if (!problem.planar) {
    ForParameter("image_margin",
                 [&] { stability::CheckImageMargin(problem.truth, a.image_margin); });
  }
  stability::MapOptions o;
  o.threads = a.threads;
  o.image_margin_px = a.image_margin;
  return o;
}

void AddPlanarFlags(CLI::App* app, MapArgs* a) {
  app->add_option("--baseline", a->baseline, "true baseline L (m)")->required();
  app->add_option("--theta", a->theta, "true rotations T1,T2 (degrees)")->required();
  app->add_option("--est-baseline", a->est_baseline, "estimated baseline (default: --baseline)");
  app->add_option("--est-theta", a->est_theta, "estimated rotations T1,T2 (degrees, default 0,0)");
  app->add_option("--x", a->x, "x samples MIN:MAX:N (m)");
  app->add_option("--z", a->z, "z samples MIN:MAX:N (m)");
  app->add_option("--threads", a->threads, "worker threads (0 = all cores)");
}

void AddRigFlags(CLI::App* app, MapArgs* a) {
  app->add_option("--estimate", a->estimate,
                  "calibration the controller uses (a rig file: vergence.rig/1 or another tool's, "
                  "docs/formats.md)")
      ->required();
  app->add_option("--true", a->truth, "true rig (a rig file, any format vergence reads)");
  app->add_option("--perturb", a->perturb, PerturbHelp());
  app->add_option("--cameras", a->cameras,
                  "pick two cameras A,B (names or numbers) of a larger rig");
  Choices(app->add_option("--projection", a->projection,
                          "reduction: drop1|drop2|drop3|drop4|position|full (default drop4)"),
          control::ReductionNames());
  AddGridFlags(app, a);
}

void AddGridFlags(CLI::App* app, MapArgs* a) {
  Choices(app->add_option("--plane", a->plane, "map a plane: xz, xy or yz"), {"xz", "xy", "yz"});
  app->add_option("--at", a->at, "the plane's fixed coordinate (m)");
  app->add_flag("--volume", a->volume, "map a 3-D volume (--x, --y, --z)");
  app->add_option("--x", a->x, "x samples MIN:MAX:N (m)");
  app->add_option("--y", a->y, "y samples MIN:MAX:N (m)");
  app->add_option("--z", a->z, "z samples MIN:MAX:N (m)");
  app->add_option("--threads", a->threads, "worker threads (0 = all cores)");
}

void AddCovarianceFlags(CLI::App* app, MapArgs* a) {
  app->add_option("--covariance", a->covariance,
                  "draw true rigs around the estimate from this calibration's covariance "
                  "(rig JSON written by vergence calibrate) and write p_stable");
  app->add_option("--samples", a->samples, "Monte Carlo draws with --covariance (default 200)");
  app->add_option("--seed", a->seed, "seed of the draws (default 1)");
}

void AddSampledFlags(CLI::App* app, MapArgs* a, bool with_model, bool with_gain) {
  if (with_model) {
    Choices(app->add_option("--model", a->model,
                            "continuous (default) or sampled: also classify the loop sampled "
                            "every --period s with --delay samples of delay"),
            ModelNames());
  }
  CLI::Option* period =
      app->add_option("--period", a->period, "sampling period T (s, default 0.063)");
  CLI::Option* delay = app->add_option("--delay", a->delay, "delay d in whole samples (default 1)");
  CLI::Option* latency =
      app->add_option("--latency", a->latency,
                      "instead of --delay: the total latency in seconds, d whole samples and a "
                      "fraction f (the command acts from (n + d + f) T; docs/method.md)");
  app->add_option("--loop", a->loop,
                  "the loop identified from a recorded run (vergence.loop/1 of identify-loop): "
                  "its period and delay instead of --period, --delay, --latency")
      ->excludes(period)
      ->excludes(delay)
      ->excludes(latency);
  if (with_gain) app->add_option("--gain", a->gain, "proportional gain k (1/s, default 1)");
  app->add_option("--integral-gain", a->integral_gain, "integral gain k2 (default 0: P control)");
}

void AddCertifyFlags(CLI::App* app, MapArgs* a) {
  app->add_flag("--certify", a->certify,
                "also prove each grid cell (the box around a sample, half a step each way) "
                "proved_stable, proved_unstable, invalid or undecided by outward-rounded "
                "interval bounds on the Routh-Hurwitz conditions (--model sampled: the "
                "Schur-Cohn conditions of the sampled loop); drop1..drop4 on rigs "
                "(docs/method.md, Certified stability)");
  app->add_option(
      "--certify-min-cell", a->certify_min_cell,
      "with --certify: halve undecided cells while their widest side is longer "
      "than this (m; default 1/32 of the finest grid step in a plane, 1/8 in a volume; 0: "
      "no subdivision)");
}

stability::CertifyOptions CertifyOptionsFrom(const MapArgs& a,
                                             const stability::MapProblem& problem) {
  Require(a.certify || std::isnan(a.certify_min_cell), "--certify-min-cell needs --certify");
  Require(a.covariance.empty(), "--certify proves a map for one true rig: leave out --covariance");
  std::string why;
  const bool can = stability::CanCertify(problem, &why);  // before the message is built
  Require(can, why);
  stability::CertifyOptions o;
  o.threads = a.threads;
  if (std::isnan(a.certify_min_cell)) {
    double step = std::numeric_limits<double>::infinity();
    int axes = 0;
    for (const GridAxis* axis : {&problem.x, &problem.y, &problem.z}) {
      if (axis->n > 1) step = std::min(step, axis->Step());
      axes += axis->n > 1;
    }
    // The finest step over 8 in a volume, over 32 in a plane (3 and 5 halvings of that side).
    o.min_cell = std::isfinite(step) ? step / (axes == 3 ? 8 : 32) : 0.0;
  } else {
    Require(std::isfinite(a.certify_min_cell) && a.certify_min_cell >= 0,
            "--certify-min-cell: expected a length >= 0 (m)");
    o.min_cell = a.certify_min_cell;
  }
  if (a.model == "sampled") {
    o.sampled = true;
    o.sampled_options = SampledFrom(a);
    Require(o.sampled_options.integral_gain == 0,
            "--certify with --model sampled: P control only (no --integral-gain)");
    Require(o.sampled_options.delay_fraction == 0,
            "--certify with --model sampled: a whole-sample delay (--delay, or a --latency "
            "that is a whole number of periods)");
    Require(o.sampled_options.robot.Ideal(),
            "--certify with --model sampled: an ideal robot (a --loop without a robot response)");
  }
  ForParameter("certify", [&] { o.Check(); });
  return o;
}

stability::SampledOptions SampledFrom(const MapArgs& a) {
  stability::SampledOptions o;
  o.period = a.period;
  o.delay = a.delay < 0 ? 1 : a.delay;
  o.gain = a.gain;
  o.integral_gain = a.integral_gain;
  if (!a.loop.empty()) {
    o = ReadLoopArg(a.loop, o).timing.sampled;
  } else if (!std::isnan(a.latency)) {
    Require(a.delay < 0, "give --delay (whole samples) or --latency (seconds), not both");
    Require(std::isfinite(a.period) && a.period > 0, "--period: must be > 0 seconds");
    o = ForParameter("latency", [&] { return stability::WithLatency(o, a.latency); });
  }
  o.Check();
  return o;
}

LoopArg ReadLoopArg(const std::string& loop, const stability::SampledOptions& sampled,
                    const sim::RobotOptions& robot) {
  LoopArg out;
  out.loop = identify::ReadLoopJson(loop);
  out.timing = identify::TimingOfLoop(out.loop, sampled, robot);
  return out;
}

void AddLoopJson(nlohmann::json* doc, const MapArgs& a, bool simulated,
                 const sim::RobotOptions& robot) {
  if (a.loop.empty()) return;
  const LoopArg l = ReadLoopArg(a.loop, SampledFrom(a), robot);
  (*doc)["loop"] = identify::LoopUsedJson(a.loop, l.loop, l.timing, simulated);
}

geometry::Rig LoadStereo(const std::string& path, const std::string& cameras) {
  const io::RigFile f = ReadRigArg(path);
  return geometry::SelectStereoPair(f.rig, cameras, path);
}

namespace {

void CheckModel(const MapArgs& a) {
  if (a.model == "sampled") SampledFrom(a);
}

GridAxis AxisOrPoint(const std::string& text, const char* flag, bool required,
                     const std::string& why) {
  if (!required && text.empty()) return GridAxis{0, 0, 1};
  return RequireAxis(text, flag, why);
}

}  // namespace

ResolvedMap ResolvePlanar(const MapArgs& a, bool grid_required) {
  CheckModel(a);
  Require(std::isfinite(a.baseline) && a.baseline > 0, "--baseline: must be > 0 (metres)");
  const double est_l = a.est_baseline == 0 ? a.baseline : a.est_baseline;
  Require(std::isfinite(est_l) && est_l > 0, "--est-baseline: must be > 0 (metres)");
  const std::vector<double> th = ParseDoubleList(a.theta, "--theta", 2);
  const std::vector<double> eth = ParseDoubleList(a.est_theta, "--est-theta", 2);
  for (double t : th) Require(std::abs(t) < 90, "--theta: angles must be within (-90, 90) degrees");
  for (double t : eth) {
    Require(std::abs(t) < 90, "--est-theta: angles must be within (-90, 90) degrees");
  }
  ResolvedMap r;
  stability::MapProblem& p = r.problem;
  p.planar = true;
  p.x = AxisOrPoint(a.x, "--x", grid_required, "(the x samples of the map)");
  p.z = AxisOrPoint(a.z, "--z", grid_required, "(the z samples of the map)");
  p.planar_problem.truth = {a.baseline, th[0] * kDegToRad, th[1] * kDegToRad};
  p.planar_problem.estimate = {est_l, eth[0] * kDegToRad, eth[1] * kDegToRad};
  char title[200];
  std::snprintf(title, sizeof(title), "Planar: L=%g, theta=(%g, %g) deg, est. L=%g theta=(%g, %g)",
                a.baseline, th[0], th[1], est_l, eth[0], eth[1]);
  r.figure.title = title;
  r.headline = std::string("planar map, ") + title;
  for (int i = 0; i < 2; ++i) {
    const double t = th[i] * kDegToRad;
    r.figure.cameras.push_back({i == 0 ? "1" : "2",
                                {(i == 0 ? -0.5 : 0.5) * a.baseline, 0.0},
                                {std::sin(t), std::cos(t)}});
  }
  // The analytic bound holds for a symmetric rotation of the true cameras with an
  // unrotated estimate (any estimated baseline: it only scales M).
  const bool symmetric = th[0] == -th[1] && th[0] != 0 && eth[0] == 0 && eth[1] == 0;
  if (symmetric) {
    r.figure.bound = stability::AnalyticBoundary(a.baseline, th[0] * kDegToRad, p.x.min, p.x.max,
                                                 p.z.min, p.z.max);
    r.figure.bound_label = th[0] > 0 ? "analytic circle (eq. 21)" : "analytic lines";
  }
  r.inputs = {{"problem", "planar"},
              {"model", a.model},
              {"truth", {{"baseline", a.baseline}, {"theta_deg", th}}},
              {"estimate", {{"baseline", est_l}, {"theta_deg", eth}}},
              {"analytic_bound", symmetric ? (th[0] > 0 ? "circle" : "lines") : "none"}};
  return r;
}

ResolvedMap ResolveRig(const MapArgs& a, bool grid_required) {
  CheckModel(a);
  if (a.covariance.empty()) {
    Require(a.truth.empty() != a.perturb.empty(),
            "give exactly one of --true TRUE.json or --perturb SPEC");
  } else {
    Require(a.truth.empty() && a.perturb.empty(),
            "--covariance draws the true rigs around the estimate: leave out --true and --perturb");
  }
  ResolvedMap r;
  stability::MapProblem& p = r.problem;
  p.planar = false;
  p.projection = ForParameter("projection", [&] { return control::ParseReduction(a.projection); });
  const geometry::Rig estimate = ReadRigArg(a.estimate).rig;
  p.estimate = geometry::SelectStereoPair(estimate, a.cameras, a.estimate);
  if (!a.covariance.empty()) {
    p.truth = p.estimate;
  } else if (!a.truth.empty()) {
    p.truth = geometry::SelectTruthAndEstimate(ReadRigArg(a.truth).rig, a.truth, estimate,
                                               a.estimate, a.cameras)
                  .truth;
  } else {
    p.truth =
        ForParameter("perturb", [&] { return geometry::ApplyPerturbation(p.estimate, a.perturb); });
    geometry::ValidateRig(p.truth, "--perturb result");
  }
  r.volume = a.volume;
  if (grid_required) ResolveRigGrid(a, &r);
  r.headline = "stereo rig map (" + a.projection + ")";
  r.inputs = {{"problem", "rig"},
              {"model", a.model},
              {"projection", a.projection},
              {"estimate_file", a.estimate},
              {"estimate", io::RigToJson(p.estimate)},
              {"truth", io::RigToJson(p.truth)}};
  if (!a.truth.empty()) r.inputs["truth_file"] = a.truth;
  if (!a.perturb.empty()) r.inputs["perturb"] = a.perturb;
  if (grid_required) r.inputs["slice"] = SliceJson(a);
  return r;
}

nlohmann::json SliceJson(const MapArgs& a) {
  return a.volume ? nlohmann::json("volume") : nlohmann::json({{"plane", a.plane}, {"at", a.at}});
}

void ResolveRigGrid(const MapArgs& a, ResolvedMap* resolved) {
  ResolvedMap& r = *resolved;
  stability::MapProblem& p = r.problem;
  r.volume = a.volume;
  {
    Require(a.volume != !a.plane.empty(),
            "give exactly one of --plane xz|xy|yz (with --at V) or --volume");
    if (a.volume) {
      Require(std::isnan(a.at), "--at applies to --plane, not --volume");
      p.x = RequireAxis(a.x, "--x", "with --volume");
      p.y = RequireAxis(a.y, "--y", "with --volume");
      p.z = RequireAxis(a.z, "--z", "with --volume");
    } else {
      Require(std::isfinite(a.at),
              "--at V is required with --plane (the fixed coordinate, metres)");
      const GridAxis fixed{a.at, a.at, 1};
      auto need = [&](const std::string& t, const char* f) {
        return RequireAxis(t, f, std::string("with --plane ") + a.plane);
      };
      auto forbid = [&](const std::string& t, const char* f) {
        Require(t.empty(), std::string(f) + " does not apply to --plane " + a.plane +
                               " (its coordinate is fixed by --at)");
        return fixed;
      };
      p.x = a.plane == "yz" ? forbid(a.x, "--x") : need(a.x, "--x");
      p.y = a.plane == "xz" ? forbid(a.y, "--y") : need(a.y, "--y");
      p.z = a.plane == "xy" ? forbid(a.z, "--z") : need(a.z, "--z");
      const int h = a.plane == "yz" ? 1 : 0, v = a.plane == "xy" ? 1 : 2;
      const char* names = "xyz";
      r.figure.h_label = std::string(1, names[h]) + " [m]";
      r.figure.v_label = std::string(1, names[v]) + " [m]";
      char title[200];
      std::snprintf(title, sizeof(title), "Rig map (%s), plane %s at %c=%g m", a.projection.c_str(),
                    a.plane.c_str(), names[3 - h - v], a.at);
      r.figure.title = title;
      r.figure.cameras = report::FigureCameras(p.truth, h, v);
    }
  }
}

}  // namespace vergence::cli
