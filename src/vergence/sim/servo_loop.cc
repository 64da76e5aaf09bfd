#include "vergence/sim/servo_loop.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <memory>
#include <numbers>
#include <optional>

#include "vergence/control/controller.h"
#include "vergence/geometry/camera.h"
#include "vergence/geometry/stereo.h"
#include "vergence/sim/scene_layout.h"
#include "vergence/sim/servo_parts.h"
#include "vergence/util/error.h"
#include "vergence/util/hash.h"
#include "vergence/util/progress.h"

namespace vergence::sim {

void ServoOptions::Check() const {
  Require(std::isfinite(rate_hz) && rate_hz > 0 && rate_hz <= 1e5,
          Param("rate") + ": must be in (0, 100000] Hz");
  Require(std::isfinite(latency_s) && latency_s >= 0 && latency_s * rate_hz <= 1000,
          Param("latency") + ": must be >= 0 s and at most 1000 samples");
  Require(std::isfinite(jitter_s) && jitter_s >= 0, Param("jitter") + ": must be >= 0 s");
  Require(std::isfinite(gain) && gain >= 0, Param("gain") + ": must be >= 0");
  Require(std::isfinite(integral_gain) && integral_gain >= 0,
          Param("integral_gain") + ": must be >= 0");
  Require(std::isfinite(observer_gain) && observer_gain > 0,
          Param("observer_gain") + ": must be > 0");
  Require(std::isfinite(duration_s) && duration_s > 0 && duration_s * rate_hz <= 1e8,
          Param("duration") + ": must be > 0 s and at most 1e8 frames");
  Require(std::isfinite(noise_px) && noise_px >= 0, Param("noise_px") + ": must be >= 0");
  Require(std::isfinite(converge_tol_m) && converge_tol_m > 0,
          Param("tolerance") + ": must be > 0 m");
  Require(std::isfinite(diverge_m) && diverge_m > converge_tol_m,
          "the divergence distance must exceed the tolerance");
  Require(!task.set_points.empty(), "the task needs at least one set point");
  Require(!task.repeat || task.set_points.size() >= 2,
          "a repeating task needs at least two set points");
  Require(duration_s * rate_hz <= (record ? 2e6 : 1e7),
          Param("duration") +
              (record ? ": at most 2,000,000 frames when the trajectory is kept (CSV/PNG)"
                      : ": at most 10,000,000 frames"));
  Require(!(observer && projection == control::Reduction::kPosition),
          Param("observer_gain") +
              ": the position reduction triangulates y and y* directly; use a "
              "drop-row or the full reduction with the observer");
  for (const SetPoint& sp : task.set_points) {
    double sum = 0;
    for (double w : sp.w) {
      Require(std::isfinite(w), "set point weights must be finite");
      sum += w;
    }
    Require(std::abs(sum - 1) < 1e-9, "set point weights must sum to 1 (affine combination)");
  }
  Require(std::isfinite(task.image_speed_px_s) && task.image_speed_px_s >= 0,
          Param("image_speed") + ": must be >= 0 px/s");
  Require(std::isfinite(task.dwell_s) && task.dwell_s >= 0, Param("dwell") + ": must be >= 0 s");
  Require(std::isfinite(task.arrive_px) && task.arrive_px > 0,
          Param("arrival") + ": must be > 0 px");
  robot.Check();
  if (mode == Mode::kImages) {
    for (const imaging::Imaging& im : imaging) im.Check();
    tracker.Check();
  }
}

control::ControllerOptions ServoOptions::Controller() const {
  control::ControllerOptions c;
  c.reduction = projection;
  c.gain = gain;
  c.integral_gain = integral_gain;
  c.observer = observer;
  c.observer_gain = observer_gain;
  return c;
}

Task SquareTask(double side_m, double image_speed_px_s, double dwell_s) {
  Require(std::isfinite(side_m) && side_m > 0, "the square's side must be > 0 m");
  // Up: from D to A (the target's side edge); across: from B to A (its top edge), both
  // continued past A, away from the target disk.
  const double a = side_m / kDiskSideV, b = side_m / kDiskSideU;
  auto at = [&](double up, double across, const char* label) {
    SetPoint sp;
    sp.w = {1 + up * a + across * b, -across * b, -up * a};
    sp.label = label;
    return sp;
  };
  Task t;
  t.set_points = {at(0, 0, "touch A"),     at(1, 0, "rise"),           at(1, 1, "cross"),
                  at(0, 1, "descend"),     at(1, 1, "rise (reverse)"), at(1, 0, "cross (reverse)"),
                  at(0, 0, "descend to A")};
  Require(std::isfinite(image_speed_px_s) && image_speed_px_s > 0,
          "the square task's image speed must be > 0 px/s");
  t.image_speed_px_s = image_speed_px_s;
  t.dwell_s = dwell_s;
  t.repeat = true;
  return t;
}

bool PersistentOscillation(const std::vector<Eigen::Vector3d>& error, double floor_m) {
  const size_t n_all = error.size();
  size_t n = std::min<size_t>(4096, n_all * 2 / 5);
  if (n < 32) return false;
  n &= ~size_t{1};
  const size_t first = n_all - n;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (size_t k = first; k < n_all; ++k) mean += error[k];
  mean /= static_cast<double>(n);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (size_t k = first; k < n_all; ++k) {
    const Eigen::Vector3d d = error[k] - mean;
    cov += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  const Eigen::Vector3d axis = es.eigenvectors().col(2);
  std::vector<double> s(n);
  double p1 = 0, p2 = 0;
  for (size_t k = 0; k < n; ++k) {
    s[k] = (error[first + k] - mean).dot(axis);
    (k < n / 2 ? p1 : p2) += s[k] * s[k];
  }
  const double rms = std::sqrt((p1 + p2) / static_cast<double>(n));
  if (!(rms > floor_m)) return false;
  if (p2 < 0.25 * p1) return false;  // amplitude halved or less: decaying
  // Power spectrum (bins 1..n/2); a persistent oscillation puts most power in one peak.
  const size_t bins = n / 2;
  std::vector<double> power(bins + 1, 0.0);
  double total = 0;
  for (size_t b = 1; b <= bins; ++b) {
    std::complex<double> acc = 0;
    const double w = -2 * std::numbers::pi * static_cast<double>(b) / static_cast<double>(n);
    const std::complex<double> step = std::polar(1.0, w);
    std::complex<double> phase = 1;
    for (size_t k = 0; k < n; ++k) {
      acc += s[k] * phase;
      phase *= step;
    }
    power[b] = std::norm(acc);
    total += power[b];
  }
  size_t peak = 1;
  for (size_t b = 2; b <= bins; ++b) {
    if (power[b] > power[peak]) peak = b;
  }
  if (peak < 2) return false;  // fewer than two periods in the window: a drift
  double near = power[peak] + power[peak - 1] + (peak < bins ? power[peak + 1] : 0.0);
  return near >= 0.5 * total;
}

ServoSummary RunServo(const geometry::Rig& truth_in, const geometry::Rig& estimate,
                      const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                      const ServoOptions& o) {
  using namespace internal;
  o.Check();
  Require(truth_in.cameras.size() == 2 && estimate.cameras.size() == 2,
          "the servo loop needs two cameras in the true and the estimated rig");
  geometry::Rig truth = truth_in;
  ServoSummary s;
  s.goal = goal;
  FaultSchedule faults(o.faults, truth, &s.faults);
  const SceneLayout layout(truth, goal);
  const std::array<Eigen::Vector3d, kTargetFeatures> target_points = layout.TargetFeatures();
  Noise rng(SplitMix64(o.seed));
  std::unique_ptr<MeasurementFront> front;
  if (o.mode == Mode::kImages) {
    front = MakeImageFront(o, estimate, layout);
  } else {
    front = std::make_unique<FastFront>(truth, estimate, target_points, o.noise_px, &rng);
  }
  TrueScene scene;  // bookkeeping: exact projections through the true rig
  scene.Update(truth, target_points);
  int rig_version = 0;

  // The controller (control/controller.h) and its state.
  const std::array<double, 4> pixel_scale = {
      estimate.cameras[0].K(0, 0), estimate.cameras[0].K(1, 1), estimate.cameras[1].K(0, 0),
      estimate.cameras[1].K(1, 1)};
  const control::Controller controller(geometry::MakeViews(estimate), o.Controller(), pixel_scale);
  control::ControllerState control_state;

  const double T = 1.0 / o.rate_hz;
  const int64_t steps = static_cast<int64_t>(std::ceil(o.duration_s / T - 1e-9));
  Robot robot(o.robot, start);
  CommandQueue commands;
  SetPointSchedule set_points(o.task, start, goal, {pixel_scale[0], pixel_scale[1]});
  RunMetrics metrics(steps, o.converge_tol_m);
  if (o.record) s.trajectory.reserve(steps + 1);
  double last_image_error = NAN;

  // Over the frames; a run that ends early (diverged, out of view) leaves it short.
  Progress progress("servo", steps + 1, o.progress);
  for (int64_t n = 0; n <= steps; ++n) {
    progress.Update(n);
    const double t = n * T;
    commands.Deliver(t, &robot);
    robot.AdvanceTo(t);
    const Eigen::Vector3d r = robot.position();
    const FaultFrame ff = faults.At(t, &rng, &truth);
    if (ff.rig_changed) {
      front->RigChanged(truth);
      scene.Update(truth, target_points);
      ++rig_version;
    }
    // The robot point left a camera's field of view: it cannot come back.
    bool out_of_view = false;
    for (int i = 0; i < 2; ++i) out_of_view |= !geometry::IsVisible(truth.cameras[i], r);

    // Measure, and the set point of this frame.
    Measurement m;
    if (!ff.dropped) m = front->Measure(truth, r, ff.hide_robot, n, &s.track_losses);
    std::optional<Vec4> y;
    if (m[0][0] && m[0][1]) y = (Vec4() << *m[0][0], *m[0][1]).finished();
    double ramp = 0;
    Vec4 y_star;
    const bool have_star = set_points.ControllerSetPoint(t, m, y, &ramp, &y_star);

    // Control (eq. 10): the one controller the stability analysis linearises.
    ServoSample smp;
    smp.t = t;
    smp.r = r;
    Eigen::Vector3d u = Eigen::Vector3d::Zero();
    bool measured = false;
    if (y && have_star) {
      smp.y = *y;
      const control::Command c = controller.Step(*y, y_star, t, T, &control_state);
      if (c.triangulated) {
        smp.r_hat = c.r_hat;
        smp.error_px = c.error.cwiseProduct(Vec4(pixel_scale.data()));
      }
      if (c.valid) {
        u = c.u;
        measured = true;
        last_image_error = c.image_error_px;
      }
    }
    if (!measured) ++s.lost_frames;
    smp.measured = measured;
    smp.command = u;
    control_state.last_u = u;  // the command sent (a stop without a measurement)
    double arrival = t + o.latency_s + ff.extra_latency;
    if (o.jitter_s > 0) arrival += o.jitter_s * rng.Uniform();
    commands.Push(n, arrival, u);

    // Bookkeeping against the true set point.
    const Eigen::Vector3d set_point = set_points.TrueSetPoint(ramp, scene, rig_version);
    smp.set_point = set_point;
    if (o.record) s.trajectory.push_back(smp);
    const Eigen::Vector3d err = r - set_point;
    metrics.Record(t, err);
    const double dist = err.norm();
    ++s.steps;
    faults.Track(t, dist, o.converge_tol_m);
    if (!std::isfinite(dist) || dist > o.diverge_m || out_of_view) {
      s.diverged = true;
      break;
    }
    if (set_points.final_leg() && set_points.ramp_done()) {
      metrics.Approach(t, err, set_point, set_points.approach_from());
    }
    set_points.Advance(t, measured, last_image_error, r);
  }
  progress.Update(s.steps);
  progress.Finish();
  s.legs_completed = set_points.legs_completed();
  s.max_speed_m_s = robot.max_speed();
  metrics.Finish(set_points.final_leg(), static_cast<int>(o.task.set_points.size()), &s);
  s.final_image_error_px = last_image_error;
  const double final_dist = metrics.errors().empty() ? NAN : metrics.errors().back().norm();
  faults.Finish(s.diverged, final_dist, metrics.end(), T, o.converge_tol_m);
  return s;
}

}  // namespace vergence::sim
