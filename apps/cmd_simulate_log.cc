// vergence simulate-log: a synthetic vergence.motions/1 log with ground truth (docs/method.md,
// "Simulated logs"); with --board, the rendered images of a board on the tool ("Simulated board
// recordings").
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli_common.h"
#include "commands.h"
#include "vergence/board/board_json.h"
#include "vergence/calibration/board_simulate.h"
#include "vergence/calibration/half_turn.h"
#include "vergence/calibration/simulate.h"
#include "vergence/imaging/image_file.h"
#include "vergence/io/csv.h"
#include "vergence/io/motions_csv.h"
#include "vergence/io/rig_json.h"
#include "vergence/io/trajectory_csv.h"
#include "vergence/recording/import_folder.h"
#include "vergence/util/error.h"

namespace vergence::cli {
namespace {

struct SimulateArgs {
  std::string truth, box, plan, outliers, tool_offset, output, nominal_out, trajectory;
  std::string nominal_error = "3,0.03";
  int samples = 300;
  double noise_px = 0.3, drop = 0.0, max_tilt_deg = 30.0;
  double sample_period = 0.054, trajectory_rate = 0.0, speed = 0.0, time_offset = 0.0;
  bool orientations = false;
  uint64_t seed = 1;
  // --board: the rendered board recording.
  std::string board, occluder;
  calibration::BoardSimulateOptions board_options;
  // Which of the pixel options were given (refused with --board, which renders images).
  std::vector<CLI::Option*> pixel_options, image_options;
};

// The board's pose on the tool: the true rig's "board_in_tool" (as calibrate --board writes
// it) when it has one, else the tool's axes with the board's centre at `centre_in_tool`.
Eigen::Isometry3d BoardInTool(const io::RigFile& truth, const board::Board& b,
                              const Eigen::Vector3d& centre_in_tool) {
  if (const auto T = calibration::ReadBoardInTool(truth.document, truth.path)) return *T;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = centre_in_tool - Eigen::Vector3d(b.width / 2, b.height / 2, 0);
  return T;
}

// The cameras' intrinsics as an import's intrinsics.json holds them (what a camera driver's
// CameraInfo would give): the true rig's name, image_size, K and distortion of each camera.
nlohmann::json TrueIntrinsics(const geometry::Rig& truth) {
  geometry::Rig intrinsics = truth;
  for (geometry::Camera& c : intrinsics.cameras) c.has_extrinsics = false;
  nlohmann::json cams = io::RigToJson(intrinsics)["cameras"];
  for (nlohmann::json& c : cams) {
    for (auto it = c.begin(); it != c.end();) {
      const std::string& k = it.key();
      it = (k == "name" || k == "image_size" || k == "K" || k == "distortion") ? std::next(it)
                                                                               : c.erase(it);
    }
  }
  return cams;
}

// The board recording: every camera's image of the board at every pose, written at -o as an
// imported recording (recording/import_folder.h: motions.csv with the poses, images.csv,
// images/CAMERA/NNNNNN.png, robot.csv, intrinsics.json, import.json), which track-markers
// --recording reads.
void RunBoard(const SimulateArgs& a, const io::RigFile& truth, calibration::SimulateOptions o) {
  for (CLI::Option* opt : a.pixel_options) {
    Require(opt->count() == 0, opt->get_name() +
                                   " changes simulated pixels: with --board the images are "
                                   "rendered (use --image-noise-dn, --blur-px, --occluder)");
  }
  Require(a.output != "-", "-o: with --board, the recording folder (not standard output)");
  const board::Board b = board::ReadBoard(a.board);
  calibration::BoardSimulateOptions bo = a.board_options;
  bo.poses = o;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  if (!a.tool_offset.empty()) {
    const std::vector<double> t = ParseDoubleList(a.tool_offset, "--tool-offset", 3);
    centre = Eigen::Vector3d(t[0], t[1], t[2]);
  }
  bo.board_in_tool = BoardInTool(truth, b, centre);
  if (!a.occluder.empty()) bo.occluder = calibration::ParseBox(a.occluder, "--occluder");
  const calibration::BoardPoses rec = calibration::SimulateBoardPoses(truth.rig, b, bo);
  recording::FolderRecording folder;
  folder.input = a.board;
  folder.kind = "simulate-log";
  folder.robot_source = "simulate-log";
  folder.source = "simulated by vergence simulate-log: board " + a.board +
                  " on the tool, true rig " + a.truth + ", seed " + std::to_string(a.seed) +
                  ", blur " + std::to_string(bo.imaging.blur_sigma_px) + " px, noise " +
                  std::to_string(bo.imaging.noise_sigma_dn) + " DN, occluder " +
                  (a.occluder.empty() ? "none" : a.occluder);
  for (const geometry::Camera& c : truth.rig.cameras) folder.cameras.push_back(c.name);
  folder.intrinsics = TrueIntrinsics(truth.rig);
  for (const io::MotionSample& s : rec.poses.log.samples) {
    folder.rows.push_back({std::llround(s.t * 1e9), {s.position, s.orientation}});
  }
  const nlohmann::json report =
      recording::WriteFolderRecording(a.output, folder, [&](int k, int c, std::string* ext) {
        *ext = "png";
        return imaging::EncodePng(
            calibration::RenderBoardView(truth.rig.cameras[c], b, rec.world_from_board[k], bo,
                                         calibration::BoardViewSeed(a.seed, k, c)));
      });
  std::printf(
      "wrote the recording %s: %d poses, %d cameras, %d images (track-markers --recording %s)\n",
      a.output.c_str(), report["rows"].get<int>(), static_cast<int>(folder.cameras.size()),
      report["images_kept"].get<int>(), a.output.c_str());
}

void Run(const SimulateArgs& a) {
  Require(a.box.empty() || a.plan.empty(), "give at most one of --box and --plan");
  if (a.board.empty()) {
    for (CLI::Option* opt : a.image_options) {
      Require(opt->count() == 0, opt->get_name() + " needs --board (rendered board images)");
    }
  }
  // With --board, -o is the recording folder (it may hold a previous one: import_folder.h).
  CheckOutputPaths({a.board.empty() ? a.output : std::string(), a.nominal_out, a.trajectory});
  Require(a.trajectory.empty() == (a.trajectory_rate == 0), Parameter{"trajectory"},
          "the robot trajectory (--trajectory FILE) and its rate (--trajectory-rate HZ) go "
          "together");
  const std::vector<double> nominal_error = ParseDoubleList(a.nominal_error, "--nominal-error", 2);
  const io::RigFile truth = ReadRigArg(a.truth);
  calibration::SimulateOptions o;
  o.samples = a.samples;
  if (!a.box.empty()) {
    const calibration::Box box = calibration::ParseBox(a.box);
    o.box_min = box.min;
    o.box_max = box.max;
  }
  io::MotionLog plan;
  if (!a.plan.empty()) {
    io::MotionReadOptions ro;
    ro.require_pixels = false;
    plan = io::ReadMotions(a.plan, ro);
    o.plan = &plan;
  }
  o.noise_px = a.noise_px;
  if (!a.outliers.empty()) {
    const std::vector<std::string> p = Split(a.outliers, ':');
    Require(p.size() == 3, "--outliers: expected FRACTION:MIN_PX:MAX_PX, got '" + a.outliers + "'");
    o.outlier_fraction = ParseDouble(p[0], "--outliers FRACTION");
    o.outlier_min_px = ParseDouble(p[1], "--outliers MIN_PX");
    o.outlier_max_px = ParseDouble(p[2], "--outliers MAX_PX");
  }
  o.drop_fraction = a.drop;
  o.orientations = a.orientations;
  if (!a.tool_offset.empty()) {
    const std::vector<double> t = ParseDoubleList(a.tool_offset, "--tool-offset", 3);
    o.tool_offset = Eigen::Vector3d(t[0], t[1], t[2]);
    Require(a.orientations || !a.board.empty() || (o.plan && plan.has_orientations),
            "--tool-offset needs --orientations (without them the logged point is the tracked "
            "point)");
  }
  o.max_tilt_deg = a.max_tilt_deg;
  o.sample_period_s = a.sample_period;
  o.trajectory_rate_hz = a.trajectory_rate;
  o.speed_m_s = a.speed;
  o.time_offset_s = a.time_offset;
  o.seed = a.seed;
  if (!a.board.empty()) {
    Require(a.nominal_out.empty(), "--nominal-out: not with --board");
    Require(a.trajectory.empty(), "--trajectory: not with --board (the board's poses are still)");
    RunBoard(a, truth, o);
    return;
  }
  const calibration::SimulatedLog sim = calibration::SimulateLog(truth.rig, o);
  int observed = 0, glitches = 0;
  for (size_t s = 0; s < sim.log.samples.size(); ++s) {
    for (int i = 0; i < sim.log.num_cameras; ++i) {
      observed += sim.log.samples[s].pixels[i].has_value();
      glitches += sim.glitch[s][i];
    }
  }
  const std::vector<std::string> comments = {
      std::string(io::kMotionsFormat) + ": simulated by vergence simulate-log, true rig " +
          a.truth + ", seed " + std::to_string(a.seed),
      "noise " + std::to_string(o.noise_px) + " px, glitches " + std::to_string(glitches) +
          ", tool offset " + (a.tool_offset.empty() ? "none" : a.tool_offset)};
  PendingOutputs files;
  files.Add(a.output, io::MotionsToCsv(sim.log, comments));
  if (!a.trajectory.empty()) files.Add(a.trajectory, io::TrajectoryToCsv(sim.trajectory));
  if (!a.nominal_out.empty()) {
    // A nominal rig for calibration: the truth with every camera turned and moved at random.
    nlohmann::json doc = io::RigToJson(
        calibration::PerturbRigRandomly(truth.rig, nominal_error[0], nominal_error[1], a.seed + 1),
        &truth.document);
    doc["description"] =
        "nominal rig: " + a.truth + " with each camera turned by " +
        a.nominal_error.substr(0, a.nominal_error.find(',')) + " deg and moved by " +
        a.nominal_error.substr(a.nominal_error.find(',') + 1) +
        " m in random directions (simulate-log seed " + std::to_string(a.seed) + ")";
    files.Add(a.nominal_out, doc.dump(1) + "\n");
  }
  files.WriteAll();
  if (a.output != "-") {
    std::printf("wrote %s: %zu samples, %d cameras, %d observations (%d glitches)\n",
                a.output.c_str(), sim.log.samples.size(), sim.log.num_cameras, observed, glitches);
  }
}

}  // namespace

void RegisterSimulateLog(CLI::App* app) {
  auto a = std::make_shared<SimulateArgs>();
  CLI::App* cmd = app->add_subcommand(
      "simulate-log",
      "Simulate a vergence.motions/1 log from a true rig: tracked points uniform in --box (or\n"
      "the positions of --plan), pixel noise, gross glitches, dropped observations, optional\n"
      "tool orientations with the tracked point offset from the flange; with --board, a recording\n"
      "folder of a board's rendered images (track-markers --recording). Deterministic per seed.");
  cmd->add_option("--true", a->truth, "true rig (vergence.rig/1 or another tool's rig file)")
      ->required();
  cmd->add_option("--samples", a->samples, "number of samples (default 300)");
  cmd->add_option("--box", a->box,
                  "workspace x=A:B,y=C:D,z=E:F in metres (default: the 24 cm cube at the origin)");
  cmd->add_option("--plan", a->plan, "CSV with x,y,z[,qw,qx,qy,qz] tool positions to use instead");
  a->pixel_options.push_back(
      cmd->add_option("--noise-px", a->noise_px, "pixel noise sigma per coordinate (default 0.3)"));
  a->pixel_options.push_back(
      cmd->add_option("--outliers", a->outliers,
                      "FRACTION:MIN_PX:MAX_PX gross tracking glitches (e.g. 0.05:15:40)"));
  a->pixel_options.push_back(
      cmd->add_option("--drop", a->drop, "fraction of observations left out (default 0)"));
  cmd->add_flag("--orientations", a->orientations, "log tool orientations qw,qx,qy,qz");
  cmd->add_option("--tool-offset", a->tool_offset,
                  "x,y,z tracked point in the tool frame (metres; with --orientations); with "
                  "--board, the board's centre");
  cmd->add_option("--max-tilt", a->max_tilt_deg, "largest tool tilt in degrees (default 30)");
  cmd->add_option("--nominal-out", a->nominal_out,
                  "also write a nominal rig: the true rig perturbed by --nominal-error");
  cmd->add_option("--nominal-error", a->nominal_error,
                  "DEG,M rotation and centre error of --nominal-out (default 3,0.03)");
  cmd->add_option("--board", a->board,
                  "render a board (vergence.board/1, from vergence board) on the tool in every "
                  "camera at every pose, instead of simulated pixels, into the recording folder -o "
                  "(as import-recording writes it, for track-markers --recording); poses as "
                  "above with orientations, the board's centre in --box, its front towards the "
                  "cameras; its pose on the tool: the true rig's board_in_tool, else the tool's "
                  "axes with its centre at --tool-offset");
  auto image_option = [&](CLI::Option* opt) { a->image_options.push_back(opt); };
  image_option(cmd->add_option("--blur-px", a->board_options.imaging.blur_sigma_px,
                               "with --board: Gaussian optics blur sigma in pixels (default 0.7; "
                               "0 = none)"));
  image_option(cmd->add_option("--image-noise-dn", a->board_options.imaging.noise_sigma_dn,
                               "with --board: sensor noise sigma in grey levels of 0..255 "
                               "(default 1.5; 0 = none)"));
  image_option(cmd->add_option(
      "--occluder", a->occluder,
      "with --board: a dark box fixed to the board that hides part of it, x=A:B,y=C:D,z=E:F in "
      "the board frame (metres; z > 0 in front of the board, e.g. a clamp or gripper finger)"));
  image_option(cmd->add_option("--board-spin", a->board_options.board_spin,
                               "with --board: turn the board about its normal by up to this "
                               "many degrees (uniform, default 0; 180: any in-plane angle)"));
  image_option(cmd->add_option("--supersample", a->board_options.supersample,
                               "with --board: S x S samples in a pixel across the board's edges "
                               "(anti-aliasing, default 8)"));
  cmd->add_option("--sample-period", a->sample_period,
                  "seconds between samples, the t column (default 0.054)");
  cmd->add_option("--trajectory", a->trajectory,
                  "also write the robot's tool trajectory (robot.csv: t,x,y,z,qw,qx,qy,qz) at "
                  "--trajectory-rate; the log is then recorded while the robot moves");
  cmd->add_option("--trajectory-rate", a->trajectory_rate, "rate of --trajectory in Hz (e.g. 250)");
  cmd->add_option("--speed", a->speed,
                  "with --trajectory: mean speed of the tracked point in m/s along a smooth "
                  "curve filling --box (continuous motion); 0 (default): stop-and-go, the robot "
                  "still at every image");
  cmd->add_option("--time-offset", a->time_offset,
                  "with --trajectory: clock offset delta in seconds, the image stamped t sees the "
                  "tool at the robot's t + delta (default 0)");
  cmd->add_option("--seed", a->seed, "random seed (std::mt19937_64)")->required();
  cmd->add_option("-o,--output", a->output,
                  "output log (CSV; '-' for standard output); with --board, the recording folder")
      ->required();
  cmd->callback([a] { Run(*a); });
}

}  // namespace vergence::cli
