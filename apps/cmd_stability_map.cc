// vergence stability-map planar|rig: maps of M(r, q, q̂) over a grid.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include "cli_common.h"
#include "commands.h"
#include "vergence/geometry/perturb.h"
#include "vergence/io/rig_json.h"
#include "vergence/report/map_output.h"
#include "vergence/stability/map.h"
#include "vergence/stability/planar.h"
#include "vergence/util/error.h"

namespace vergence::cli {
namespace {

struct PlanarArgs {
  double baseline = 0;
  std::string theta, est_theta = "0,0";
  double est_baseline = 0;  // 0: same as --baseline
  std::string x, z;
  int threads = 0;
  OutputFlags out;
};

struct RigArgs {
  std::string estimate, truth, perturb, cameras;
  std::string projection = "drop4";
  std::string plane;
  double at = NAN;
  bool volume = false;
  std::string x, y, z;
  int threads = 0;
  OutputFlags out;
};

void PrintSummary(const stability::StabilityMap& map, const std::string& what) {
  const int64_t n = map.Points(), valid = map.ValidPoints(), stable = map.StablePoints();
  std::printf("%s\n", what.c_str());
  std::printf("  points        %s (valid %s)\n", Thousands(n).c_str(), Thousands(valid).c_str());
  std::printf("  stable        %s (%.2f%% of all points, %.2f%% of valid)\n",
              Thousands(stable).c_str(), n ? 100.0 * stable / n : 0.0,
              valid ? 100.0 * stable / valid : 0.0);
  std::printf("  computed in   %.4f s (%s, %d thread%s)\n", map.compute_seconds,
              Rate(map.PointsPerSecond()).c_str(), map.threads_used,
              map.threads_used == 1 ? "" : "s");
}

// Writes the outputs a map command asked for (or prints a summary).
void EmitMap(const stability::StabilityMap& map, nlohmann::json inputs,
             const report::MapFigureOptions& figure, const OutputFlags& out,
             const std::string& headline) {
  if (!out.Any()) {
    PrintSummary(map, headline);
    return;
  }
  PendingOutputs files;
  if (!out.csv.empty()) files.Add(out.csv, report::MapCsv(map));
  if (!out.png.empty()) files.Add(out.png, report::RenderMapPng(map, figure));
  if (!out.json.empty()) {
    nlohmann::json j = report::MapSummary(map);
    j["format"] = "vergence.stability-map/1";
    j["inputs"] = std::move(inputs);
    files.Add(out.json, j.dump(2) + "\n");
  }
  files.WriteAll();
}

void RunPlanar(const PlanarArgs& a) {
  Require(std::isfinite(a.baseline) && a.baseline > 0, "--baseline: must be > 0 (metres)");
  const double est_l = a.est_baseline == 0 ? a.baseline : a.est_baseline;
  Require(std::isfinite(est_l) && est_l > 0, "--est-baseline: must be > 0 (metres)");
  const std::vector<double> th = ParseDoubleList(a.theta, "--theta", 2);
  const std::vector<double> eth = ParseDoubleList(a.est_theta, "--est-theta", 2);
  for (double t : th) Require(std::abs(t) < 90, "--theta: angles must be within (-90, 90) degrees");
  for (double t : eth)
    Require(std::abs(t) < 90, "--est-theta: angles must be within (-90, 90) degrees");
  const GridAxis x = RequireAxis(a.x, "--x", "(the x samples of the map)");
  const GridAxis z = RequireAxis(a.z, "--z", "(the z samples of the map)");
  CheckOutputPaths({a.out.csv, a.out.png, a.out.json});
  stability::PlanarProblem p;
  p.truth = {a.baseline, th[0] * kDegToRad, th[1] * kDegToRad};
  p.estimate = {est_l, eth[0] * kDegToRad, eth[1] * kDegToRad};
  stability::MapOptions mo;
  mo.threads = a.threads;
  mo.eigenvalues = !a.out.csv.empty() || !a.out.png.empty();
  const stability::StabilityMap map = stability::PlanarMap(p, x, z, mo);

  report::MapFigureOptions fig;
  char title[200];
  std::snprintf(title, sizeof(title), "Planar stability map: L=%g, theta=(%g, %g) deg, est. L=%g",
                a.baseline, th[0], th[1], est_l);
  fig.title = title;
  for (int i = 0; i < 2; ++i) {
    const double t = th[i] * kDegToRad;
    fig.cameras.push_back({i == 0 ? "1" : "2",
                           {(i == 0 ? -0.5 : 0.5) * a.baseline, 0.0},
                           {std::sin(t), std::cos(t)}});
  }
  // The analytic bound holds for a symmetric rotation of the true cameras with an
  // unrotated estimate (any estimated baseline: it only scales M).
  const bool symmetric = th[0] == -th[1] && th[0] != 0 && eth[0] == 0 && eth[1] == 0;
  if (symmetric) {
    fig.bound =
        stability::AnalyticBoundary(a.baseline, th[0] * kDegToRad, x.min, x.max, z.min, z.max);
    fig.bound_label = th[0] > 0 ? "analytic circle (eq. 21)" : "analytic lines";
  }
  nlohmann::json inputs = {
      {"problem", "planar"},
      {"model", "continuous"},
      {"truth", {{"baseline", a.baseline}, {"theta_deg", th}}},
      {"estimate", {{"baseline", est_l}, {"theta_deg", eth}}},
      {"analytic_bound", symmetric ? (th[0] > 0 ? "circle" : "lines") : "none"}};
  EmitMap(map, inputs, fig, a.out, std::string("planar stability map, ") + title);
}

geometry::Rig LoadStereo(const std::string& path, const std::string& cameras) {
  const io::RigFile f = io::ReadRig(path);
  return geometry::SelectStereoPair(f.rig, cameras, path);
}

void RunRig(const RigArgs& a) {
  Require(!a.estimate.empty(), "--estimate EST.json is required");
  Require(a.truth.empty() != a.perturb.empty(),
          "give exactly one of --true TRUE.json or --perturb SPEC");
  const control::Projection proj = control::ParseProjection(a.projection);
  Require(a.volume != !a.plane.empty(),
          "give exactly one of --plane xz|xy|yz (with --at V) or --volume");
  const geometry::Rig est = LoadStereo(a.estimate, a.cameras);
  geometry::Rig truth;
  if (!a.truth.empty()) {
    truth = LoadStereo(a.truth, a.cameras);
  } else {
    truth = geometry::ApplyPerturbation(est, a.perturb);
    geometry::ValidateRig(truth, "--perturb result");
  }
  GridAxis x, y, z;
  if (a.volume) {
    Require(std::isnan(a.at), "--at applies to --plane, not --volume");
    x = RequireAxis(a.x, "--x", "with --volume");
    y = RequireAxis(a.y, "--y", "with --volume");
    z = RequireAxis(a.z, "--z", "with --volume");
  } else {
    Require(a.plane == "xz" || a.plane == "xy" || a.plane == "yz",
            "--plane: expected xz, xy or yz, got '" + a.plane + "'");
    Require(std::isfinite(a.at), "--at V is required with --plane (the fixed coordinate, metres)");
    const GridAxis fixed{a.at, a.at, 1};
    auto need = [&](const std::string& t, const char* f) {
      return RequireAxis(t, f, std::string("with --plane ") + a.plane);
    };
    auto forbid = [&](const std::string& t, const char* f) {
      Require(t.empty(), std::string(f) + " does not apply to --plane " + a.plane +
                             " (its coordinate is fixed by --at)");
      return fixed;
    };
    x = a.plane == "yz" ? forbid(a.x, "--x") : need(a.x, "--x");
    y = a.plane == "xz" ? forbid(a.y, "--y") : need(a.y, "--y");
    z = a.plane == "xy" ? forbid(a.z, "--z") : need(a.z, "--z");
  }
  CheckOutputPaths({a.out.csv, a.out.png, a.out.json});
  stability::MapOptions mo;
  mo.threads = a.threads;
  mo.eigenvalues = !a.out.csv.empty() || !a.out.png.empty();
  Require(a.out.png.empty() || !a.volume, "--png needs --plane (a volume has no single figure)");
  const stability::StabilityMap map = stability::RigMap(truth, est, proj, x, y, z, mo);

  report::MapFigureOptions fig;
  if (!a.volume) {
    const int h = a.plane == "yz" ? 1 : 0, v = a.plane == "xy" ? 1 : 2;
    const char* names = "xyz";
    fig.h_label = std::string(1, names[h]) + " [m]";
    fig.v_label = std::string(1, names[v]) + " [m]";
    char title[200];
    std::snprintf(title, sizeof(title), "Stability map (%s), plane %s at %c=%g m",
                  a.projection.c_str(), a.plane.c_str(), names[3 - h - v], a.at);
    fig.title = title;
    for (const geometry::Camera& cam : truth.cameras) {
      const Eigen::Vector3d ax = cam.OpticalAxis();
      const double n = std::hypot(ax(h), ax(v));
      fig.cameras.push_back(
          {cam.name, {cam.c(h), cam.c(v)}, {n > 0 ? ax(h) / n : 0.0, n > 0 ? ax(v) / n : 0.0}});
    }
  }
  nlohmann::json inputs = {{"problem", "rig"},
                           {"model", "continuous"},
                           {"projection", a.projection},
                           {"estimate_file", a.estimate},
                           {"estimate", io::RigToJson(est)},
                           {"truth", io::RigToJson(truth)}};
  if (!a.truth.empty()) inputs["truth_file"] = a.truth;
  if (!a.perturb.empty()) inputs["perturb"] = a.perturb;
  inputs["slice"] =
      a.volume ? nlohmann::json("volume") : nlohmann::json({{"plane", a.plane}, {"at", a.at}});
  EmitMap(map, inputs, fig, a.out, "stereo rig stability map (" + a.projection + ")");
}

}  // namespace

void RegisterStabilityMap(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand(
      "stability-map",
      "Map where the servo loop is stable: every eigenvalue of M(r, q, q_hat) = "
      "J(r;q) J(r_hat;q_hat)^-1 has a positive real part.");
  cmd->require_subcommand(1);

  auto pa = std::make_shared<PlanarArgs>();
  CLI::App* planar = cmd->add_subcommand(
      "planar",
      "The paper's planar problem: cameras at x = -L/2 and +L/2, optical axes along +z,\n"
      "theta > 0 turns an axis toward +x (inward rotation alpha is theta = alpha,-alpha).");
  planar->add_option("--baseline", pa->baseline, "true baseline L (m)")->required();
  planar->add_option("--theta", pa->theta, "true rotations T1,T2 (degrees)")->required();
  planar->add_option("--est-baseline", pa->est_baseline,
                     "estimated baseline (default: --baseline)");
  planar->add_option("--est-theta", pa->est_theta,
                     "estimated rotations T1,T2 (degrees, default 0,0)");
  planar->add_option("--x", pa->x, "x samples MIN:MAX:N (m)")->required();
  planar->add_option("--z", pa->z, "z samples MIN:MAX:N (m)")->required();
  planar->add_option("--threads", pa->threads, "worker threads (0 = all cores)");
  AddOutputFlags(planar, &pa->out);
  planar->callback([pa] { RunPlanar(*pa); });

  auto ra = std::make_shared<RigArgs>();
  CLI::App* rig = cmd->add_subcommand(
      "rig",
      "A stereo rig in vergence.rig/1 JSON: the controller uses --estimate; the cameras\n"
      "that measure are --true, or the estimate changed by --perturb CAM.PARAM=VALUE,...\n"
      "(PARAM yaw|pitch|roll degrees about the camera's own y|x|z, x|y|z metres along its\n"
      "own axes, f focal factor; or inward=DEG for both cameras toward each other).");
  rig->add_option("--estimate", ra->estimate, "calibration the controller uses (rig JSON)")
      ->required();
  rig->add_option("--true", ra->truth, "true rig (rig JSON)");
  rig->add_option("--perturb", ra->perturb, "true rig = estimate perturbed by SPEC");
  rig->add_option("--cameras", ra->cameras,
                  "pick two cameras A,B (names or numbers) of a larger rig");
  rig->add_option("--projection", ra->projection,
                  "reduction: drop1|drop2|drop3|drop4|position|full (default drop4)");
  rig->add_option("--plane", ra->plane, "map a plane: xz, xy or yz");
  rig->add_option("--at", ra->at, "the plane's fixed coordinate (m)");
  rig->add_flag("--volume", ra->volume, "map a 3-D volume (--x, --y, --z)");
  rig->add_option("--x", ra->x, "x samples MIN:MAX:N (m)");
  rig->add_option("--y", ra->y, "y samples MIN:MAX:N (m)");
  rig->add_option("--z", ra->z, "z samples MIN:MAX:N (m)");
  rig->add_option("--threads", ra->threads, "worker threads (0 = all cores)");
  AddOutputFlags(rig, &ra->out);
  rig->callback([ra] { RunRig(*ra); });
}

}  // namespace vergence::cli
