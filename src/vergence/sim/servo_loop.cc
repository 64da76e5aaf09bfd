#include "vergence/sim/servo_loop.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <complex>
#include <deque>
#include <optional>

#include "vergence/geometry/camera.h"
#include "vergence/geometry/perturb.h"
#include "vergence/geometry/stereo.h"
#include "vergence/sim/image_front.h"
#include "vergence/sim/scene_layout.h"
#include "vergence/util/error.h"
#include "vergence/util/hash.h"

namespace vergence::sim {

void ServoOptions::Check() const {
  Require(std::isfinite(rate_hz) && rate_hz > 0 && rate_hz <= 1e5,
          "--rate: must be in (0, 100000] Hz");
  Require(std::isfinite(latency_s) && latency_s >= 0 && latency_s * rate_hz <= 1000,
          "--latency: must be >= 0 s and at most 1000 samples");
  Require(std::isfinite(jitter_s) && jitter_s >= 0, "--jitter: must be >= 0 s");
  Require(std::isfinite(gain) && gain >= 0, "--gain: must be >= 0");
  Require(std::isfinite(integral_gain) && integral_gain >= 0, "--integral-gain: must be >= 0");
  Require(std::isfinite(observer_gain) && observer_gain > 0, "--observer-gain: must be > 0");
  Require(std::isfinite(duration_s) && duration_s > 0 && duration_s * rate_hz <= 1e8,
          "--duration: must be > 0 s and at most 1e8 frames");
  Require(std::isfinite(noise_px) && noise_px >= 0, "--noise-px: must be >= 0");
  Require(std::isfinite(converge_tol_m) && converge_tol_m > 0, "--tolerance: must be > 0 m");
  Require(std::isfinite(diverge_m) && diverge_m > converge_tol_m,
          "the divergence distance must exceed the tolerance");
  Require(!task.set_points.empty(), "the task needs at least one set point");
  Require(!task.repeat || task.set_points.size() >= 2,
          "a repeating task needs at least two set points");
  Require(duration_s * rate_hz <= (record ? 2e6 : 1e7),
          record ? "--duration: at most 2,000,000 frames when the trajectory is kept (CSV/PNG)"
                 : "--duration: at most 10,000,000 frames");
  Require(!(observer && projection == control::Projection::kPosition),
          "--observer-gain: the position reduction triangulates y and y* directly; use a "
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
          "--image-speed: must be >= 0 px/s");
  Require(std::isfinite(task.dwell_s) && task.dwell_s >= 0, "--dwell: must be >= 0 s");
  Require(std::isfinite(task.arrive_px) && task.arrive_px > 0, "arrival: must be > 0 px");
  robot.Check();
  if (mode == Mode::kImages) {
    for (const imaging::Imaging& im : imaging) im.Check();
    tracker.Check();
  }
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

namespace {

using Vec4 = Eigen::Vector4d;

// Normalised measurement of X in view i (nullopt when not in front).
OptVec2 ProjectView(const geometry::View<double>& v, const Eigen::Vector3d& X) {
  const Eigen::Vector3d p = v.P * (X - v.c);
  if (!(p(2) > 0)) return std::nullopt;
  return Eigen::Vector2d(p(0) / p(2), p(1) / p(2));
}

int CameraIndex(const geometry::Rig& rig, const std::string& name) {
  if (name == "1" || name == "2") return name[0] - '1';
  for (int i = 0; i < 2; ++i) {
    if (rig.cameras[i].name == name) return i;
  }
  throw InputError("--fault: camera '" + name + "' is neither 1, 2 nor a camera of the rig");
}

// Gaussian noise from a counter-based generator (splitmix64) and polar-method pairs: the
// loop draws several values per frame and std::normal_distribution dominated its cost.
class Noise {
 public:
  explicit Noise(uint64_t seed) : state_(seed) {}
  double Uniform() {  // (0, 1)
    return (static_cast<double>(SplitMix64(state_++) >> 11) + 0.5) * 0x1.0p-53;
  }
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u, v, q;
    do {  // Marsaglia's polar method: no trigonometry
      u = 2 * Uniform() - 1;
      v = 2 * Uniform() - 1;
      q = u * u + v * v;
    } while (q >= 1 || q == 0);
    const double f = std::sqrt(-2 * std::log(q) / q);
    spare_ = v * f;
    has_spare_ = true;
    return u * f;
  }

 private:
  uint64_t state_;
  double spare_ = 0;
  bool has_spare_ = false;
};

// The affine combination Σ w_j y_j of target features (rows[j][camera]) in both cameras.
// Features of zero weight may be missing; false when one of non-zero weight is.
bool Combine(const std::array<OptVec2, 2>* rows, const std::array<double, kTargetFeatures>& w,
             Eigen::Vector4d* y) {
  y->setZero();
  bool complete = true;
  for (int j = 0; j < kTargetFeatures; ++j) {
    if (w[j] == 0) continue;
    for (int i = 0; i < 2; ++i) {
      if (rows[j][i]) {
        y->segment<2>(2 * i) += w[j] * *rows[j][i];
      } else {
        complete = false;
      }
    }
  }
  return complete;
}

struct PendingCommand {
  int64_t seq;
  double arrival;
  Eigen::Vector3d u;
};

}  // namespace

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
    const double w = -2 * M_PI * static_cast<double>(b) / static_cast<double>(n);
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
  o.Check();
  Require(truth_in.cameras.size() == 2 && estimate.cameras.size() == 2,
          "the servo loop needs two cameras in the true and the estimated rig");
  const int drop = control::DroppedRow(o.projection);
  const bool full = o.projection == control::Projection::kFull;
  const bool position = o.projection == control::Projection::kPosition;
  const int tri_row = control::TriangulationDropRow(o.projection);
  geometry::Rig truth = truth_in;
  std::vector<int> lose_camera;
  for (const Fault& f : o.faults) {
    lose_camera.push_back(f.kind == Fault::Kind::kLose ? CameraIndex(truth, f.camera) : -1);
    if (f.kind == Fault::Kind::kMove) {  // a bad spec fails before the run
      geometry::ValidateRig(geometry::ApplyPerturbation(truth, f.perturbation),
                            "--fault " + f.spec);
    }
  }
  const SceneLayout layout(truth, goal);
  geometry::StereoViews<double> tv = geometry::MakeViews(truth, estimate);  // measurements
  geometry::StereoViews<double> true_views = geometry::MakeViews(truth);    // bookkeeping
  const geometry::StereoViews<double> ev = geometry::MakeViews(estimate);
  const std::array<double, 2> f_est = {estimate.cameras[0].K(0, 0), estimate.cameras[1].K(0, 0)};
  const std::array<double, 2> f_est_y = {estimate.cameras[0].K(1, 1), estimate.cameras[1].K(1, 1)};
  Noise rng(SplitMix64(o.seed));
  std::optional<ImageFront> images;
  if (o.mode == Mode::kImages)
    images.emplace(o.imaging, o.tracker, o.reacquire_px, o.seed, estimate);
  std::array<Eigen::Vector3d, kTargetFeatures> target_points = layout.TargetFeatures();

  ServoSummary s;
  s.goal = goal;
  std::vector<FaultReport>& reports = s.faults;
  for (const Fault& f : o.faults) reports.push_back(FaultReport{f});
  std::vector<double> last_violation(o.faults.size(), -1);
  std::vector<bool> fault_applied(o.faults.size(), false);

  const double T = 1.0 / o.rate_hz;
  const int64_t steps = static_cast<int64_t>(std::ceil(o.duration_s / T - 1e-9));
  Robot robot(o.robot, start);

  std::deque<PendingCommand> pending;
  int64_t last_applied = -1;

  // Controller state.
  Eigen::Vector3d z_int = Eigen::Vector3d::Zero();
  Eigen::Vector4d z_full = Eigen::Vector4d::Zero();
  std::optional<Eigen::Vector3d> observer_r;
  double observer_t = 0;  // time of the observer's last update
  Eigen::Vector3d last_u = Eigen::Vector3d::Zero();
  // Task state: the current leg moves the set point from `from_w` (or the frozen image
  // position `from_y` on the first leg) to task.set_points[leg_target].
  const Task& task = o.task;
  size_t leg_target = 0;
  double leg_start = 0, leg_length_px = -1;
  bool leg_from_frozen = task.image_speed_px_s > 0;
  std::optional<Vec4> from_y;
  std::array<double, kTargetFeatures> from_w = task.set_points[0].w;
  double ramp_done = task.image_speed_px_s > 0 ? -1 : 0;  // time the ramp ended
  bool final_leg = task.set_points.size() == 1 && !task.repeat;
  double final_ramp_end = -1;           // the last set point change of a finite task
  double arrived = -1;                  // when the controller saw the set point reached (this leg)
  std::vector<Eigen::Vector3d> errors;  // r - set point, every frame
  std::vector<double> times;
  errors.reserve(steps + 1);
  times.reserve(steps + 1);
  if (o.record) s.trajectory.reserve(steps + 1);
  Eigen::Vector3d approach_from = start;
  double settle = -1;
  double last_image_error = NAN;

  std::array<bool, 2> was_hidden = {false, false};
  // Target projections (measurement views and true views) for the current true rig.
  int rig_version = 0, cached_version = -1;
  std::array<std::array<OptVec2, 2>, kTargetFeatures> target_meas, target_true;
  std::pair<size_t, int> set_point_key = {SIZE_MAX, -1};
  Eigen::Vector3d cached_set_point = goal;

  for (int64_t n = 0; n <= steps; ++n) {
    const double t = n * T;
    // Commands that have arrived act from their arrival; stale ones are discarded.
    while (!pending.empty() && pending.front().arrival <= t) {
      const PendingCommand c = pending.front();
      pending.pop_front();
      robot.AdvanceTo(c.arrival);
      if (c.seq > last_applied) {
        robot.Command(c.u);
        last_applied = c.seq;
      }
    }
    robot.AdvanceTo(t);
    const Eigen::Vector3d r = robot.position();
    // Faults acting at this frame.
    bool dropped = false;
    std::array<bool, 2> hide_robot = {false, false};
    double extra_latency = 0;
    for (size_t k = 0; k < o.faults.size(); ++k) {
      const Fault& f = o.faults[k];
      switch (f.kind) {
        case Fault::Kind::kMove:
          if (!fault_applied[k] && t >= f.t) {
            truth = geometry::ApplyPerturbation(truth, f.perturbation);
            geometry::ValidateRig(truth, "--fault " + f.spec);
            tv = geometry::MakeViews(truth, estimate);
            true_views = geometry::MakeViews(truth);
            fault_applied[k] = true;
            ++rig_version;
          }
          break;
        case Fault::Kind::kDrop:
          if (f.Active(t) && (f.probability >= 1 || rng.Uniform() < f.probability)) {
            dropped = true;
            ++reports[k].frames_affected;
          }
          break;
        case Fault::Kind::kLose:
          if (f.Active(t)) {
            hide_robot[lose_camera[k]] = true;
            ++reports[k].frames_affected;
          }
          break;
        case Fault::Kind::kSpike:
          if (f.Active(t)) {
            extra_latency = std::max(extra_latency, f.extra_s);
            ++reports[k].frames_affected;
          }
          break;
      }
    }
    if (cached_version != rig_version) {
      for (int j = 0; j < kTargetFeatures; ++j) {
        for (int i = 0; i < 2; ++i) {
          target_meas[j][i] = ProjectView(tv[i], target_points[j]);
          target_true[j][i] = ProjectView(true_views[i], target_points[j]);
        }
      }
      cached_version = rig_version;
    }
    // The robot point left a camera's field of view: it cannot come back.
    bool out_of_view = false;
    for (int i = 0; i < 2; ++i) out_of_view |= !geometry::IsVisible(truth.cameras[i], r);

    // Measure.
    Measurement m;
    if (!dropped) {
      if (images) {
        m = images->Measure(truth, layout, r, hide_robot, static_cast<uint64_t>(n),
                            &s.track_losses);
      } else {
        const double sx = o.noise_px;
        for (int i = 0; i < 2; ++i) {
          for (int j = 0; j < kFeatures; ++j) {
            if (j == 0 && hide_robot[i]) continue;
            OptVec2 y = j == 0 ? ProjectView(tv[i], r) : target_meas[j - 1][i];
            if (y && sx > 0) {
              y->x() += sx / f_est[i] * rng.Normal();
              y->y() += sx / f_est_y[i] * rng.Normal();
            }
            m[j][i] = y;
          }
        }
        // A loss counts once, on the first measured frame without the feature.
        for (int i = 0; i < 2; ++i) s.track_losses += hide_robot[i] && !was_hidden[i];
      }
      was_hidden = hide_robot;
    }

    // Set point weights for this frame.
    const SetPoint& target_sp = task.set_points[leg_target];
    auto weighted = [&](const std::array<double, kTargetFeatures>& w, Vec4* y) {
      return Combine(m.data() + 1, w, y);
    };
    auto robot_y = [&](Vec4* y) {
      for (int i = 0; i < 2; ++i) {
        if (!m[0][i]) return false;
        y->segment<2>(2 * i) = *m[0][i];
      }
      return true;
    };
    // The ramp along the current leg is a function of time: 0 until the leg's start is
    // known, then v (t - leg_start) / L up to 1, measured frame or not.
    double ramp = ramp_done >= 0 ? 1.0
                  : leg_length_px < 0
                      ? 0.0
                      : std::min(1.0, task.image_speed_px_s * (t - leg_start) / leg_length_px);
    Vec4 y, y_to, y_star;
    const bool have_robot = robot_y(&y);
    const bool have_to = weighted(target_sp.w, &y_to);
    bool have_star = have_to;
    if (have_to && ramp_done < 0) {
      // Moving along the leg at the image speed (camera 1 pixels).
      if (leg_from_frozen && !from_y && have_robot) from_y = y;
      Vec4 y_from;
      bool have_from = true;
      if (leg_from_frozen) {
        have_from = from_y.has_value();
        if (have_from) y_from = *from_y;
      } else {
        have_from = weighted(from_w, &y_from);
      }
      if (have_from) {
        if (leg_length_px < 0) {
          leg_length_px = std::max(
              1e-9, ((y_to - y_from).head<2>().array() * Eigen::Array2d(f_est[0], f_est_y[0]))
                        .matrix()
                        .norm());
          leg_start = t;
          ramp = 0;
        }
        y_star = y_from + ramp * (y_to - y_from);
      } else {
        have_star = false;
      }
    } else if (have_to) {
      y_star = y_to;
    }
    if (ramp >= 1 && ramp_done < 0) ramp_done = t;

    // Control (eq. 10).
    ServoSample smp;
    smp.t = t;
    smp.r = r;
    Eigen::Vector3d u = Eigen::Vector3d::Zero();
    bool measured = false;
    if (have_robot && have_star) {
      smp.y = y;
      Eigen::Vector3d r_tri;
      if (geometry::Triangulate(ev, y, tri_row, &r_tri)) {
        Eigen::Vector3d r_hat = r_tri;
        if (o.observer) {
          if (!observer_r) {
            observer_r = r_tri;  // eq. (16) starts the observer
          } else {
            Eigen::Matrix<double, 4, 3> A;
            Eigen::Vector4d b;
            geometry::TriangulationSystem(ev, y, &A, &b);
            // Implicit (backward Euler) step over the time since the last update: stable
            // for every gain, unlike the explicit one (which needs dt k3 |AᵀA| < 2).
            const double dt = t - observer_t;
            const double c = dt * o.observer_gain;
            const Eigen::Matrix3d lhs = Eigen::Matrix3d::Identity() + c * (A.transpose() * A);
            *observer_r =
                lhs.partialPivLu().solve(*observer_r + dt * last_u + c * (A.transpose() * b));
          }
          observer_t = t;
          r_hat = *observer_r;
        }
        const Vec4 e4 = y - y_star;
        Vec4 y_hat;
        Eigen::Matrix<double, 4, 3> J;
        if (position) {
          Eigen::Vector3d r_star;
          if (geometry::Triangulate(ev, y_star, -1, &r_star)) {
            const Eigen::Vector3d e = r_tri - r_star;
            u = -(o.gain * e + o.integral_gain * z_int);
            z_int += T * e;
            measured = true;
            last_image_error = e4.norm() * f_est[0];
          }
        } else if (geometry::StereoProject(ev, r_hat, &y_hat, &J, /*require_in_front=*/false)) {
          if (full) {
            const Eigen::Matrix3d JtJ = J.transpose() * J;
            const Eigen::FullPivLU<Eigen::Matrix3d> lu(JtJ);
            if (lu.isInvertible()) {
              u = -lu.solve(J.transpose() * (o.gain * e4 + o.integral_gain * z_full));
              z_full += T * e4;
              measured = true;
              last_image_error = Eigen::Vector4d(e4(0) * f_est[0], e4(1) * f_est_y[0],
                                                 e4(2) * f_est[1], e4(3) * f_est_y[1])
                                     .norm();
            }
          } else {
            Eigen::Matrix3d J3;
            Eigen::Vector3d e, e_px;
            for (int k = 0, i = 0; k < 4; ++k) {
              if (k == drop) continue;
              J3.row(i) = J.row(k);
              e(i) = e4(k);
              e_px(i) = e4(k) * (k % 2 == 0 ? f_est[k / 2] : f_est_y[k / 2]);
              ++i;
            }
            const double det = J3.determinant();
            const double scale = J3.row(0).norm() * J3.row(1).norm() * J3.row(2).norm();
            if (std::abs(det) > 1e-12 * scale) {
              u = -(J3.inverse() * (o.gain * e + o.integral_gain * z_int));
              z_int += T * e;
              measured = true;
              last_image_error = e_px.norm();
            }
          }
        }
        smp.r_hat = r_hat;
        for (int k = 0; k < 4; ++k) {
          smp.error_px(k) = e4(k) * (k % 2 == 0 ? f_est[k / 2] : f_est_y[k / 2]);
        }
      }
    }
    if (!measured) {
      u.setZero();
      ++s.lost_frames;
    }
    smp.measured = measured;
    smp.command = u;
    last_u = u;
    double arrival = t + o.latency_s + extra_latency;
    if (o.jitter_s > 0) arrival += o.jitter_s * rng.Uniform();
    auto pos = pending.end();  // kept sorted by arrival (usually: at the back)
    while (pos != pending.begin() && std::prev(pos)->arrival > arrival) --pos;
    pending.insert(pos, {n, arrival, u});

    // Bookkeeping against the true set point (exact projections through the true rig),
    // recomputed only when the set point or the rig changed.
    Eigen::Vector3d set_point;
    if (ramp >= 1 && set_point_key == std::make_pair(leg_target, rig_version)) {
      set_point = cached_set_point;
    } else {
      Vec4 y_true_to, y_true_star;
      Combine(target_true.data(), target_sp.w, &y_true_to);
      y_true_star = y_true_to;
      if (ramp < 1) {
        // The frozen start (or the previous set point) mapped into the true rig's images.
        Vec4 y_true_from = Vec4::Zero();
        if (leg_from_frozen) {
          geometry::StereoProject(true_views, start, &y_true_from);
        } else {
          Combine(target_true.data(), from_w, &y_true_from);
        }
        y_true_star = y_true_from + ramp * (y_true_to - y_true_from);
      }
      set_point = goal;
      geometry::Triangulate(true_views, y_true_star, -1, &set_point);
      if (ramp >= 1) {
        set_point_key = {leg_target, rig_version};
        cached_set_point = set_point;
      }
    }
    smp.set_point = set_point;
    if (o.record) s.trajectory.push_back(smp);
    const Eigen::Vector3d err = r - set_point;
    errors.push_back(err);
    times.push_back(t);
    const double dist = err.norm();
    ++s.steps;
    for (size_t k = 0; k < o.faults.size(); ++k) {
      if (t >= o.faults[k].t) {
        reports[k].max_error_m = std::max(reports[k].max_error_m, dist);
        if (dist > o.converge_tol_m) last_violation[k] = t;
      }
    }
    if (!std::isfinite(dist) || dist > o.diverge_m || out_of_view) {
      s.diverged = true;
      break;
    }
    if (final_leg && ramp_done >= 0) {
      if (final_ramp_end < 0) final_ramp_end = t;
      const Eigen::Vector3d axis = (set_point - approach_from).norm() > 0
                                       ? Eigen::Vector3d((set_point - approach_from).normalized())
                                       : Eigen::Vector3d::UnitX();
      s.overshoot_m = std::max(s.overshoot_m, err.dot(axis));
      if (dist > o.converge_tol_m) {
        settle = -1;
      } else if (settle < 0) {
        settle = t;
      }
    }
    // Advance the task: after the ramp, arrival (image error) and the dwell, the next leg.
    if (ramp_done >= 0 && !final_leg && arrived < 0 && measured &&
        last_image_error <= task.arrive_px) {
      arrived = t;
    }
    if (arrived >= 0 && !final_leg && t - arrived >= task.dwell_s - 1e-12) {
      ++s.legs_completed;
      arrived = -1;
      from_w = target_sp.w;
      leg_from_frozen = false;
      from_y.reset();
      ++leg_target;
      if (leg_target == task.set_points.size()) leg_target = task.repeat ? 1 : leg_target - 1;
      leg_length_px = -1;
      ramp_done = task.image_speed_px_s > 0 ? -1 : t;
      if (!task.repeat && leg_target + 1 == task.set_points.size()) {
        final_leg = true;
        approach_from = r;
      }
    }
  }
  s.max_speed_m_s = robot.max_speed();
  s.final_error_m = errors.empty() ? Eigen::Vector3d::Constant(NAN) : errors.back();
  s.final_position_error_m = s.final_error_m.norm();
  s.final_image_error_px = last_image_error;
  if (final_leg) {
    s.converged = !s.diverged && settle >= 0;
    s.settling_time_s = s.converged ? settle - final_ramp_end : NAN;
    if (final_ramp_end >= 0) {
      const auto first = std::lower_bound(times.begin(), times.end(), final_ramp_end);
      const std::vector<Eigen::Vector3d> tail(errors.begin() + (first - times.begin()),
                                              errors.end());
      s.oscillating = !s.diverged && PersistentOscillation(tail, o.converge_tol_m);
    }
  } else {
    s.converged = !s.diverged && s.legs_completed >= static_cast<int>(task.set_points.size());
  }
  if (s.converged && final_leg) {
    Eigen::Vector3d acc = Eigen::Vector3d::Zero();
    int count = 0;
    for (size_t k = 0; k < errors.size(); ++k) {
      if (times[k] >= settle) {
        acc += errors[k].cwiseAbs2();
        ++count;
      }
    }
    if (count > 0) s.station_rms_m = (acc / count).cwiseSqrt();
  }
  const double end = times.empty() ? 0 : times.back();
  for (size_t k = 0; k < o.faults.size(); ++k) {
    FaultReport& fr = reports[k];
    const double from = fr.fault.t + fr.fault.duration;
    fr.recovered =
        !s.diverged && !errors.empty() && errors.back().norm() <= o.converge_tol_m && end >= from;
    if (fr.recovered) fr.recovery_time_s = std::max(0.0, last_violation[k] + T - from);
  }
  return s;
}

}  // namespace vergence::sim
