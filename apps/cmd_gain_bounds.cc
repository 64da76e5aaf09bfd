// vergence gain-bounds planar|rig: the largest stable gain k_max and the largest gain
// without oscillation k_osc of the sampled loop, per point or over a map.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>

#include "cli_common.h"
#include "commands.h"
#include "map_args.h"
#include "vergence/report/map_output.h"
#include "vergence/util/error.h"
#include "vergence/util/statistics.h"

namespace vergence::cli {
namespace {

struct Args {
  MapArgs map;
  std::string point;
  OutputFlags out;
  bool quiet = false;
};

std::string ComplexText(const std::complex<double>& c) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6g%+.6gi", c.real(), c.imag() + 0.0);
  return buf;
}

void RunPoint(const Args& a, bool planar) {
  Require(a.out.csv.empty() && a.out.png.empty(),
          "--point prints one result: use --json, not --csv/--png");
  const std::vector<double> p = ParseDoubleList(a.point, "--point", planar ? -1 : 3);
  Require(p.size() == 3 || (planar && p.size() == 2),
          "--point: expected x,y,z (planar: x,z or x,0,z), got '" + a.point + "'");
  const double x = p[0], y = p.size() == 3 ? p[1] : 0.0, z = p.size() == 3 ? p[2] : p[1];
  Require(!planar || y == 0, "--point: the planar problem has y = 0");
  const ResolvedMap r = planar ? ResolvePlanar(a.map, false) : ResolveRig(a.map, false);
  CheckOutputPaths({a.out.json});
  const stability::SampledOptions so = SampledFrom(a.map);
  std::array<std::complex<double>, 3> eig;
  int dim = 0;
  const bool valid = stability::PointEigenvalues(r.problem, x, y, z, &eig, &dim);
  Require(valid, "--point " + a.point +
                     ": M is undefined there (behind a camera or a rank-deficient triangulation)");
  bool cont_stable = true;
  for (int k = 0; k < dim; ++k) cont_stable = cont_stable && eig[k].real() > 0;
  stability::GainBounds g;
  if (cont_stable) g = stability::ComputeGainBounds(so, eig.data(), dim);
  if (!a.out.json.empty()) {
    const nlohmann::json j = report::GainBoundsPointJson(
        {x, y, z}, so, {eig.begin(), eig.begin() + dim}, cont_stable, g, r.inputs);
    PendingOutputs files;
    files.Add(a.out.json, j.dump(2) + "\n");
    files.WriteAll();
    return;
  }
  std::printf("gain bounds at (%g, %g, %g), T = %g s, delay %d sample%s\n", x, y, z, so.period,
              so.delay, so.delay == 1 ? "" : "s");
  std::printf("  eigenvalues of M  ");
  for (int k = 0; k < dim; ++k) std::printf("%s%s", k ? ", " : "", ComplexText(eig[k]).c_str());
  std::printf("\n");
  if (!cont_stable) {
    std::printf("  unstable in continuous time: no gain k > 0 is stable\n");
    return;
  }
  std::printf("  k_max = %.6g   (largest stable gain%s)\n", g.k_max,
              g.k_max_unbounded ? ", search limit reached" : "");
  std::printf("  k_osc = %.6g   (largest gain without oscillation)\n", g.k_osc);
}

void RunMap(const Args& a, bool planar) {
  ResolvedMap r = planar ? ResolvePlanar(a.map) : ResolveRig(a.map);
  Require(a.out.png.empty() || !r.volume, "--png needs --plane (a volume has no single figure)");
  CheckOutputPaths({a.out.csv, a.out.png, a.out.json});
  const stability::SampledOptions so = SampledFrom(a.map);
  stability::MapOptions mo;
  mo.threads = a.map.threads;
  mo.eigenvalues = true;
  mo.progress = !a.quiet;  // the eigenvalues are the long part
  const stability::StabilityMap map = stability::ComputeMap(r.problem, mo);
  std::vector<double> k_max, k_osc;
  const auto start = std::chrono::steady_clock::now();
  stability::ComputeGainMaps(map, so, &k_max, &k_osc, a.map.threads);
  const double secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::vector<double> finite;
  for (double v : k_max) {
    if (std::isfinite(v)) finite.push_back(v);
  }
  const double kmin = finite.empty() ? NAN : *std::min_element(finite.begin(), finite.end());
  const double kmed = util::UpperMedian(finite);
  if (!a.out.Any()) {
    std::printf("gain bounds over %s points (T = %g s, delay %d)\n",
                Thousands(map.Points()).c_str(), so.period, so.delay);
    std::printf("  k_max  min %.4g, median %.4g over valid points (0 where unstable)\n", kmin,
                kmed);
    std::printf("  computed in %.3f s\n", secs);
    return;
  }
  PendingOutputs files;
  if (!a.out.csv.empty()) {
    files.Add(a.out.csv, report::MapCsv(map, {{"k_max", k_max}, {"k_osc", k_osc}}));
  }
  if (!a.out.png.empty()) {
    report::FigureField& f = r.figure.field;
    f.values = k_max;
    f.hatch.resize(map.Points());
    for (int64_t i = 0; i < map.Points(); ++i) f.hatch[i] = !map.stable[i];
    f.label = "k_max (1/s)";
    f.hatch_label = "unstable for every gain";
    f.vmin = 0;
    r.figure.title += "; k_max";
    files.Add(a.out.png, report::RenderMapPng(map, r.figure));
  }
  if (!a.out.json.empty()) {
    files.Add(a.out.json,
              report::GainBoundsMapJson(map, so, kmin, kmed, secs, r.inputs).dump(2) + "\n");
  }
  files.WriteAll();
}

}  // namespace

void RegisterGainBounds(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand(
      "gain-bounds",
      "Largest stable gain k_max and largest gain without oscillation k_osc of the loop\n"
      "sampled every --period s with --delay samples of delay, from the eigenvalues of M.\n"
      "Exact calibration, T = 0.063 s, d = 1: k_max = 1/T = 15.87, k_osc = 1/(4T) = 3.97.");
  cmd->require_subcommand(1);
  for (bool planar : {true, false}) {
    auto a = std::make_shared<Args>();
    CLI::App* sub = AddGeometrySubcommand(cmd, planar, &a->map);
    AddSampledFlags(sub, &a->map, /*with_model=*/false, /*with_gain=*/false);
    sub->add_option("--point", a->point, "one point x,y,z (m): print k_max and k_osc there");
    AddOutputFlags(sub, &a->out);
    AddQuietFlag(sub, &a->quiet);
    sub->callback([a, planar] { a->point.empty() ? RunMap(*a, planar) : RunPoint(*a, planar); });
  }
}

}  // namespace vergence::cli
