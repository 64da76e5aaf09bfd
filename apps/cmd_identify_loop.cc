// vergence identify-loop: the loop's period, transport delay, gain and robot response from a
// recorded servo run (identify/identify.h), as vergence.loop/1.
#include <cstdio>
#include <memory>

#include "cli_common.h"
#include "commands.h"
#include "vergence/identify/identify.h"
#include "vergence/identify/loop_json.h"
#include "vergence/report/plot.h"
#include "vergence/util/error.h"
#include "vergence/util/format.h"

namespace vergence::cli {
namespace {

struct Args {
  std::string log, model = "delay", json, png;
  identify::IdentifyOptions opt;
};

// Measured displacement from the first measured point and the fitted model's, per axis.
std::vector<uint8_t> FitFigure(const identify::LoopLog& log,
                               const identify::LoopIdentification& id) {
  const identify::ModelFit& f = id.richer_warranted ? id.fit : id.delay_fit;
  Eigen::Vector3d origin = Eigen::Vector3d::Constant(NAN);
  for (const Eigen::Vector3d& r : log.r) {
    if (r.allFinite()) {
      origin = r;
      break;
    }
  }
  double lo = 0, hi = 0;
  std::array<report::PolylineLayer, 6> lines;
  const std::array<report::Rgb, 3> colours = {report::Rgb{200, 40, 40}, report::Rgb{40, 140, 40},
                                              report::Rgb{40, 70, 200}};
  for (int a = 0; a < 3; ++a) {
    for (size_t i = 0; i < log.t.size(); ++i) {
      const double m = 1000 * (log.r[i](a) - origin(a)), p = 1000 * (f.predicted[i](a) - origin(a));
      lines[a].points.push_back({log.t[i], m});
      lines[3 + a].points.push_back({log.t[i], p});
      if (std::isfinite(m)) lo = std::min(lo, m), hi = std::max(hi, m);
      lo = std::min(lo, p), hi = std::max(hi, p);
    }
    lines[a].color = lines[3 + a].color = colours[a];
    lines[a].thickness = 3;
    lines[a].label = std::string("measured ") + "xyz"[a];
    lines[3 + a].style = report::LineStyle::kDashed;
    lines[3 + a].thickness = 1.5;
    lines[3 + a].label = std::string(ToString(f.model)) + " model " + "xyz"[a];
  }
  if (hi - lo < 1e-9) hi = lo + 1;
  report::PlotOptions po;
  po.equal_aspect = false;
  po.x_label = "t [s]";
  po.y_label = "displacement [mm]";
  po.title = util::Format("identify-loop: T = %.4g s, delay %.4g s, gain %.4g, residual %.3g mm",
                          id.period, f.delay.value, f.gain.value, 1000 * f.residual_rms);
  const double pad = 0.05 * (hi - lo);
  report::Plot plot(log.t.front(), log.t.back(), lo - pad, hi + pad, po);
  for (report::PolylineLayer& l : lines) plot.Add(std::move(l));
  return plot.RenderPng();
}

std::string Value(const identify::Estimate& e, const char* unit) {
  if (!e.identifiable) return "not identifiable from this run (" + e.reason + ")";
  return util::Format("%.4g ± %.2g%s", e.value, e.std, unit);
}

void Run(const Args& a) {
  CheckOutputPaths({a.json, a.png});
  identify::IdentifyOptions o = a.opt;
  o.model = ForParameter("model", [&] { return identify::ParseRobotModel(a.model); });
  const identify::LoopLog log = identify::ReadLoopLogCsv(a.log);
  const identify::LoopIdentification id = identify::IdentifyLoop(log, o);
  PendingOutputs files;
  if (!a.json.empty()) files.Add(a.json, identify::LoopJson(log, o, id).dump(2) + "\n");
  if (!a.png.empty()) files.Add(a.png, FitFigure(log, id));
  files.WriteAll();
  if (a.json == "-") return;
  const identify::ModelFit& f = id.fit;
  std::printf("%s: %d frames (%d measured), period %.6g s (%s, spread %.2g %%)\n", a.log.c_str(),
              id.frames, id.measured_frames, id.period,
              id.period_given ? "given" : "median interval", 100 * id.period_spread);
  std::printf("  model %s: delay %.4g ± %.2g s (%.3g samples), gain %s, residual %.3g m\n",
              ToString(f.model), f.delay.value, f.delay.std, f.delay.value / id.period,
              Value(f.gain, "").c_str(), f.residual_rms);
  if (f.model == identify::RobotModel::kFirstOrder) {
    std::printf("  time constant %s\n", Value(f.time_constant, " s").c_str());
  }
  if (f.model == identify::RobotModel::kSecondOrder) {
    std::printf("  natural frequency %s, damping %s\n", Value(f.natural_frequency, " Hz").c_str(),
                Value(f.damping, "").c_str());
  }
  if (f.model != identify::RobotModel::kDelay) {
    std::printf("  AIC %.1f against the delay model's %.1f: %s\n", f.aic, id.delay_fit.aic,
                id.richer_warranted ? "warranted" : "not warranted (the delay model is used)");
  }
  std::printf("  at latency %.4g s, response %s, M = %.4g I: k_max = %.4g%s, k_osc = %.4g (1/s)\n",
              id.timing.Latency(), stability::ToString(id.timing.robot.response),
              (id.richer_warranted ? f : id.delay_fit).gain.value, id.bounds.k_max,
              id.bounds.k_max_unbounded ? " (search limit)" : "", id.bounds.k_osc);
}

}  // namespace

void RegisterIdentifyLoop(CLI::App* app) {
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app->add_subcommand(
      "identify-loop",
      "Identify the loop from a recorded servo run: the sampling period, the transport delay\n"
      "from image to motion, the effective gain and the robot's response (--model delay,\n"
      "first-order or second-order), each with sigma, by simulating the model on the recorded\n"
      "commands and matching the robot's points; AIC says whether the richer model is\n"
      "warranted. Prints k_max and k_osc of the sampled loop at the identified timing and\n"
      "response (M = gI).\n"
      "--log: the CSV of vergence servo --csv, or t,u_x,u_y,u_z,r_x,r_y,r_z (docs/formats.md).");
  cmd->add_option("--log", a->log, "the recorded run (CSV)")->required();
  cmd->add_option("--period", a->opt.period, "the sampling period (s; default: median interval)");
  Choices(
      cmd->add_option("--model", a->model, "delay, first-order or second-order (default delay)"),
      {"delay", "first-order", "second-order"});
  cmd->add_option("--period-tolerance", a->opt.period_tolerance,
                  "largest relative deviation of a frame interval from the period (default 0.1)");
  cmd->add_option("--max-delay", a->opt.max_delay, "the delay searched up to (s, default 0.5)");
  cmd->add_option("--servo-rate", a->opt.servo_rate,
                  "the robot's inner servo rate (Hz; default 0: a continuous response)");
  cmd->add_option("--json", a->json, "write vergence.loop/1 ('-' for standard output)");
  cmd->add_option("--png", a->png, "write the measured and fitted response as a PNG");
  cmd->callback([a] { Run(*a); });
}

}  // namespace vergence::cli
