// vergence servo: the servo loop on a simulated rig (sim/servo_loop.h), fast mode or with
// rendered images and tracking, with faults; summary JSON, trajectory CSV, figure.
#include <cmath>
#include <cstdio>
#include <memory>
#include <tuple>

#include "cli_common.h"
#include "commands.h"
#include "map_args.h"
#include "vergence/control/reduction.h"
#include "vergence/geometry/perturb.h"
#include "vergence/io/csv.h"
#include "vergence/io/rig_json.h"
#include "vergence/report/servo_figure.h"
#include "vergence/report/summary_json.h"
#include "vergence/sim/servo_loop.h"
#include "vergence/util/error.h"

namespace vergence::cli {
namespace {

struct Args {
  std::string truth, estimate, perturb, cameras, start, goal, projection = "drop4";
  std::string task = "point", robot = "servo", camera_gain = "1,1", brightness = "0,0";
  std::string robot_response = "first-order", robot_feedforward = "on";
  std::string loop;  // --loop: the identified loop's rate, latency and robot
  // Which inner-servo response options were given (each belongs to one response).
  bool time_constant_given = false, bandwidth_given = false, damping_given = false;
  std::vector<std::string> faults;
  bool images = false;
  double square_side = 0.04445, blur = 0.7, noise_dn = 1.5;
  double compute = NAN, transmit = NAN, response = NAN;  // latency parts (s)
  bool image_speed_given = false, dwell_given = false;   // else the square task's defaults
  sim::ServoOptions opt;
  OutputFlags out;
  bool quiet = false;
};

std::string TrajectoryCsv(const sim::ServoSummary& r) {
  std::string csv =
      "t,x,y,z,x_hat,y_hat,z_hat,goal_x,goal_y,goal_z,e1x_px,e1y_px,e2x_px,e2y_px,ux,uy,uz,"
      "measured\n";
  for (const auto& p : r.trajectory) {
    for (double v :
         {p.t, p.r.x(), p.r.y(), p.r.z(), p.r_hat.x(), p.r_hat.y(), p.r_hat.z(), p.set_point.x(),
          p.set_point.y(), p.set_point.z(), p.error_px(0), p.error_px(1), p.error_px(2),
          p.error_px(3), p.command.x(), p.command.y(), p.command.z()}) {
      if (std::isfinite(v)) io::AppendNumber(&csv, v);  // empty: not measured
      csv += ',';
    }
    csv += p.measured ? "1\n" : "0\n";
  }
  return csv;
}

void Run(Args a) {
  Require(!a.estimate.empty(), "--estimate EST.json is required");
  Require(a.truth.empty() != a.perturb.empty(),
          "give exactly one of --true TRUE.json or --perturb SPEC");
  const geometry::Rig estimate = ReadRigArg(a.estimate).rig;
  const geometry::Rig est = geometry::SelectStereoPair(estimate, a.cameras, a.estimate);
  geometry::Rig truth;
  if (!a.truth.empty()) {
    truth = geometry::SelectTruthAndEstimate(ReadRigArg(a.truth).rig, a.truth, estimate, a.estimate,
                                             a.cameras)
                .truth;
  } else {
    truth = ForParameter("perturb", [&] { return geometry::ApplyPerturbation(est, a.perturb); });
    geometry::ValidateRig(truth, "--perturb result");
  }
  const std::vector<double> s = ParseDoubleList(a.start, "--start", 3);
  const std::vector<double> g = ParseDoubleList(a.goal, "--goal", 3);
  sim::ServoOptions& o = a.opt;
  if (std::isfinite(a.compute) || std::isfinite(a.transmit) || std::isfinite(a.response)) {
    const double c = std::isfinite(a.compute) ? a.compute : 0.054;
    const double t = std::isfinite(a.transmit) ? a.transmit : 0.005;
    const double r = std::isfinite(a.response) ? a.response : 0.004;
    Require(c >= 0 && t >= 0 && r >= 0, "--compute, --transmit, --response: must be >= 0 s");
    o.latency_s = c + t + r;
  }
  o.projection = ForParameter("projection", [&] { return control::ParseReduction(a.projection); });
  o.mode = a.images ? sim::Mode::kImages : sim::Mode::kFast;
  o.robot.ideal = a.robot == "ideal";
  o.robot.response = sim::ParseRobotResponse(a.robot_response);
  const bool second = o.robot.response == sim::RobotResponse::kSecondOrder;
  Require(!a.time_constant_given || !second,
          "--robot-time-constant: belongs to --robot-response first-order (second-order: "
          "--robot-bandwidth, --robot-damping)");
  Require(!(a.bandwidth_given || a.damping_given) || second,
          "--robot-bandwidth, --robot-damping: belong to --robot-response second-order");
  o.robot.feedforward = a.robot_feedforward == "on";
  Require(o.robot.feedforward || !second,
          "--robot-feedforward off: belongs to --robot-response first-order");
  nlohmann::json loop_json;
  if (!a.loop.empty()) {
    stability::SampledOptions gains;
    gains.gain = o.gain;
    gains.integral_gain = o.integral_gain;
    const LoopArg l = ReadLoopArg(a.loop, gains, o.robot);
    o.rate_hz = l.timing.rate_hz;
    o.latency_s = l.timing.latency_s;
    o.robot = l.timing.robot;
    loop_json = identify::LoopUsedJson(a.loop, l.loop, l.timing, /*simulated=*/true);
  }
  if (a.task == "square") {
    const sim::Task defaults = sim::SquareTask();
    o.task = sim::SquareTask(
        a.square_side, a.image_speed_given ? o.task.image_speed_px_s : defaults.image_speed_px_s,
        a.dwell_given ? o.task.dwell_s : defaults.dwell_s);
  }
  const std::vector<double> gains = ParseDoubleList(a.camera_gain, "--camera-gain", 2);
  const std::vector<double> offsets = ParseDoubleList(a.brightness, "--brightness", 2);
  for (int i = 0; i < 2; ++i) {
    o.imaging[i].gain = gains[i];
    o.imaging[i].brightness = offsets[i];
    o.imaging[i].blur_sigma_px = a.blur;
    o.imaging[i].noise_sigma_dn = a.noise_dn;
  }
  if (a.images) {
    for (const geometry::Rig* rig : {&est, static_cast<const geometry::Rig*>(&truth)}) {
      for (const geometry::Camera& c : rig->cameras) {
        Require(c.width > 0 && c.height > 0,
                "--images: camera '" + c.name + "' has no image_size in its rig file");
      }
    }
  }
  for (const std::string& f : a.faults) o.faults.push_back(sim::ParseFault(f));
  o.Check();
  CheckOutputPaths({a.out.csv, a.out.png, a.out.json});
  o.record = !a.out.csv.empty() || !a.out.png.empty();
  o.progress = !a.quiet;
  const Eigen::Vector3d goal(g[0], g[1], g[2]);
  const sim::ServoSummary r = sim::RunServo(truth, est, Eigen::Vector3d(s[0], s[1], s[2]), goal, o);
  if (!a.out.Any()) {
    std::printf("servo (%s mode): %s after %.2f s; final error %.3g mm, overshoot %.3g mm%s%s\n",
                a.images ? "image" : "fast",
                r.converged  ? "converged"
                : r.diverged ? "diverged"
                             : "not converged",
                std::max<int64_t>(0, r.steps - 1) / o.rate_hz, 1000 * r.final_position_error_m,
                1000 * r.overshoot_m, r.oscillating ? ", oscillating" : "",
                r.track_losses > 0
                    ? (", " + std::to_string(r.track_losses) + " track losses").c_str()
                    : "");
    return;
  }
  PendingOutputs files;
  if (!a.out.csv.empty()) files.Add(a.out.csv, TrajectoryCsv(r));
  if (!a.out.png.empty()) {
    report::ServoFigureOptions fo;
    std::string gain;
    io::AppendNumber(&gain, o.gain);
    fo.title = std::string(a.images ? "Servo (images)" : "Servo (fast)") + ", gain " + gain;
    files.Add(a.out.png, report::RenderServoFigure({{"robot point", &r}}, fo));
  }
  if (!a.out.json.empty()) {
    nlohmann::json j = report::ServoJson(r, o);
    if (!loop_json.is_null()) j["loop"] = loop_json;
    files.Add(a.out.json, j.dump(2) + "\n");
  }
  files.WriteAll();
}

}  // namespace

void RegisterServo(CLI::App* app) {
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app->add_subcommand(
      "servo",
      "Run the servo loop on a simulated rig. The true rig (--true, or the estimate changed\n"
      "by --perturb) makes the measurements, the controller (eq. 10 with a reduction, P or\n"
      "PI, triangulation or the eq. 17 observer) uses --estimate, and the robot (its own\n"
      "140 Hz servo with limits, or ideal) gets each command --latency s after its image.\n"
      "The target disk's corner A is at --goal; the robot's disk corner starts at --start.\n"
      "Fast mode: exact projection plus --noise-px. --images: both cameras render 8-bit\n"
      "images of the two floppy disks and corner trackers follow the features.\n"
      "Faults (repeatable --fault): move@T:SPEC (true rig perturbed at T, SPEC as for\n"
      "--perturb), drop@T+D[:P] (frames lost), lose@T+D:CAM (robot feature lost in a\n"
      "camera), spike@T+D:EXTRA (extra latency). Without output flags a one-line summary\n"
      "is printed.");
  cmd->add_option("--true", a->truth, "true rig (vergence.rig/1 or another tool's rig file)");
  cmd->add_option("--estimate", a->estimate, "the controller's rig")->required();
  cmd->add_option("--perturb", a->perturb, PerturbHelp());
  cmd->add_option("--cameras", a->cameras, "pick two cameras A,B of a larger rig");
  cmd->add_option("--start", a->start, "robot point at the start x,y,z (m)")->required();
  cmd->add_option("--goal", a->goal, "target corner A x,y,z (m)")->required();
  cmd->add_option("--gain", a->opt.gain, "proportional gain k1 (1/s, default 1)");
  cmd->add_option("--integral-gain", a->opt.integral_gain, "integral gain k2 (1/s^2, default 0)");
  cmd->add_option_function<double>(
      "--observer-gain",
      [a](double k3) {
        a->opt.observer = true;
        a->opt.observer_gain = k3;
      },
      "estimate the robot point with the eq. 17 observer of gain k3 (default: triangulate)");
  Choices(cmd->add_option("--projection", a->projection,
                          "drop1..drop4, position, full (default drop4)"),
          control::ReductionNames());
  cmd->add_option("--rate", a->opt.rate_hz, "vision + control rate (Hz, default 18.5)");
  CLI::Option* latency = cmd->add_option(
      "--latency", a->opt.latency_s, "image to robot latency (s, default 0.063 = 54 + 5 + 4 ms)");
  for (auto [flag, var, what] :
       {std::tuple{"--compute", &a->compute, "latency part: computing (s, default 0.054)"},
        std::tuple{"--transmit", &a->transmit, "latency part: transmitting (s, default 0.005)"},
        std::tuple{"--response", &a->response, "latency part: robot response (s, 0.004)"}}) {
    cmd->add_option(flag, *var, what)->excludes(latency);
  }
  cmd->add_option("--jitter", a->opt.jitter_s, "extra latency, uniform in [0, S] (default 0)");
  cmd->add_option("--duration", a->opt.duration_s, "simulated time (s, default 10)");
  Choices(
      cmd->add_option("--robot", a->robot, "servo (140 Hz inner servo, limits; default) or ideal"),
      {"servo", "ideal"});
  cmd->add_option("--max-speed", a->opt.robot.max_speed_m_s, "robot speed limit (m/s, 0.5)");
  cmd->add_option("--max-accel", a->opt.robot.max_accel_m_s2, "robot accel limit (m/s^2, 5)");
  cmd->add_option("--servo-rate", a->opt.robot.servo_rate_hz,
                  "the robot's inner servo rate (Hz, default 140, the paper's)");
  Choices(cmd->add_option("--robot-response", a->robot_response,
                          "the inner servo's response to its set point: first-order (default) or "
                          "second-order"),
          {"first-order", "second-order"});
  // Each response option records that it was given (it belongs to one response).
  for (auto [flag, var, given, what] :
       {std::tuple{"--robot-time-constant", &a->opt.robot.time_constant_s, &a->time_constant_given,
                   "first-order response: its time constant (s, 0.01)"},
        std::tuple{"--robot-bandwidth", &a->opt.robot.natural_frequency_hz, &a->bandwidth_given,
                   "second-order response: natural frequency (Hz, default 10, at most "
                   "--servo-rate / 4)"},
        std::tuple{"--robot-damping", &a->opt.robot.damping, &a->damping_given,
                   "second-order response: damping ratio (default 1; below 1 it rings)"}}) {
    cmd->add_option_function<double>(
        flag,
        [var = var, given = given](double v) {  // copies: clang 14 cannot capture bindings
          *var = v;
          *given = true;
        },
        what);
  }
  Choices(cmd->add_option("--robot-feedforward", a->robot_feedforward,
                          "first-order response: on (default) adds the command to the velocity, "
                          "v = u + (s - p) / tau; off leaves a lag, v = (s - p) / tau"),
          {"on", "off"});
  CLI::Option* loop = cmd->add_option(
      "--loop", a->loop,
      "the loop identified from a recorded run (vergence.loop/1 of identify-loop): its period, "
      "delay and robot response instead of --rate, --latency and the robot's options");
  for (const char* flag : {"--rate", "--latency", "--compute", "--transmit", "--response",
                           "--robot", "--servo-rate", "--robot-response", "--robot-time-constant",
                           "--robot-bandwidth", "--robot-damping", "--robot-feedforward"}) {
    loop->excludes(flag);
  }
  cmd->add_option("--robot-integral-gain", a->opt.robot.integral_gain,
                  "the inner servo's integral gain on its position error (1/s, default 0)");
  Choices(cmd->add_option("--task", a->task, "point (default) or square (the paper's square task)"),
          {"point", "square"});
  cmd->add_option_function<double>(
      "--image-speed",
      [a](double v) {
        a->opt.task.image_speed_px_s = v;
        a->image_speed_given = true;
      },
      "move the set point along straight image lines at this speed (px/s; default 0 = jump, "
      "square: 20)");
  cmd->add_option_function<double>(
      "--dwell",
      [a](double v) {
        a->opt.task.dwell_s = v;
        a->dwell_given = true;
      },
      "hold each reached set point (s; square: 0.5)");
  cmd->add_option("--square-side", a->square_side, "square task side (m, default 1.75 in)");
  cmd->add_flag("--images", a->images, "render images and track corners (default: fast mode)");
  cmd->add_option("--noise-px", a->opt.noise_px, "fast mode: pixel noise sigma (default 0)");
  cmd->add_option("--noise-dn", a->noise_dn, "images: sensor noise sigma (DN, default 1.5)");
  cmd->add_option("--blur", a->blur, "images: optics blur sigma (px, default 0.7)");
  cmd->add_option("--camera-gain", a->camera_gain, "images: gain of camera 1,2 (default 1,1)");
  cmd->add_option("--brightness", a->brightness, "images: offset of camera 1,2 (DN, 0,0)");
  cmd->add_option("--fault", a->faults, "a fault, KIND@T[+D][:ARGS] (repeatable; see above)");
  cmd->add_option("--seed", a->opt.seed, "noise seed (default 1)");
  cmd->add_option("--tolerance", a->opt.converge_tol_m,
                  "converged: within this distance of the set point until the end (m, 0.001)");
  AddOutputFlags(cmd, &a->out);
  AddQuietFlag(cmd, &a->quiet);
  cmd->get_option("--csv")->description(
      "write the trajectory CSV (t, true and estimated robot point, set point, image errors, "
      "commands)");
  cmd->get_option("--png")->description("write the path (top and side views) and error figure");
  cmd->callback([a] { Run(*a); });
}

}  // namespace vergence::cli
