// vergence stability-map planar|rig: maps of M(r, q, q̂) over a grid, continuous or
// sampled with delay.
#include <cstdio>
#include <memory>

#include "cli_common.h"
#include "commands.h"
#include "map_args.h"
#include "vergence/report/map_output.h"
#include "vergence/util/error.h"

namespace vergence::cli {
namespace {

struct Args {
  MapArgs map;
  OutputFlags out;
};

void PrintSummary(const stability::StabilityMap& map, const std::string& what) {
  const int64_t n = map.Points(), valid = map.ValidPoints(), stable = map.StablePoints();
  std::printf("%s\n", what.c_str());
  std::printf("  points        %s (valid %s)\n", Thousands(n).c_str(), Thousands(valid).c_str());
  std::printf("  stable        %s (%.2f%% of all points, %.2f%% of valid; continuous time)\n",
              Thousands(stable).c_str(), n ? 100.0 * stable / n : 0.0,
              valid ? 100.0 * stable / valid : 0.0);
  if (map.HasSampled()) {
    int64_t ds = 0, over = 0;
    for (int64_t i = 0; i < n; ++i) {
      ds += map.disc_stable[i];
      over += map.valid[i] && map.damping[i] == static_cast<uint8_t>(stability::Damping::kOverdamped);
    }
    std::printf("  sampled       %s stable (%.2f%%), %s overdamped (T=%g s, d=%d, k=%g, k2=%g)\n",
                Thousands(ds).c_str(), n ? 100.0 * ds / n : 0.0, Thousands(over).c_str(),
                map.sampled.period, map.sampled.delay, map.sampled.gain,
                map.sampled.integral_gain);
  }
  std::printf("  computed in   %.4f s (%s, %d thread%s)\n", map.compute_seconds,
              Rate(map.PointsPerSecond()).c_str(), map.threads_used,
              map.threads_used == 1 ? "" : "s");
}

void Run(const Args& a, bool planar) {
  ResolvedMap r = planar ? ResolvePlanar(a.map) : ResolveRig(a.map);
  Require(a.out.png.empty() || !r.volume, "--png needs --plane (a volume has no single figure)");
  CheckOutputPaths({a.out.csv, a.out.png, a.out.json});
  const bool sampled = a.map.model == "sampled";
  stability::MapOptions mo;
  mo.threads = a.map.threads;
  mo.eigenvalues = sampled || !a.out.csv.empty() || !a.out.png.empty();
  stability::StabilityMap map = stability::ComputeMap(r.problem, mo);
  if (sampled) stability::ApplySampledModel(&map, SampledFrom(a.map), a.map.threads);
  if (!a.out.Any()) {
    PrintSummary(map, r.headline);
    return;
  }
  PendingOutputs files;
  if (!a.out.csv.empty()) files.Add(a.out.csv, report::MapCsv(map));
  if (!a.out.png.empty()) {
    if (sampled) {
      report::FigureField& f = r.figure.field;
      f.values = map.max_root_modulus;
      f.hatch.resize(map.Points());
      for (int64_t i = 0; i < map.Points(); ++i) f.hatch[i] = !map.disc_stable[i];
      f.label = "max root modulus (sampled)";
      f.hatch_label = "unstable (sampled)";
      f.vmin = 0.0;
      f.vmax = 1.2;
      char title[120];
      std::snprintf(title, sizeof(title), "; T=%g s d=%d k=%g", map.sampled.period,
                    map.sampled.delay, map.sampled.gain);
      r.figure.title += title;
    }
    files.Add(a.out.png, report::RenderMapPng(map, r.figure));
  }
  if (!a.out.json.empty()) {
    nlohmann::json j = report::MapSummary(map);
    j["format"] = "vergence.stability-map/1";
    j["inputs"] = r.inputs;
    files.Add(a.out.json, j.dump(2) + "\n");
  }
  files.WriteAll();
}

}  // namespace

void RegisterStabilityMap(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand(
      "stability-map",
      "Map where the servo loop is stable: every eigenvalue of M(r, q, q_hat) = "
      "J(r;q) J(r_hat;q_hat)^-1 has a positive real part (--model sampled: every root of the "
      "sampled loop with delay inside the unit circle).");
  cmd->require_subcommand(1);
  for (bool planar : {true, false}) {
    auto a = std::make_shared<Args>();
    CLI::App* sub = cmd->add_subcommand(planar ? "planar" : "rig", planar ? kPlanarHelp : kRigHelp);
    if (planar) {
      AddPlanarFlags(sub, &a->map);
    } else {
      AddRigFlags(sub, &a->map);
    }
    AddSampledFlags(sub, &a->map, /*with_model=*/true, /*with_gain=*/true);
    AddOutputFlags(sub, &a->out);
    sub->callback([a, planar] { Run(*a, planar); });
  }
}

}  // namespace vergence::cli
