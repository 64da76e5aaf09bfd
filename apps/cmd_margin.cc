// vergence margin: the largest calibration error a region of set points can take, and
// the worst-case perturbation at a given size (NLopt global search + bisection).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include "cli_common.h"
#include "commands.h"
#include "map_args.h"
#include "vergence/control/reduction.h"
#include "vergence/geometry/perturb.h"
#include "vergence/io/points_csv.h"
#include "vergence/io/rig_json.h"
#include "vergence/report/map_output.h"
#include "vergence/report/margin_html.h"
#include "vergence/report/summary_json.h"
#include "vergence/stability/margin.h"
#include "vergence/util/error.h"

namespace vergence::cli {
namespace {

struct Args {
  MapArgs map;  // sampled-model flags
  std::string estimate, cameras, projection = "drop4", est_theta = "0,0";
  double planar = 0;
  std::string region, family;
  int samples = 5;
  double radius = NAN;
  stability::MarginOptions opt;
  std::string json;
  std::string html;  // the interactive page
  bool quiet = false;
  bool certify = false;
  stability::CertifiedMarginOptions certify_options;
};

void PrintPerturbation(const stability::PerturbationFamily& f, const std::vector<double>& p) {
  for (int k = 0; k < f.Dim() && k < static_cast<int>(p.size()); ++k) {
    std::printf("    %-14s %+.6g %s\n", f.names[k].c_str(), f.scales[k] * p[k],
                f.units[k] == "factor" ? "(relative focal change)" : f.units[k].c_str());
  }
}

// Writes --json and --html (the page of the worst perturbation `worst_p` at `radius`);
// true when the JSON was asked for (then nothing is printed).
bool WriteOutputs(const Args& a, const stability::MapProblem& base,
                  const stability::PerturbationFamily& family, const stability::Region& region,
                  const nlohmann::json& j, report::MarginPageOptions page) {
  PendingOutputs out;
  if (!a.json.empty()) out.Add(a.json, j.dump(2) + "\n");
  if (!a.html.empty()) {
    page.title = "Margin of " + region.description + " under " + family.spec +
                 (a.estimate.empty() ? "" : " (" + a.estimate + ")");
    page.summary = j;
    out.Add(a.html, report::MarginHtml(base, region, family, a.opt, page));
  }
  out.WriteAll();
  return !a.json.empty();
}

void RunCertified(const Args& a, const stability::MapProblem& base,
                  const stability::PerturbationFamily& family, const stability::Region& region,
                  nlohmann::json j) {
  const stability::CertifiedMargin c =
      stability::CertifyMargin(base, region, family, a.opt, a.certify_options);
  report::AddMarginResult(&j, family, c.search);
  j["certified"] = report::CertifiedMarginJson(c, region.is_box);
  report::MarginPageOptions page;
  if (c.rho_hi_found) page.worst_p = c.worst_p;
  page.worst_radius = c.rho_hi;
  page.rho_lo = c.rho_lo;
  page.result = "certified margin";
  if (WriteOutputs(a, base, family, region, j, page)) return;
  std::printf("certified margin of %s under %s (%s model)\n",
              region.is_box ? "every point of the box" : "the region's points", family.spec.c_str(),
              a.map.model.c_str());
  std::printf("  proved    rho_lo %.6g (every |p| <= rho_lo keeps the region stable)\n", c.rho_lo);
  std::printf("  attained  rho_hi %.6g%s\n", c.rho_hi,
              c.rho_hi_found ? " (a perturbation of this size breaks it)"
                             : " (no destabilising perturbation up to --max-radius)");
  std::printf(
      "  gap       %.3g (%.3g%% of rho_hi); %s boxes in %d proofs, %.3f s (%.3f s proving)\n",
      c.gap, 100 * c.relative_gap, Thousands(c.boxes).c_str(), c.proofs, c.seconds,
      c.proof_seconds);
  if (c.rho_hi_found && !c.worst_p.empty()) PrintPerturbation(family, c.worst_p);
  std::printf("  %s\n", c.message.c_str());
}

void Run(Args a) {
  Require(a.estimate.empty() != (a.planar == 0),
          "give exactly one of --estimate EST.json (a stereo rig) or --planar L (the paper's "
          "planar problem with baseline L)");
  Require(!a.region.empty(), "--region SPEC is required");
  Require(!a.family.empty(), "--family SPEC is required");
  a.opt.model = a.map.model == "sampled" ? stability::MarginModel::kSampled
                                         : stability::MarginModel::kContinuous;
  Require(a.opt.model == stability::MarginModel::kSampled || a.map.loop.empty(),
          "--loop: the identified loop's period and delay are the sampled model's; add --model "
          "sampled");
  if (a.opt.model == stability::MarginModel::kSampled) a.opt.sampled = SampledFrom(a.map);
  a.opt.progress = !a.quiet;
  a.opt.Check();
  stability::MapProblem base;
  if (a.planar != 0) {
    Require(std::isfinite(a.planar) && a.planar > 0, "--planar: the baseline must be > 0");
    const std::vector<double> eth = ParseDoubleList(a.est_theta, "--est-theta", 2);
    base.planar = true;
    base.planar_problem.estimate = {a.planar, eth[0] * kDegToRad, eth[1] * kDegToRad};
    base.planar_problem.truth = base.planar_problem.estimate;
  } else {
    base.planar = false;
    base.projection =
        ForParameter("projection", [&] { return control::ParseReduction(a.projection); });
    const io::RigFile f = ReadRigArg(a.estimate);
    base.estimate = geometry::SelectStereoPair(f.rig, a.cameras, a.estimate);
    base.truth = base.estimate;
  }
  const stability::PerturbationFamily family = stability::ParseFamily(a.family, base);
  const stability::Region region =
      stability::ParseRegion(a.region, a.samples, base.planar, io::ReadPointsCsv);
  CheckOutputPaths({a.json, a.html});
  nlohmann::json j = report::MarginJson(base.planar, family, region, a.opt);
  AddLoopJson(&j, a.map, /*simulated=*/false);
  if (a.certify) {
    Require(std::isnan(a.radius), "--certify brackets the largest radius: leave out --radius");
    ForParameter("certify_gap", [&] { a.certify_options.Check(); });
    return RunCertified(a, base, family, region, j);
  }
  if (!std::isnan(a.radius)) {
    Require(a.radius >= 0 && std::isfinite(a.radius), "--radius: must be >= 0");
    const auto start = std::chrono::steady_clock::now();
    const stability::WorstCase w =
        stability::WorstCaseAtRadius(base, region, family, a.radius, a.opt);
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    report::AddWorstCase(&j, family, a.radius, w, secs);
    report::MarginPageOptions page;
    page.worst_p = w.p;
    page.worst_radius = a.radius;
    page.result = "worst case at a radius";
    if (WriteOutputs(a, base, family, region, j, page)) return;
    std::printf("worst case at radius %g (%s, %zu region points)\n", a.radius, family.spec.c_str(),
                region.points.size());
    PrintPerturbation(family, w.p);
    std::printf("  region margin %.6g; unstable fraction %.4f (%s evaluations, %.3f s)\n", w.margin,
                w.unstable_fraction, Thousands(w.evaluations).c_str(), secs);
    return;
  }
  const stability::MarginResult r = stability::LargestStableRadius(base, region, family, a.opt);
  report::AddMarginResult(&j, family, r);
  report::MarginPageOptions page;
  if (!r.unbounded) page.worst_p = r.worst.p;
  page.worst_radius = r.worst.radius;
  page.result = "largest stable radius";
  if (WriteOutputs(a, base, family, region, j, page)) return;
  std::printf("margin of %zu region points under %s (%s model)\n", region.points.size(),
              family.spec.c_str(), a.map.model.c_str());
  std::printf("  nominal margin   %.6g (exact calibration)\n", r.nominal_margin);
  std::printf("  largest radius   %.6g%s (scaled units of the family)\n", r.largest_radius,
              r.unbounded ? " or more (search limit)" : "");
  if (!r.worst.p.empty() && !r.unbounded) {
    std::printf("  worst perturbation at radius %.6g (margin %.3g, %.2f%% of points unstable):\n",
                r.worst.radius, r.worst.margin, 100 * r.worst.unstable_fraction);
    PrintPerturbation(family, r.worst.p);
  }
  std::printf("  %s; %s evaluations, %d bisection steps, %.3f s\n", r.message.c_str(),
              Thousands(r.evaluations).c_str(), r.bisection_steps, r.seconds);
}

}  // namespace

void RegisterMargin(CLI::App* app) {
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app->add_subcommand(
      "margin",
      "How much calibration error a region of set points can take: the largest\n"
      "perturbation radius (in the family's scaled norm) keeping every point stable, with\n"
      "the worst perturbation found; with --radius R, the worst case at that size.\n"
      "Families: inward[=Sdeg]; rigs: rot=Sdeg,trans=S (all six per camera), f=S, or\n"
      "CAM.PARAM=S,...; planar: theta=S, theta1=S, theta2=S, baseline=S.\n"
      "Regions: box:x=A:B[:N],y=C:D[:N],z=E:F[:N] | point:x,y,z | disc:CX,CZ,R | points:F.csv");
  cmd->add_option("--estimate", a->estimate,
                  "the controller's rig (vergence.rig/1 or another tool's rig file)");
  cmd->add_option("--planar", a->planar, "use the planar problem with this baseline L (m)");
  cmd->add_option("--est-theta", a->est_theta, "planar: estimated rotations T1,T2 (deg)");
  cmd->add_option("--cameras", a->cameras, "pick two cameras A,B of a larger rig");
  Choices(cmd->add_option("--projection", a->projection,
                          "reduction: drop1|drop2|drop3|drop4|position|full (default drop4)"),
          control::ReductionNames());
  cmd->add_option("--region", a->region, "set points to keep stable")->required();
  cmd->add_option("--region-samples", a->samples, "samples per box axis / disc side (default 5)");
  cmd->add_option("--family", a->family, "which parameters may err, and their scales")->required();
  cmd->add_option("--radius", a->radius, "report the worst case at this radius instead");
  AddSampledFlags(cmd, &a->map, /*with_model=*/true, /*with_gain=*/true);
  Choices(cmd->add_option("--algorithm", a->opt.algorithm, "direct (default), isres, crs or mlsl"),
          stability::MarginAlgorithms());
  cmd->add_option("--evaluations", a->opt.global_evaluations,
                  "global search budget per radius (default 600)");
  cmd->add_option("--local-evaluations", a->opt.local_evaluations,
                  "BOBYQA polish budget (default 200)");
  cmd->add_option("--tolerance", a->opt.radius_tolerance, "relative radius tolerance (1e-5)");
  cmd->add_option("--max-radius", a->opt.max_radius, "search limit (default 1000)");
  cmd->add_option("--seed", a->opt.seed, "seed for the stochastic algorithms (default 1)");
  cmd->add_flag("--certify", a->certify,
                "bracket the largest radius: rho_lo proved by outward-rounded interval bounds "
                "(branch and bound over region x perturbation; a box region is proved as a "
                "continuum) and rho_hi attained by the search; planar problem, or rigs with "
                "drop1..drop4 and families of yaw, pitch, roll, x, y, z, cx, cy, cz "
                "(docs/method.md, Certified stability)");
  cmd->add_option("--certify-gap", a->certify_options.relative_gap,
                  "with --certify: stop the bisection on rho_lo at this relative gap (1e-3)");
  cmd->add_option("--certify-boxes", a->certify_options.max_boxes,
                  "with --certify: boxes per radius tried before it counts as not proved "
                  "(2000000)");
  cmd->add_option("--json", a->json, "write the result as JSON ('-' for standard output)");
  cmd->add_option("--html", a->html,
                  "write an interactive page (one self-contained HTML file): the result, the "
                  "worst perturbation per parameter, and the rig from the top and the side with "
                  "the nominal and the worst-perturbed cameras (their difference magnified, "
                  "the factor chosen on the page) and the region's points coloured by their "
                  "margin, both margins on hover");
  AddQuietFlag(cmd, &a->quiet);
  cmd->callback([a] { Run(*a); });
}

}  // namespace vergence::cli
