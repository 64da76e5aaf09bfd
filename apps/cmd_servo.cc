// vergence servo: the servo loop on a simulated rig in fast mode (exact projection plus
// pixel noise, ideal Cartesian robot, exact clock with the command applied after the
// latency). Rendered images, the tracker, robot dynamics and faults are not simulated yet.
#include <cmath>
#include <cstdio>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli_common.h"
#include "commands.h"
#include "vergence/geometry/perturb.h"
#include "vergence/io/csv.h"
#include "vergence/io/rig_json.h"
#include "vergence/report/plot.h"
#include "vergence/sim/servo_loop.h"
#include "vergence/util/error.h"

namespace vergence::cli {
namespace {

struct Args {
  std::string truth, estimate, perturb, cameras, start, goal, projection = "drop4";
  double latency = 1 / 18.5;
  sim::ServoOptions opt;
  OutputFlags out;
};

std::vector<uint8_t> RenderServoPng(const sim::ServoSummary& s, const Eigen::Vector3d& goal) {
  // Top: the path in the x-y plane of W; bottom: distance to the goal over time.
  report::PlotOptions top;
  top.title = "Servo path (x-y of W), goal marked";
  top.x_label = "x [m]";
  top.y_label = "y [m]";
  top.height = 520;
  double x0 = goal.x(), x1 = goal.x(), y0 = goal.y(), y1 = goal.y();
  report::PolylineLayer path;
  path.color = {31, 119, 180};
  path.label = "true robot point";
  for (const auto& p : s.trajectory) {
    path.points.push_back({p.r.x(), p.r.y()});
    x0 = std::min(x0, p.r.x());
    x1 = std::max(x1, p.r.x());
    y0 = std::min(y0, p.r.y());
    y1 = std::max(y1, p.r.y());
  }
  const double pad = 0.1 * std::max({x1 - x0, y1 - y0, 1e-3});
  report::Plot a(x0 - pad, x1 + pad, y0 - pad, y1 + pad, top);
  a.Add(std::move(path));
  report::MarkerLayer g;
  g.points = {{goal.x(), goal.y()}};
  g.shape = report::MarkerLayer::Shape::kCross;
  g.color = {214, 39, 40};
  g.size = 8;
  g.label = "goal";
  a.Add(std::move(g));
  report::PlotOptions bottom;
  bottom.title = "Distance to the goal";
  bottom.x_label = "t [s]";
  bottom.y_label = "distance [mm]";
  bottom.equal_aspect = false;
  bottom.height = 360;
  double dmax = 1e-6, tmax = 1e-3;
  report::PolylineLayer err;
  err.color = {44, 160, 44};
  err.label = "|r - goal|";
  for (const auto& p : s.trajectory) {
    const double d = 1000 * (p.r - goal).norm();
    err.points.push_back({p.t, d});
    dmax = std::max(dmax, d);
    tmax = std::max(tmax, p.t);
  }
  report::Plot b(0, tmax, 0, dmax * 1.05, bottom);
  b.Add(std::move(err));
  const std::vector<uint8_t> pa = a.RenderPng(), pb = b.RenderPng();
  cv::Mat ia = cv::imdecode(pa, cv::IMREAD_COLOR), ib = cv::imdecode(pb, cv::IMREAD_COLOR);
  cv::Mat both;
  cv::vconcat(ia, ib, both);
  std::vector<uint8_t> out;
  cv::imencode(".png", both, out);
  return out;
}

void Run(Args a) {
  Require(!a.estimate.empty(), "--estimate EST.json is required");
  Require(a.truth.empty() != a.perturb.empty(),
          "give exactly one of --true TRUE.json or --perturb SPEC");
  const geometry::Rig est =
      geometry::SelectStereoPair(io::ReadRig(a.estimate).rig, a.cameras, a.estimate);
  geometry::Rig truth;
  if (!a.truth.empty()) {
    truth = geometry::SelectStereoPair(io::ReadRig(a.truth).rig, a.cameras, a.truth);
  } else {
    truth = geometry::ApplyPerturbation(est, a.perturb);
    geometry::ValidateRig(truth, "--perturb result");
  }
  const std::vector<double> s = ParseDoubleList(a.start, "--start", 3);
  const std::vector<double> g = ParseDoubleList(a.goal, "--goal", 3);
  Require(std::isfinite(a.latency) && a.latency >= 0, "--latency: must be >= 0 s");
  a.opt.projection = control::ParseProjection(a.projection);
  a.opt.latency_s = a.latency;
  a.opt.pixel_focal = est.cameras[0].K(0, 0);
  a.opt.Check();
  CheckOutputPaths({a.out.csv, a.out.png, a.out.json});
  const Eigen::Vector3d goal(g[0], g[1], g[2]);
  const sim::ServoSummary r =
      sim::RunServo(truth, est, Eigen::Vector3d(s[0], s[1], s[2]), goal, a.opt);
  const double final_px =
      r.trajectory.empty() ? NAN : r.trajectory.back().image_error * a.opt.pixel_focal;
  nlohmann::json j = {
      {"format", "vergence.servo/1"},
      {"mode", "fast (exact projection + pixel noise, ideal robot)"},
      {"converged", r.converged},
      {"diverged", r.diverged},
      {"oscillating", r.oscillating},
      {"final_position_error_m", r.final_position_error_m},
      {"final_image_error_px", final_px},
      {"settling_time_s", std::isfinite(r.settling_time_s) ? nlohmann::json(r.settling_time_s)
                                                           : nlohmann::json(nullptr)},
      {"overshoot_m", r.overshoot_m},
      {"max_speed_m_s", r.max_speed_m_s},
      {"track_losses", r.lost_samples},
      {"faults", nlohmann::json::array()},
      {"rate_hz", a.opt.rate_hz},
      {"latency_s", a.latency},
      {"gain", a.opt.gain},
      {"samples", r.trajectory.size()}};
  if (!a.out.Any()) {
    std::printf("servo (fast mode): %s after %.2f s; final error %.3g mm, overshoot %.3g mm%s\n",
                r.converged  ? "converged"
                : r.diverged ? "diverged"
                             : "not converged",
                r.trajectory.empty() ? 0.0 : r.trajectory.back().t, 1000 * r.final_position_error_m,
                1000 * r.overshoot_m, r.oscillating ? ", oscillating" : "");
    return;
  }
  PendingOutputs files;
  if (!a.out.csv.empty()) {
    std::string csv = "t,x,y,z,x_hat,y_hat,z_hat,image_error,ux,uy,uz\n";
    for (const auto& p : r.trajectory) {
      for (double v : {p.t, p.r.x(), p.r.y(), p.r.z(), p.r_hat.x(), p.r_hat.y(), p.r_hat.z(),
                       p.image_error, p.command.x(), p.command.y()}) {
        io::AppendNumber(&csv, v);
        csv += ',';
      }
      io::AppendNumber(&csv, p.command.z());
      csv += '\n';
    }
    files.Add(a.out.csv, csv);
  }
  if (!a.out.png.empty()) files.Add(a.out.png, RenderServoPng(r, goal));
  if (!a.out.json.empty()) files.Add(a.out.json, j.dump(2) + "\n");
  files.WriteAll();
}

}  // namespace

void RegisterServo(CLI::App* app) {
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app->add_subcommand(
      "servo",
      "Run the servo loop on a simulated rig in fast mode: the true rig (--true, or the\n"
      "estimate changed by --perturb) makes exact projections plus pixel noise, the\n"
      "controller (eq. 10, drop-row reduction) uses --estimate, an ideal Cartesian robot\n"
      "integrates the commands, which act --latency s after their image. Rendered images,\n"
      "the tracker, robot dynamics and faults are not simulated yet.");
  cmd->add_option("--true", a->truth, "true rig (vergence.rig/1 JSON)");
  cmd->add_option("--estimate", a->estimate, "the controller's rig")->required();
  cmd->add_option("--perturb", a->perturb, "true rig = estimate perturbed by SPEC");
  cmd->add_option("--cameras", a->cameras, "pick two cameras A,B of a larger rig");
  cmd->add_option("--start", a->start, "start x,y,z (m)")->required();
  cmd->add_option("--goal", a->goal, "goal x,y,z (m)")->required();
  cmd->add_option("--gain", a->opt.gain, "proportional gain k (1/s, default 1)");
  cmd->add_option("--rate", a->opt.rate_hz, "vision + control rate (Hz, default 18.5)");
  cmd->add_option("--latency", a->latency,
                  "image-to-robot latency (s, default one sample: 1/18.5)");
  cmd->add_option("--duration", a->opt.duration_s, "simulated time (s, default 10)");
  cmd->add_option("--noise-px", a->opt.noise_px, "pixel noise sigma (default 0)");
  cmd->add_option("--projection", a->projection, "drop1..drop4 (default drop4)");
  cmd->add_option("--seed", a->opt.seed, "noise seed (default 1)");
  a->opt.converge_tol_m = 1e-3;
  cmd->add_option("--tolerance", a->opt.converge_tol_m,
                  "converged: within this distance of the goal until the end (m, default 0.001)");
  AddOutputFlags(cmd, &a->out);
  cmd->callback([a] { Run(*a); });
}

}  // namespace vergence::cli
