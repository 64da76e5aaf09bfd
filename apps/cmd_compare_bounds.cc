// vergence compare-bounds: the numeric planar map against the paper's analytic bound.
#include <cmath>
#include <cstdio>
#include <memory>

#include "cli_common.h"
#include "commands.h"
#include "vergence/report/map_output.h"
#include "vergence/stability/compare.h"
#include "vergence/util/error.h"

namespace vergence::cli {
namespace {

struct Args {
  double baseline = 2.0;
  double alpha_deg = NAN;
  std::string x, z;
  int threads = 0;
  OutputFlags out;
};

void Run(const Args& a) {
  stability::CompareBoundsOptions o;
  o.baseline = a.baseline;
  Require(std::isfinite(a.alpha_deg), "--alpha DEG is required");
  o.alpha = a.alpha_deg * kDegToRad;
  o.x = RequireAxis(a.x, "--x", "(the x samples)");
  o.z = RequireAxis(a.z, "--z", "(the z samples)");
  o.map.threads = a.threads;
  o.map.eigenvalues = !a.out.png.empty();
  o.Check();
  CheckOutputPaths({a.out.png, a.out.json});
  const stability::CompareBoundsResult r = stability::CompareBounds(o);
  if (!a.out.Any()) {
    std::printf("compare-bounds: %s rotation alpha = %g deg, baseline %g, %s grid points\n",
                o.alpha > 0 ? "inward" : "outward", a.alpha_deg, o.baseline,
                Thousands(r.points).c_str());
    std::printf("  agreement                 %.6f (%s of %s points agree)\n", r.agreement,
                Thousands(r.agree).c_str(), Thousands(r.points).c_str());
    std::printf("  iou                       %.6f\n", r.iou);
    std::printf("  disagreeing points        %s, farthest %.4g L from the bound (cell %.4g L)\n",
                Thousands(r.disagreeing).c_str(), r.disagreeing_max_distance, r.cell_diagonal);
    return;
  }
  PendingOutputs files;
  if (!a.out.png.empty()) files.Add(a.out.png, report::RenderCompareBoundsPng(r, o));
  if (!a.out.json.empty()) files.Add(a.out.json, report::CompareBoundsJson(r, o).dump(2) + "\n");
  files.WriteAll();
}

}  // namespace

void RegisterCompareBounds(CLI::App* app) {
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app->add_subcommand(
      "compare-bounds",
      "Compare the numeric planar stability map with the paper's analytic region: the\n"
      "circle of eq. (21) for inward rotation (alpha > 0), the two lines for outward.\n"
      "Reports agreement, IoU and how far disagreeing points lie from the bound (in L).");
  cmd->add_option("--baseline", a->baseline, "baseline L (default 2, as in the paper)");
  cmd->add_option("--alpha", a->alpha_deg, "symmetric rotation (degrees, > 0 inward)")->required();
  cmd->add_option("--x", a->x, "x samples MIN:MAX:N")->required();
  cmd->add_option("--z", a->z, "z samples MIN:MAX:N")->required();
  cmd->add_option("--threads", a->threads, "worker threads (0 = all cores)");
  AddOutputFlags(cmd, &a->out, /*with_csv=*/false);
  cmd->callback([a] { Run(*a); });
}

}  // namespace vergence::cli
