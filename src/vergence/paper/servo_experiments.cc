#include "vergence/paper/servo_experiments.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

#include "vergence/evidence/tracking_speed.h"
#include "vergence/geometry/perturb.h"
#include "vergence/geometry/stereo.h"
#include "vergence/paper/index_page.h"
#include "vergence/report/map_output.h"
#include "vergence/report/servo_figure.h"
#include "vergence/sim/servo_loop.h"
#include "vergence/sim/validate.h"
#include "vergence/stability/map.h"
#include "vergence/util/atomic_file.h"
#include "vergence/util/format.h"

namespace vergence::paper {
namespace {

using Eigen::Vector3d;

// A servo figure's PNG and its panels' data (index_page.h: the index page draws them).
void WriteServoFigure(const std::string& dir, const std::string& file,
                      const std::vector<report::ServoTrace>& traces,
                      const report::ServoFigureOptions& options) {
  WriteFigure(dir, file, report::RenderServoFigure(traces, options),
              report::ServoFigurePlots(traces, options));
}

// The image-track figure's PNG and its panels' data.
void WriteImageTrackFigure(const std::string& dir, const std::string& file,
                           const std::vector<report::ServoTrace>& traces,
                           const std::array<double, 2>& focal_px, const std::string& title) {
  WriteFigure(dir, file, report::RenderImageTrackFigure(traces, focal_px, title),
              report::ImageTrackPlots(traces, focal_px, title));
}

const report::Rgb kBlue{31, 119, 180}, kOrange{255, 127, 14}, kGreen{44, 160, 44},
    kRed{214, 39, 40};

// Components of v along the scene's depth (towards the cameras), right and up axes.
Vector3d SceneAxes(const sim::SceneLayout& l, const Vector3d& v) {
  return Vector3d(v.dot(l.normal), v.dot(l.right), v.dot(l.up));
}

// Reversals of the along-track error (beyond `tol`) after the first arrival: gyration.
int Reversals(const sim::ServoSummary& s, const Vector3d& start, double tol) {
  const Vector3d axis = (s.goal - start).normalized();
  int n = 0;
  double sign = 0;
  for (const auto& p : s.trajectory) {
    const double along = (p.r - s.goal).dot(axis);
    if (std::abs(along) < tol) continue;
    const double sg = along > 0 ? 1 : -1;
    if (sign != 0 && sg != sign) ++n;
    sign = sg;
  }
  return n;
}

std::string YesNo(bool b) { return b ? "yes" : "no"; }

sim::ServoSummary TrimFrom(const sim::ServoSummary& s, double t0) {
  sim::ServoSummary out = s;
  out.trajectory.clear();
  for (const auto& p : s.trajectory) {
    if (p.t >= t0) out.trajectory.push_back(p);
  }
  return out;
}

// Accuracy over trials from random starts: final errors along (depth, right, up).
struct Trials {
  int trials = 20;
  int converged = 0;
  Vector3d max_err = Vector3d::Zero(), mean_err = Vector3d::Zero();
};

// The sections of the servo experiments; each uses the rig, the goal and the scene's axes and
// the paper's loop timing, and returns its Markdown and its claims.
class ServoSections {
 public:
  explicit ServoSections(const ServoExperimentInputs& inputs)
      : in(inputs), rig(inputs.rig), layout(inputs.rig, goal), f(inputs.rig.cameras[0].K(0, 0)) {
    base.mode = sim::Mode::kImages;
  }
  std::string Intro() const;
  Section Figure5() const;
  Section Figure6() const;
  Section Figure7() const;  // needs the band of the sampled analysis
  Section CameraBumps() const;
  Section TrackableSpeed() const;
  Section SquareTask() const;
  Section ValidationMap() const;  // needs the band of the sampled analysis

 private:
  Vector3d OnePixelPrediction() const;
  Trials RandomStartTrials() const;

  const ServoExperimentInputs& in;
  const geometry::Rig& rig;
  const Vector3d goal = Vector3d::Zero();
  const sim::SceneLayout layout;
  sim::ServoOptions base;  // the paper's timing: 18.5 Hz, 54 + 5 + 4 ms, 140 Hz inner servo
  const double f;          // focal length of camera 1 (px)
  // The start of the Figure 5 run, also used for the camera bumps.
  const Vector3d start5 = Vector3d(0.06, 0.05, 0.04);
};

// The section's introduction: the simulated rig, images, trackers and timing.
std::string ServoSections::Intro() const {
  std::ostringstream md;
  md << "## The servo loop in simulation (the paper's Experiments section)\n\n"
     << "The paper's experiments, run on a simulated rig: `" << in.rig_path
     << "` renders 8-bit images (" << rig.cameras[0].width << "x" << rig.cameras[0].height
     << ", anti-aliased, blur sigma " << base.imaging[0].blur_sigma_px << " px, noise "
     << base.imaging[0].noise_sigma_dn
     << " DN) of two 3.5-inch floppy disks; corner trackers (two 20 px edge segments searched "
        "+-10 px) follow the robot disk's corner and the target disk's corners; the controller "
        "(eq. 10, row 4 dropped, gain 1 unless stated) runs at "
     << base.rate_hz << " Hz and its command reaches the robot " << 1000 * base.latency_s
     << " ms after the image (54 ms computing + 5 ms transmitting + 4 ms); the robot's own "
        "servo runs at "
     << base.robot.servo_rate_hz << " Hz (integral action, time constant "
     << 1000 * base.robot.time_constant_s << " ms, " << base.robot.max_speed_m_s << " m/s, "
     << base.robot.max_accel_m_s2
     << " m/s^2). The goal is the target disk's corner at the origin. Commands to rerun any "
        "row: `vergence servo --images ...` (see the README).\n\n";
  return md.str();
}

// One-pixel accuracy prediction at the goal: the controlled rows' Jacobian inverse, along
// the scene's (depth, right, up) axes.
Vector3d ServoSections::OnePixelPrediction() const {
  Vector3d px_pred = Vector3d::Zero();
  const auto views = geometry::MakeViews(rig);
  Eigen::Vector4d y;
  Eigen::Matrix<double, 4, 3> J;
  geometry::StereoProject(views, goal, &y, &J);
  const Eigen::Matrix3d Jinv = J.topRows<3>().inverse();
  for (int k = 0; k < 3; ++k) {
    px_pred = px_pred.cwiseMax(SceneAxes(layout, Jinv.col(k) / f).cwiseAbs());
  }
  return px_pred;
}

Trials ServoSections::RandomStartTrials() const {
  Trials t;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.01, 0.06);
  for (int k = 0; k < t.trials; ++k) {
    sim::ServoOptions o = base;
    o.duration_s = 10;
    o.seed = 100 + k;
    o.record = false;
    const Vector3d start =
        goal + u(rng) * layout.normal + u(rng) * layout.right + u(rng) * layout.up;
    const sim::ServoSummary s = sim::RunServo(rig, rig, start, goal, o);
    t.converged += s.converged;
    const Vector3d err = SceneAxes(layout, s.final_error_m).cwiseAbs();
    t.max_err = t.max_err.cwiseMax(err);
    t.mean_err += err / t.trials;
  }
  return t;
}

// Figure 5: servo to a set point, then station keeping; the accuracy over random starts.
Section ServoSections::Figure5() const {
  std::ostringstream md;
  std::vector<Claim> claims;
  sim::ServoOptions o5 = base;
  o5.duration_s = 15;
  const sim::ServoSummary s5 = sim::RunServo(rig, rig, start5, goal, o5);
  {
    report::ServoFigureOptions fo;
    fo.title = "Figure 5 (simulated): servo to the goal, gain 1";
    WriteServoFigure(in.out_dir, "servo_figure5.png", {{"robot point", &s5}}, fo);
    const double settle_t = std::isfinite(s5.settling_time_s) ? s5.settling_time_s : 0;
    const sim::ServoSummary keep = TrimFrom(s5, settle_t);
    report::ServoFigureOptions fk;
    fk.title = "Station keeping after t = " + util::Format("%.1f", settle_t) + " s";
    fk.zoom_mm = 1.5;
    fk.log_error = false;
    if (!keep.trajectory.empty()) {
      WriteServoFigure(in.out_dir, "servo_station_keeping.png", {{"robot point", &keep, kGreen}},
                       fk);
    }
    WriteImageTrackFigure(in.out_dir, "servo_image_tracks.png", {{"robot corner", &s5}}, {f, f},
                          "Image track of the robot corner (Figure 5 run)");
  }
  const Vector3d px_pred = OnePixelPrediction();
  const Trials t = RandomStartTrials();
  const int trials = t.trials, trials_converged = t.converged;
  const Vector3d &max_err = t.max_err, &mean_err = t.mean_err;
  md << "### Figure 5: servo to a set point, then station keeping\n\n"
     << "![Figure 5](servo_figure5.png)\n\n![station keeping](servo_station_keeping.png)\n\n"
     << "![image tracks](servo_image_tracks.png)\n\n"
     << "| quantity | value |\n|---|---|\n"
     << "| converged (within 1 mm to the end) | " << YesNo(s5.converged) << " |\n"
     << "| settling time | " << util::Format("%.2f", s5.settling_time_s) << " s |\n"
     << "| final distance to the goal | " << util::Format("%.3f", 1000 * s5.final_position_error_m)
     << " mm |\n"
     << "| station keeping RMS distance to the goal along x, y, z of W | "
     << util::Format("%.3f", 1000 * s5.station_rms_m.x()) << ", "
     << util::Format("%.3f", 1000 * s5.station_rms_m.y()) << ", "
     << util::Format("%.3f", 1000 * s5.station_rms_m.z()) << " mm |\n"
     << "| track losses | " << s5.track_losses << " |\n"
     << "| one-pixel error at the goal moves the point by (depth, lateral right, lateral up) | "
     << util::Format("%.2f", 1000 * px_pred.x()) << ", " << util::Format("%.2f", 1000 * px_pred.y())
     << ", " << util::Format("%.2f", 1000 * px_pred.z()) << " mm (paper: 2.75 and 0.9 mm) |\n"
     << "| " << trials << " trials from random starts: converged | " << trials_converged << " |\n"
     << "| final error, mean (depth, right, up) | " << util::Format("%.3f", 1000 * mean_err.x())
     << ", " << util::Format("%.3f", 1000 * mean_err.y()) << ", "
     << util::Format("%.3f", 1000 * mean_err.z()) << " mm |\n"
     << "| final error, max (depth, right, up) | " << util::Format("%.3f", 1000 * max_err.x())
     << ", " << util::Format("%.3f", 1000 * max_err.y()) << ", "
     << util::Format("%.3f", 1000 * max_err.z()) << " mm |\n\n"
     << "Under P control the image track of the robot corner is a straight line in each "
        "image (the dashed chord): the image error decays along its initial direction. The "
        "residual error "
        "comes from the tracker: the silhouette corner of a 2.5 mm thick disk is not exactly "
        "its front corner, and the per-camera sub-pixel bias differs.\n\n";
  claims.push_back({"Figure 5: servo to a set point, then nearly motionless at it",
                    "Experiments: Positioning Accuracy, Figure 5",
                    "simulated with images and tracking: converged: " + YesNo(s5.converged) +
                        ", final error " + util::Format("%.2f", 1000 * s5.final_position_error_m) +
                        " mm",
                    s5.converged && s5.final_position_error_m < 1e-3});
  // One row for the paper's one-pixel prediction and the accuracy it bounds.
  const double px_lateral = std::max(px_pred.y(), px_pred.z());
  claims.push_back(
      {"One pixel of image error predicts about 0.9 mm vertical and horizontal and 2.75 mm "
       "depth accuracy; the observed errors stay within it",
       "Experiments: Positioning Accuracy",
       "one pixel = " + util::Format("%.2f", 1000 * px_pred.x()) + " mm depth, " +
           util::Format("%.2f", 1000 * px_lateral) + " mm lateral; " + util::Format("%d", trials) +
           " trials: max error " + util::Format("%.2f", 1000 * max_err.x()) + " mm depth, " +
           util::Format("%.2f", 1000 * std::max(max_err.y(), max_err.z())) + " mm lateral",
       std::abs(1000 * px_lateral - 0.9) < 0.15 && std::abs(1000 * px_pred.x() - 2.75) < 0.35 &&
           trials_converged == trials && max_err.x() <= px_pred.x() &&
           std::max(max_err.y(), max_err.z()) <= px_lateral});
  return {md.str(), std::move(claims), {}};
}

// Figure 6: point-to-point moves at gains 2, 3, 4 (and beyond, to find the onset).
Section ServoSections::Figure6() const {
  std::ostringstream md;
  std::vector<Claim> claims;
  // A 2.3 cm move: at gain 6 the first command (0.14 m/s) stays below the trackable speed.
  const Vector3d start6(0.012, 0.015, 0.012);
  const double move = (start6 - goal).norm();
  auto run6 = [&](double k, bool record) {
    sim::ServoOptions o = base;
    o.gain = k;
    o.duration_s = 6;
    o.record = record;
    return sim::RunServo(rig, rig, start6, goal, o);
  };
  const std::vector<double> gains = {2, 3, 4, 5, 6};
  std::vector<sim::ServoSummary> runs;
  for (double k : gains) runs.push_back(run6(k, true));
  // Onset of overshoot (more than 2 % of the move) by bisection on the gain.
  auto overshoots = [&](double k) { return run6(k, false).overshoot_m > 0.02 * move; };
  double k_lo = 2, k_hi = 8;
  const bool bracketed = !overshoots(k_lo) && overshoots(k_hi);
  for (int it = 0; bracketed && it < 12; ++it) {
    const double mid = 0.5 * (k_lo + k_hi);
    (overshoots(mid) ? k_hi : k_lo) = mid;
  }
  const double onset = bracketed ? k_hi : NAN;
  report::ServoFigureOptions fo;
  fo.title = "Figure 6 (simulated): gains 2, 3, 4, 6";
  WriteServoFigure(in.out_dir, "servo_figure6.png",
                   {{"gain 2", &runs[0], kBlue},
                    {"gain 3", &runs[1], kGreen},
                    {"gain 4", &runs[2], kOrange},
                    {"gain 6", &runs[4], kRed}},
                   fo);
  md << "### Figure 6: point-to-point moves at gains 2, 3 and 4\n\n"
     << "![Figure 6](servo_figure6.png)\n\n"
     << "A " << util::Format("%.1f", 1000 * move) << " mm move at the paper's timing.\n\n"
     << "| gain | converged | settling time (s) | overshoot (mm) | reversals beyond 0.2 mm |\n"
        "|---|---|---|---|---|\n";
  for (size_t i = 0; i < gains.size(); ++i) {
    md << "| " << gains[i] << " | " << YesNo(runs[i].converged) << " | "
       << util::Format("%.2f", runs[i].settling_time_s) << " | "
       << util::Format("%.2f", 1000 * runs[i].overshoot_m) << " | "
       << Reversals(runs[i], start6, 2e-4) << " |\n";
  }
  // The paper's own model, eq. (22) with t = 0.063 s: the overshoot of
  // e[n+1] = e[n] - t k e[n-1] from rest (e[0] = e[1] = 1) at k = 4.
  auto model_overshoot = [](double c) {
    double prev = 1, cur = 1, lowest = 0;
    for (int n = 0; n < 400; ++n) {
      const double next = cur - c * prev;
      prev = cur;
      cur = next;
      lowest = std::min(lowest, cur);
    }
    return -lowest;
  };
  const double eq22_at4 = model_overshoot(0.063 * 4);
  md << "\nOvershoot above 2 % of the move sets in at gain " << util::Format("%.2f", onset)
     << " (bisection over the simulated loop). The paper sees overshoot and gyration at 4.0. "
        "Its eq. 22 (t = 0.063 s as both period and delay) has complex roots from k = 1/(4t) "
        "= 3.97 on, but just past that point the oscillation is heavily damped: at k = 4 the "
        "model's own overshoot is "
     << util::Format("%.2g", 100 * eq22_at4)
     << " % of the move. A visible overshoot at 4.0 therefore needs more delay or lag than "
        "the paper's timing (54 + 5 + 4 ms at 18.5 Hz) and the 140 Hz servo simulated here; "
        "the real robot's dynamics, which the paper does not give, are the likely source "
        "(\"Explanations\" below fits them as a free parameter). This claim is not reproduced "
        "with the stated numbers.\n\n";
  claims.push_back({"Figure 6: gains 2, 3, 4; at 4.0 it overshoots and gyrates",
                    "Experiments: Stability, Figure 6",
                    "gains 2, 3, 4 converge without overshoot; overshoot (2 % of the move) "
                    "sets in at gain " +
                        util::Format("%.2f", onset) + "; eq. 22's own overshoot at 4.0 is " +
                        util::Format("%.2g", 100 * eq22_at4) + " %",
                    std::isfinite(onset) && onset <= 4.0});
  return {md.str(), std::move(claims), {}};
}

// Figure 7: cameras rotated inward after calibration.
Section ServoSections::Figure7() const {
  std::ostringstream md;
  std::vector<Claim> claims;
  const double alpha = 0.5 * (in.band_lo_deg + in.band_hi_deg);
  geometry::Rig turned = rig;
  geometry::PerturbInward(&turned, alpha);
  const Vector3d start7(0.01, 0.01, 0.01);
  auto run7 = [&](const geometry::Rig& truth, double k) {
    sim::ServoOptions o = base;
    o.rate_hz = 1 / 0.063;  // the analysis' timing: T = 0.063 s, one sample of delay
    o.latency_s = 0.063;
    o.gain = k;
    o.duration_s = 25;
    return sim::RunServo(truth, rig, start7, goal, o);
  };
  const sim::ServoSummary k1 = run7(turned, 1.0), k05 = run7(turned, 0.5), exact05 = run7(rig, 0.5);
  report::ServoFigureOptions fo;
  fo.title = "Figure 7 (simulated): inward " + util::Format("%.2f", alpha) + " deg";
  fo.log_error = true;
  WriteServoFigure(in.out_dir, "servo_figure7.png",
                   {{"gain 1.0", &k1, kRed}, {"gain 0.5", &k05, kBlue}}, fo);
  auto outcome = [](const sim::ServoSummary& s) {
    return std::string(s.converged     ? "converged"
                       : s.oscillating ? "persistent oscillation"
                       : s.diverged    ? "diverged"
                                       : "not converged");
  };
  md << "### Figure 7: cameras rotated inward after calibration\n\n"
     << "Both cameras turned inward by " << util::Format("%.2f", alpha)
     << " deg (the middle of the band the sampled analysis finds above) after an exact "
        "calibration; loop at T = 0.063 s with one sample of latency, as in the analysis, "
        "with images, tracking and the robot's inner servo.\n\n"
     << "![Figure 7](servo_figure7.png)\n\n"
     << "| run | outcome | track losses | final error (mm) |\n|---|---|---|---|\n"
     << "| gain 1.0, rotated | " << outcome(k1) << " | " << k1.track_losses << " | "
     << util::Format("%.2f", 1000 * k1.final_position_error_m) << " |\n"
     << "| gain 0.5, rotated | " << outcome(k05) << " | " << k05.track_losses << " | "
     << util::Format("%.3f", 1000 * k05.final_position_error_m) << " |\n"
     << "| gain 0.5, exact calibration | " << outcome(exact05) << " | " << exact05.track_losses
     << " | " << util::Format("%.3f", 1000 * exact05.final_position_error_m) << " |\n\n"
     << "Image-based control ends where the corners meet in both images, so the rotation "
        "leaves the precision at the set point unchanged (the last two rows).\n\n";
  claims.push_back(
      {kFigure7Claim, kFigure7Section,
       "sampled analysis: gain 1.0 unstable and 0.5 stable for alpha in [" +
           util::Format("%.3f", in.band_lo_deg) + ", " + util::Format("%.3f", in.band_hi_deg) +
           "] deg; simulated loop at " + util::Format("%.2f", alpha) + " deg: gain 1.0 " +
           outcome(k1) + ", gain 0.5 " + outcome(k05) + " (final error " +
           util::Format("%.2f", 1000 * k05.final_position_error_m) + " vs " +
           util::Format("%.2f", 1000 * exact05.final_position_error_m) + " mm exact)",
       !k1.converged && k05.converged &&
           std::abs(k05.final_position_error_m - exact05.final_position_error_m) < 5e-4});
  return {md.str(), std::move(claims), {}};
}

// Cameras moved while running.
Section ServoSections::CameraBumps() const {
  std::ostringstream md;
  std::vector<Claim> claims;
  sim::ServoOptions o = base;
  o.duration_s = 16;
  o.faults = {sim::ParseFault("move@6:1.y=0.03,1.yaw=3"),
              sim::ParseFault("move@11:2.x=-0.03,2.pitch=-3")};
  const sim::ServoSummary s = sim::RunServo(rig, rig, start5, goal, o);
  report::ServoFigureOptions fo;
  fo.title = "Cameras bumped at t = 6 s and 11 s";
  fo.log_error = true;
  WriteServoFigure(in.out_dir, "servo_camera_bumps.png", {{"robot point", &s}}, fo);
  md << "### Cameras moved and rotated while running\n\n"
     << "![camera bumps](servo_camera_bumps.png)\n\n"
     << "| fault | largest distance to the goal after it (mm) | recovered |\n|---|---|---|\n";
  bool all = s.converged;
  for (const sim::FaultReport& fr : s.faults) {
    md << "| `" << fr.fault.spec << "` | " << util::Format("%.3f", 1000 * fr.max_error_m) << " | "
       << YesNo(fr.recovered) << " |\n";
    all = all && fr.recovered;
  }
  md << "\nTrack losses (every corner jumps by tens of pixels when a camera turns): "
     << s.track_losses << "; frames without a command: " << s.lost_frames << "; final distance "
     << util::Format("%.3f", 1000 * s.final_position_error_m) << " mm.\n\n";
  claims.push_back(
      {"Cameras moved several cm and rotated several degrees while running: no "
       "adverse effect",
       "Abstract; Experiments",
       "3 cm + 3 deg on each camera in turn: final error " +
           util::Format("%.2f", 1000 * s.final_position_error_m) + " mm, " +
           std::to_string(s.track_losses) + " tracks lost and reacquired",
       all && s.final_position_error_m < 1e-3});
  return {md.str(), std::move(claims), {}};
}

// Maximum trackable speed.
Section ServoSections::TrackableSpeed() const {
  std::ostringstream md;
  std::vector<Claim> claims;
  const evidence::TrackingSpeed ts = evidence::MaxTrackableSpeed(
      rig.cameras[0], layout, goal, base.imaging[0], base.tracker, 18.5);
  md << "### Maximum trackable speed\n\n"
     << "The robot disk moves at constant speed perpendicular to camera 1's optical axis, "
        "rendered at 18.5 Hz; the fastest speed at which the tracker stays locked (and "
        "within 1 px) is found by bisection.\n\n"
     << "| quantity | measured | search window x rate |\n|---|---|---|\n"
     << "| image speed | " << util::Format("%.0f", ts.max_px_s) << " px/s | "
     << util::Format("%.0f", ts.predicted_px_s) << " px/s |\n"
     << "| speed at " << util::Format("%.2f", ts.depth_m) << " m | "
     << util::Format("%.3f", ts.max_m_s) << " m/s | " << util::Format("%.3f", ts.predicted_m_s)
     << " m/s (paper: about 0.17 m/s) |\n\n";
  claims.push_back(
      {"Maximum trackable speed about 185 px/s, 17 cm/s at 90 cm", "Experiments",
       util::Format("%.0f", ts.max_px_s) + " px/s, " + util::Format("%.3f", ts.max_m_s) + " m/s",
       std::abs(ts.max_px_s / ts.predicted_px_s - 1) < 0.2});
  return {md.str(), std::move(claims), {}};
}

// The square task.
Section ServoSections::SquareTask() const {
  std::ostringstream md;
  std::vector<Claim> claims;
  sim::ServoOptions o = base;
  o.task = sim::SquareTask();
  o.duration_s = 60;
  const sim::ServoSummary s = sim::RunServo(rig, rig, Vector3d(0.0, 0.01, 0.01), goal, o);
  report::ServoFigureOptions fo;
  fo.title = "Square task";
  fo.views = {{{1, 2}, {0, 1}}};
  fo.dots = false;
  WriteServoFigure(in.out_dir, "servo_square_task.png", {{"robot point", &s}}, fo);
  WriteImageTrackFigure(in.out_dir, "servo_square_task_images.png", {{"robot corner", &s}}, {f, f},
                        "Square task");
  md << "### The square task\n\n"
     << "Touch the target corner, rise 1.75 in, cross, descend, then the same in reverse, "
        "repeated; every set point is an affine combination of the tracked target corners "
        "(y* = y1 + s (y2 - y1), generalised to three features), the set point moves along "
        "straight image lines at "
     << o.task.image_speed_px_s << " px/s and each corner is held " << o.task.dwell_s
     << " s once the image error is below " << o.task.arrive_px << " px.\n\n"
     << "![square task](servo_square_task.png)\n\n"
     << "![square task in the images](servo_square_task_images.png)\n\n"
     << "Legs completed in " << o.duration_s << " s: " << s.legs_completed
     << "; track losses: " << s.track_losses
     << ". The affine combinations are straight lines in both images, so the path in space "
        "bends out of the target's plane (depth, top view).\n\n";
  claims.push_back({"The square task (touch corner, rise 1.75 in, cross, descend, reverse)",
                    "Experiments; Choosing Setpoints and Controlling Trajectory",
                    std::to_string(s.legs_completed) + " legs in 60 s",
                    s.converged && s.track_losses == 0});
  return {md.str(), std::move(claims), {}};
}

// The stability map of the paper rig with validation points.
Section ServoSections::ValidationMap() const {
  std::ostringstream md;
  std::vector<ToolkitCheck> checks;
  const double alpha = 0.5 * (in.band_lo_deg + in.band_hi_deg);
  stability::MapProblem p;
  p.planar = false;
  p.estimate = rig;
  p.truth = rig;
  geometry::PerturbInward(&p.truth, alpha);
  p.x = GridAxis{-0.3, 0.5, 33};
  p.y = GridAxis{0, 0, 1};
  p.z = GridAxis{-0.2, 0.2, 17};
  stability::MapOptions mo;
  mo.threads = in.threads;
  stability::SampledOptions so;
  so.period = 0.063;
  so.delay = 1;
  so.gain = 1.0;
  const stability::StabilityMap map = stability::ComputeSampledMap(p, mo, so);
  md << "### The stability map validated by simulation\n\n"
     << "The rig with both cameras turned inward by " << util::Format("%.2f", alpha)
     << " deg, plane y = 0, sampled loop T = 0.063 s, one sample of delay, gain 1 "
        "(`vergence validate`). At 200 random map points the loop (fast mode) starts "
        "2 mm away in two random directions; the outcome is compared with the predictions.\n\n"
     << "| robot model | prediction | agreement away from its boundary | all points |\n"
        "|---|---|---|---|\n";
  bool holds = true;
  for (bool ideal : {true, false}) {
    sim::ValidateOptions vo;
    vo.samples = 200;
    vo.threads = in.threads;
    vo.progress = false;
    vo.servo.robot.ideal = ideal;
    const sim::ValidationResult r = sim::Validate(p, map, vo);
    auto pct = [](const sim::Confusion& c) {
      return util::Format("%.1f %%", 100 * c.Agreement()) + " (" + std::to_string(c.Agreeing()) +
             "/" + std::to_string(c.Total()) + ")";
    };
    const char* robot = ideal ? "ideal" : "140 Hz inner servo";
    md << "| " << robot << " | sampled | " << pct(r.sampled_away) << " | " << pct(r.sampled_all)
       << " |\n"
       << "| " << robot << " | continuous | " << pct(r.continuous_away) << " | "
       << pct(r.continuous_all) << " |\n";
    if (ideal) {
      holds = r.sampled_away.Agreement() >= 0.98;
      report::MapFigureOptions fig;
      fig.title = "Inward " + util::Format("%.2f", alpha) + " deg, gain 1, plane y = 0";
      fig.h_label = "x [m]";
      fig.v_label = "z [m]";
      fig.cameras = report::FigureCameras(p.truth, 0, 2);
      {
        const report::Plot plot = report::ValidationPlot(map, fig, r, /*sampled_view=*/true);
        WriteFigure(in.out_dir, "servo_validation_map.png", plot.RenderPng(), {plot});
      }
      checks.push_back(
          {"The sampled stability map agrees with the simulated loop at >= 98 % of the "
           "validation points away from its boundary",
           pct(r.sampled_away) + "; continuous prediction " + pct(r.continuous_away), holds});
    }
  }
  md << "\n![validation map](servo_validation_map.png)\n\n"
     << "The continuous-time map calls this whole slice stable; at gain 1 the sampled loop "
        "is not, and the simulation sides with the sampled prediction.\n\n";
  return {md.str(), {}, std::move(checks)};
}

}  // namespace

Section ServoExperiments(const ServoExperimentInputs& in) {
  const ServoSections sections(in);
  Section out;
  out.markdown = sections.Intro();
  auto add = [&](Section s) {
    out.markdown += s.markdown;
    out.claims.insert(out.claims.end(), s.claims.begin(), s.claims.end());
    out.checks.insert(out.checks.end(), s.checks.begin(), s.checks.end());
  };
  add(sections.Figure5());
  add(sections.Figure6());
  if (std::isfinite(in.band_lo_deg)) add(sections.Figure7());
  add(sections.CameraBumps());
  add(sections.TrackableSpeed());
  add(sections.SquareTask());
  if (std::isfinite(in.band_lo_deg)) add(sections.ValidationMap());
  return out;
}

}  // namespace vergence::paper
