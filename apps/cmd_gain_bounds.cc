// vergence gain-bounds planar|rig: the largest stable gain k_max and the largest gain
// without oscillation k_osc of the sampled loop, per point or over a map.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>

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
  std::string point, gains, latencies;
  double margin_gain = NAN, max_extra_latency = 1.0;
  OutputFlags out;
  bool quiet = false;
};

std::string ComplexText(const std::complex<double>& c) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6g%+.6gi", c.real(), c.imag() + 0.0);
  return buf;
}

void RunPoint(const Args& a, bool planar) {
  Require(a.map.image_margin == 0,
          "--image-margin applies to maps (--plane, --volume), not --point");
  const bool latency_map = !a.gains.empty() || !a.latencies.empty();
  Require(latency_map || (a.out.csv.empty() && a.out.png.empty()),
          "--point prints one result: use --json, not --csv/--png (or map it over "
          "--gains and --latencies)");
  Require(!latency_map || (!a.gains.empty() && !a.latencies.empty()),
          "a (gain, latency) map needs both --gains MIN:MAX:N and --latencies MIN:MAX:N");
  Require(!latency_map || a.out.json.empty(),
          "the (gain, latency) map is written with --csv and --png");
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
  if (latency_map) {
    CheckOutputPaths({a.out.csv, a.out.png});
    const GridAxis gains = RequireAxis(a.gains, "--gains", "(gains, 1/s)");
    const GridAxis lat = RequireAxis(a.latencies, "--latencies", "(latencies, s)");
    const stability::GainLatencyMap m = ForParameter("gains", [&] {
      return stability::ComputeGainLatencyMap(so, eig.data(), dim, gains.min, gains.max, gains.n,
                                              lat.min, lat.max, lat.n);
    });
    int64_t stable = 0;
    for (uint8_t v : m.stable) stable += v;
    PendingOutputs files;
    files.Add(a.out.csv, report::GainLatencyCsv(m));
    if (!a.out.png.empty()) {
      char title[200];
      std::snprintf(title, sizeof title, "Sampled loop at (%g, %g, %g), T = %g s: gain vs latency",
                    x, y, z, so.period);
      files.Add(a.out.png, report::RenderGainLatencyPng(m, title));
    }
    files.WriteAll();
    if (a.out.csv != "-") {
      std::printf("(gain, latency) map at (%g, %g, %g): %zu x %zu cells, %lld stable\n", x, y, z,
                  m.gains.size(), m.latencies.size(), static_cast<long long>(stable));
    }
    return;
  }
  stability::GainBounds g;
  if (cont_stable) g = stability::ComputeGainBounds(so, eig.data(), dim);
  std::optional<stability::DelayMargins> dm;
  stability::SampledOptions at_gain = so;
  if (!std::isnan(a.margin_gain)) {
    Require(std::isfinite(a.margin_gain) && a.margin_gain > 0, "--gain: must be > 0 (1/s)");
    at_gain.integral_gain = so.gain > 0 ? so.integral_gain / so.gain * a.margin_gain : 0.0;
    at_gain.gain = a.margin_gain;
    dm = ForParameter("max_extra_latency", [&] {
      return stability::ComputeDelayMargins(at_gain, eig.data(), dim, a.max_extra_latency);
    });
  }
  if (!a.out.json.empty()) {
    nlohmann::json j = report::GainBoundsPointJson({x, y, z}, so, {eig.begin(), eig.begin() + dim},
                                                   cont_stable, g, r.inputs);
    if (dm) j["delay_margin"] = report::DelayMarginJson(at_gain, *dm, a.max_extra_latency);
    AddLoopJson(&j, a.map, /*simulated=*/false);
    PendingOutputs files;
    files.Add(a.out.json, j.dump(2) + "\n");
    files.WriteAll();
    return;
  }
  std::printf("gain bounds at (%g, %g, %g), T = %g s, latency %.4g s (%d sample%s%s)\n", x, y, z,
              so.period, so.Latency(), so.delay, so.delay == 1 ? "" : "s",
              so.delay_fraction > 0 ? (" + " + std::to_string(so.delay_fraction)).c_str() : "");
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
  if (dm) {
    auto extra = [&](double v, bool holds_now, bool unbounded, const char* what) {
      if (!holds_now) {
        std::printf("  at gain %g: %s already at latency %.4g s\n", at_gain.gain, what,
                    at_gain.Latency());
      } else {
        std::printf("  at gain %g: %s up to %.6g s more latency (%.4g s in all)%s\n", at_gain.gain,
                    what[0] == 'u' ? "stable" : "free of oscillation", v, at_gain.Latency() + v,
                    unbounded ? ", search limit reached" : "");
      }
    };
    extra(dm->stable_s, dm->stable_now, dm->stable_unbounded, "unstable");
    extra(dm->overdamped_s, dm->overdamped_now, dm->overdamped_unbounded, "oscillating");
  }
}

void RunMap(const Args& a, bool planar) {
  ResolvedMap r = planar ? ResolvePlanar(a.map) : ResolveRig(a.map);
  Require(a.out.png.empty() || !r.volume, "--png needs --plane (a volume has no single figure)");
  CheckOutputPaths({a.out.csv, a.out.png, a.out.json});
  const stability::SampledOptions so = SampledFrom(a.map);
  stability::MapOptions mo = MapOptionsFrom(a.map, r.problem);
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
    std::printf("gain bounds over %s points (T = %g s, latency %.4g s)\n",
                Thousands(map.Points()).c_str(), so.period, so.Latency());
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
    nlohmann::json j = report::GainBoundsMapJson(map, so, kmin, kmed, secs, r.inputs);
    AddLoopJson(&j, a.map, /*simulated=*/false);
    files.Add(a.out.json, j.dump(2) + "\n");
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
    sub->add_option("--gain", a->margin_gain,
                    "with --point: the delay margins at this gain (1/s): the extra latency the "
                    "loop takes before it goes unstable, and before it oscillates");
    sub->add_option("--max-extra-latency", a->max_extra_latency,
                    "search limit of the delay margins (s, default 1)");
    sub->add_option("--gains", a->gains,
                    "with --point: map the loop over gains MIN:MAX:N (1/s) and --latencies "
                    "(--csv, --png)");
    sub->add_option("--latencies", a->latencies,
                    "total latencies MIN:MAX:N (s) of the (gain, latency) map");
    AddOutputFlags(sub, &a->out);
    AddQuietFlag(sub, &a->quiet);
    sub->callback([a, planar] { a->point.empty() ? RunMap(*a, planar) : RunPoint(*a, planar); });
  }
}

}  // namespace vergence::cli
