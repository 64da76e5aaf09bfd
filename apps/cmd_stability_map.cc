// vergence stability-map planar|rig: maps of M(r, q, q̂) over a grid, continuous or
// sampled with delay.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli_common.h"
#include "commands.h"
#include "map_args.h"
#include "vergence/io/covariance_json.h"
#include "vergence/io/rig_json.h"
#include "vergence/report/map_html.h"
#include "vergence/report/map_output.h"
#include "vergence/stability/certify.h"
#include "vergence/stability/probability.h"
#include "vergence/util/atomic_file.h"
#include "vergence/util/error.h"

namespace vergence::cli {
namespace {

struct Args {
  MapArgs map;
  OutputFlags out;
  std::string vti;   // VTK ImageData for ParaView
  std::string html;  // the interactive page
  bool quiet = false;
};

void PrintSummary(const stability::StabilityMap& map, const std::string& what) {
  const int64_t n = map.Points(), valid = map.ValidPoints(), stable = map.StablePoints();
  std::printf("%s\n", what.c_str());
  std::printf("  points        %s (valid %s)\n", Thousands(n).c_str(), Thousands(valid).c_str());
  std::printf("  stable        %s (%.2f%% of all points, %.2f%% of valid; continuous time)\n",
              Thousands(stable).c_str(), n ? 100.0 * stable / n : 0.0,
              valid ? 100.0 * stable / valid : 0.0);
  if (map.HasVisibility()) {
    const int64_t visible = map.VisiblePoints(), stable_visible = map.StableVisiblePoints();
    std::printf("  visible       %s (%s); %.2f%% of them stable\n", Thousands(visible).c_str(),
                stability::ToString(map.visibility),
                visible ? 100.0 * stable_visible / visible : 0.0);
  }
  if (map.HasSampled()) {
    int64_t ds = 0, over = 0;
    for (int64_t i = 0; i < n; ++i) {
      ds += map.disc_stable[i];
      over +=
          map.valid[i] && map.damping[i] == static_cast<uint8_t>(stability::Damping::kOverdamped);
    }
    std::printf("  sampled       %s stable (%.2f%%), %s overdamped (T=%g s, d=%d, k=%g, k2=%g)\n",
                Thousands(ds).c_str(), n ? 100.0 * ds / n : 0.0, Thousands(over).c_str(),
                map.sampled.period, map.sampled.delay, map.sampled.gain, map.sampled.integral_gain);
  }
  std::printf("  computed in   %.4f s (%s, %d thread%s)\n", map.compute_seconds,
              Rate(map.PointsPerSecond()).c_str(), map.threads_used,
              map.threads_used == 1 ? "" : "s");
}

void PrintCertified(const stability::CertifiedMap& c) {
  const char* unit = c.measure_dim == 3 ? "m^3" : c.measure_dim == 2 ? "m^2" : "m";
  std::printf("  certified     %s model, cells down to %g m (%s boxes, %.3f s)\n",
              c.options.sampled ? "sampled" : "continuous", c.options.min_cell,
              Thousands(c.boxes).c_str(), c.seconds);
  for (int k = 0; k < stability::kCellLabelCount; ++k) {
    std::printf("    %-16s %s cells, measure %.6g %s (%.2f%%)\n",
                stability::ToString(static_cast<stability::CellLabel>(k)),
                Thousands(c.cells[k]).c_str(), c.measure[k], unit,
                c.total_measure > 0 ? 100 * c.measure[k] / c.total_measure : 0.0);
  }
}

void Run(const Args& a, bool planar) {
  ResolvedMap r = planar ? ResolvePlanar(a.map) : ResolveRig(a.map);
  Require(a.out.png.empty() || !r.volume, "--png needs --plane (a volume has no single figure)");
  CheckOutputPaths({a.out.csv, a.out.png, a.out.json, a.vti, a.html});
  const bool sampled = a.map.model == "sampled";
  Require(sampled || a.map.loop.empty(),
          "--loop: the identified loop's period and delay are the sampled model's; add --model "
          "sampled");
  stability::MapOptions mo = MapOptionsFrom(a.map, r.problem);
  // Certification options, validated before any work.
  stability::CertifyOptions co;
  if (a.map.certify || !std::isnan(a.map.certify_min_cell)) {
    co = CertifyOptionsFrom(a.map, r.problem);
    co.progress = !a.quiet;
  }
  mo.eigenvalues =
      sampled || !a.out.csv.empty() || !a.out.png.empty() || !a.vti.empty() || !a.html.empty();
  // One progress line: the draws' when there are any (each draw is a map), else the map's.
  mo.progress = !a.quiet && a.map.covariance.empty();
  // Probability of stability: draws around the estimate (validated before any work).
  stability::RigCovariance cov;
  if (!a.map.covariance.empty()) {
    cov = io::ReadCovariance(a.map.covariance, &r.problem.estimate);
  }
  const stability::SampledOptions so = sampled ? SampledFrom(a.map) : stability::SampledOptions{};
  stability::StabilityMap map = sampled ? stability::ComputeSampledMap(r.problem, mo, so)
                                        : stability::ComputeMap(r.problem, mo);
  stability::CertifiedMap cert;
  if (a.map.certify) cert = stability::CertifyMap(r.problem, co);
  const std::vector<uint8_t>* certified = a.map.certify ? &cert.label : nullptr;
  stability::ProbabilityMap prob;
  std::vector<report::ExtraColumn> extra;
  if (!a.map.covariance.empty()) {
    stability::ProbabilityOptions po;
    po.samples = a.map.samples;
    po.seed = a.map.seed;
    po.threads = a.map.threads;
    po.progress = !a.quiet;
    prob = stability::StabilityProbability(r.problem, cov, po, sampled ? &so : nullptr);
    extra.push_back({"p_stable", prob.p_stable});
    if (sampled) extra.push_back({"p_disc_stable", prob.p_disc_stable});
    for (size_t i = 0; i < prob.p_stable.size(); ++i) {
      if (!map.valid[i]) extra[0].values[i] = NAN;
    }
  }
  const nlohmann::json probability =
      a.map.covariance.empty() ? nlohmann::json()
                               : report::ProbabilityJson(prob, a.map.covariance, cov.parameters,
                                                         a.map.seed, map.visible);
  if (!a.out.Any() && a.vti.empty() && a.html.empty()) {
    PrintSummary(map, r.headline);
    if (a.map.certify) PrintCertified(cert);
    if (!a.map.covariance.empty()) {
      std::printf(
          "  p_stable      mean %.4f over all points, %d draws, max std. error %.4f (%.2f s)\n",
          probability["mean_p_stable"].get<double>(), prob.samples, prob.max_standard_error,
          prob.seconds);
    }
    return;
  }
  PendingOutputs files;
  if (!a.out.csv.empty()) files.Add(a.out.csv, report::MapCsv(map, extra, certified));
  if (!a.vti.empty()) {
    std::vector<report::ExtraColumn> columns = extra;
    if (certified) columns.push_back({"certified_code", {certified->begin(), certified->end()}});
    files.Add(a.vti, report::MapVti(map, columns));
  }
  if (!a.out.png.empty()) {
    if (a.map.certify) {
      r.figure.field = report::CertifiedField(cert);
      char title[120];
      std::snprintf(title, sizeof(title), "; certified%s, min cell %g m",
                    co.sampled ? " (sampled)" : "", co.min_cell);
      r.figure.title += title;
    } else if (!a.map.covariance.empty()) {
      report::FigureField& f = r.figure.field;
      f.values = sampled ? prob.p_disc_stable : prob.p_stable;
      f.hatch.resize(map.Points());
      for (int64_t i = 0; i < map.Points(); ++i) f.hatch[i] = f.values[i] < 0.5;
      f.label = sampled ? "P(stable), sampled" : "P(stable)";
      f.hatch_label = "P(stable) < 0.5";
      f.vmin = 0.0;
      f.vmax = 1.0;
      char title[120];
      std::snprintf(title, sizeof(title), "; %d draws", prob.samples);
      r.figure.title += title;
    } else if (sampled) {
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
    nlohmann::json j = report::StabilityMapJson(
        map, r.inputs, probability, a.map.certify ? report::CertifiedJson(cert) : nlohmann::json());
    AddLoopJson(&j, a.map, /*simulated=*/false);
    files.Add(a.out.json, j.dump(2) + "\n");
  }
  if (!a.html.empty()) {
    report::MapPageOptions page = report::MapPageFromFigure(r.figure, r.problem);
    if (page.title.empty()) page.title = r.headline;  // a volume has no figure title
    page.certified = certified;
    page.probability = extra;
    page.summary = report::StabilityMapJson(map, r.inputs, probability,
                                            a.map.certify ? report::CertifiedJson(cert) : nullptr);
    if (report::MapPageStride(map, page.max_display_points) > 1) {
      // A decimated page links the full map: the --csv file, else FILE.csv beside the page.
      std::string csv = a.out.csv;
      if (csv.empty() || csv == "-") {
        csv = std::filesystem::path(a.html).replace_extension(".csv").string();
        CheckOutputPaths({a.out.png, a.out.json, a.vti, a.html, csv});
        files.Add(csv, report::MapCsv(map, extra, certified));
      }
      page.csv_href = report::RelativeHref(a.html, csv);
    }
    files.Add(a.html, report::MapHtml(map, page));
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
    CLI::App* sub = AddGeometrySubcommand(cmd, planar, &a->map);
    if (!planar) AddCovarianceFlags(sub, &a->map);
    AddSampledFlags(sub, &a->map, /*with_model=*/true, /*with_gain=*/true);
    AddCertifyFlags(sub, &a->map);
    AddOutputFlags(sub, &a->out);
    sub->add_option(
        "--vti", a->vti,
        "write the map as VTK ImageData (.vti, for ParaView): point arrays valid, "
        "stable, min_real_eig, and disc_stable, max_root_modulus (--model sampled), "
        "p_stable (--covariance), certified_code (--certify: 0 undecided, 1 proved_stable, "
        "2 proved_unstable, 3 invalid)");
    sub->add_option("--html", a->html,
                    "write an interactive page (one self-contained HTML file: the map as a heat "
                    "map with the point's eigenvalues, reason, visibility, certified label and "
                    "P(stable) on hover, the cameras and analytic bound drawn, a volume as three "
                    "slices with a slider each; maps over 62 500 points are shown decimated, "
                    "with a link to the full CSV, written beside the page as FILE.csv unless "
                    "--csv names it)");
    AddQuietFlag(sub, &a->quiet);
    sub->callback([a, planar] { Run(*a, planar); });
  }
}

}  // namespace vergence::cli
