#include "vergence/sim/servo_parts.h"

#include <algorithm>
#include <cmath>

#include "vergence/geometry/camera.h"
#include "vergence/geometry/perturb.h"
#include "vergence/util/error.h"
#include "vergence/util/extension.h"
#include "vergence/util/hash.h"

namespace vergence::sim::internal {

double Noise::Uniform() {
  return (static_cast<double>(SplitMix64(state_++) >> 11) + 0.5) * 0x1.0p-53;
}

double Noise::Normal() {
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

OptVec2 ProjectView(const geometry::View<double>& v, const Eigen::Vector3d& X) {
  const Eigen::Vector3d p = v.P * (X - v.c);
  if (!(p(2) > 0)) return std::nullopt;
  return Eigen::Vector2d(p(0) / p(2), p(1) / p(2));
}

TargetProjections ProjectTargets(const geometry::StereoViews<double>& views,
                                 const std::array<Eigen::Vector3d, kTargetFeatures>& points) {
  TargetProjections out;
  for (int j = 0; j < kTargetFeatures; ++j) {
    for (int i = 0; i < 2; ++i) out[j][i] = ProjectView(views[i], points[j]);
  }
  return out;
}

bool Combine(const std::array<OptVec2, 2>* rows, const std::array<double, kTargetFeatures>& w,
             Vec4* y) {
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

// ---------------------------------------------------------------------------------------
// Faults

namespace {

int CameraIndex(const geometry::Rig& rig, const std::string& name) {
  if (name == "1" || name == "2") return name[0] - '1';
  for (int i = 0; i < 2; ++i) {
    if (rig.cameras[i].name == name) return i;
  }
  throw InputError(Param("fault") + ": camera '" + name +
                   "' is neither 1, 2 nor a camera of the rig");
}

}  // namespace

FaultSchedule::FaultSchedule(const std::vector<Fault>& faults, const geometry::Rig& truth,
                             std::vector<FaultReport>* reports)
    : faults_(faults),
      reports_(reports),
      applied_(faults.size(), false),
      last_violation_(faults.size(), -1) {
  for (const Fault& f : faults) {
    lose_camera_.push_back(f.kind == Fault::Kind::kLose ? CameraIndex(truth, f.camera) : -1);
    moves_.emplace_back();
    if (f.kind == Fault::Kind::kMove) {
      try {
        moves_.back() = geometry::ParsePerturbation(truth, f.perturbation);
      } catch (const InputError& e) {
        throw InputError(Param("fault") + " '" + f.spec + "': " + e.message());
      }
      geometry::ValidateRig(geometry::Applied(truth, moves_.back()), "fault " + f.spec);
    }
    reports->push_back(FaultReport{f});
  }
}

FaultFrame FaultSchedule::At(double t, Noise* rng, geometry::Rig* truth) {
  FaultFrame out;
  for (size_t k = 0; k < faults_.size(); ++k) {
    const Fault& f = faults_[k];
    FaultReport& report = (*reports_)[k];
    switch (f.kind) {
      case Fault::Kind::kMove:
        if (!applied_[k] && t >= f.t) {
          geometry::Apply(truth, moves_[k]);
          geometry::ValidateRig(*truth, "fault " + f.spec);
          applied_[k] = true;
          out.rig_changed = true;
        }
        break;
      case Fault::Kind::kDrop:
        if (f.Active(t) && (f.probability >= 1 || rng->Uniform() < f.probability)) {
          out.dropped = true;
          ++report.frames_affected;
        }
        break;
      case Fault::Kind::kLose:
        if (f.Active(t)) {
          out.hide_robot[lose_camera_[k]] = true;
          ++report.frames_affected;
        }
        break;
      case Fault::Kind::kSpike:
        if (f.Active(t)) {
          out.extra_latency = std::max(out.extra_latency, f.extra_s);
          ++report.frames_affected;
        }
        break;
    }
  }
  return out;
}

void FaultSchedule::Track(double t, double dist, double tolerance) {
  for (size_t k = 0; k < faults_.size(); ++k) {
    if (t >= faults_[k].t) {
      FaultReport& report = (*reports_)[k];
      report.max_error_m = std::max(report.max_error_m, dist);
      if (dist > tolerance) last_violation_[k] = t;
    }
  }
}

void FaultSchedule::Finish(bool diverged, double final_dist, double end, double period,
                           double tolerance) {
  for (size_t k = 0; k < faults_.size(); ++k) {
    FaultReport& fr = (*reports_)[k];
    const double from = fr.fault.t + fr.fault.duration;
    fr.recovered = !diverged && final_dist <= tolerance && end >= from;
    if (fr.recovered) fr.recovery_time_s = std::max(0.0, last_violation_[k] + period - from);
  }
}

// ---------------------------------------------------------------------------------------
// Measurement fronts

FastFront::FastFront(const geometry::Rig& truth, const geometry::Rig& estimate,
                     const std::array<Eigen::Vector3d, kTargetFeatures>& target_points,
                     double noise_px, Noise* rng)
    : estimate_(estimate), target_points_(target_points), noise_px_(noise_px), rng_(rng) {
  RigChanged(truth);
}

void FastFront::RigChanged(const geometry::Rig& truth) {
  views_ = geometry::MakeViews(truth, estimate_);
  targets_ = ProjectTargets(views_, target_points_);
}

Measurement FastFront::Measure(const geometry::Rig& truth, const Eigen::Vector3d& r,
                               const std::array<bool, 2>& hide_robot, int64_t frame, int* losses) {
  Measurement m;
  for (int i = 0; i < 2; ++i) {
    const double fx = estimate_.cameras[i].K(0, 0), fy = estimate_.cameras[i].K(1, 1);
    for (int j = 0; j < kFeatures; ++j) {
      if (j == 0 && hide_robot[i]) continue;
      OptVec2 y = j == 0 ? ProjectView(views_[i], r) : targets_[j - 1][i];
      if (y && noise_px_ > 0) {
        y->x() += noise_px_ / fx * rng_->Normal();
        y->y() += noise_px_ / fy * rng_->Normal();
      }
      m[j][i] = y;
    }
  }
  // A loss counts once, on the first measured frame without the feature.
  for (int i = 0; i < 2; ++i) *losses += hide_robot[i] && !was_hidden_[i];
  was_hidden_ = hide_robot;
  return m;
}

util::Extension& ImageFrontExtension() {
  static util::Extension extension("sim_images");
  return extension;
}

std::unique_ptr<MeasurementFront> MakeImageFront(const ServoOptions& o,
                                                 const geometry::Rig& estimate,
                                                 const SceneLayout& layout) {
  using Maker = std::unique_ptr<MeasurementFront>(const ServoOptions&, const geometry::Rig&,
                                                  const SceneLayout&);
  static Maker* const make = ImageFrontExtension().Function<Maker>("vergence_make_image_front");
  return make(o, estimate, layout);
}

void TrueScene::Update(const geometry::Rig& truth,
                       const std::array<Eigen::Vector3d, kTargetFeatures>& pts) {
  views = geometry::MakeViews(truth);
  targets = ProjectTargets(views, pts);
}

// ---------------------------------------------------------------------------------------
// Set points

SetPointSchedule::SetPointSchedule(const Task& task, const Eigen::Vector3d& start,
                                   const Eigen::Vector3d& goal,
                                   const std::array<double, 2>& f_est_camera1)
    : task_(task),
      start_(start),
      goal_(goal),
      f1_(f_est_camera1),
      leg_from_frozen_(task.image_speed_px_s > 0),
      from_w_(task.set_points[0].w),
      ramp_done_(task.image_speed_px_s > 0 ? -1 : 0),
      final_leg_(task.set_points.size() == 1 && !task.repeat),
      approach_from_(start),
      cached_(goal) {}

double SetPointSchedule::Ramp(double t) const {
  if (ramp_done_ >= 0) return 1.0;
  if (leg_length_px_ < 0) return 0.0;
  return std::min(1.0, task_.image_speed_px_s * (t - leg_start_) / leg_length_px_);
}

bool SetPointSchedule::ControllerSetPoint(double t, const Measurement& m,
                                          const std::optional<Vec4>& robot_y, double* ramp,
                                          Vec4* y_star) {
  const SetPoint& target = task_.set_points[leg_target_];
  *ramp = Ramp(t);
  Vec4 y_to;
  const bool have_to = Combine(m.data() + 1, target.w, &y_to);
  bool have_star = have_to;
  if (have_to && ramp_done_ < 0) {
    // Moving along the leg at the image speed (camera 1 pixels).
    if (leg_from_frozen_ && !from_y_ && robot_y) from_y_ = *robot_y;
    Vec4 y_from;
    bool have_from = true;
    if (leg_from_frozen_) {
      have_from = from_y_.has_value();
      if (have_from) y_from = *from_y_;
    } else {
      have_from = Combine(m.data() + 1, from_w_, &y_from);
    }
    if (have_from) {
      if (leg_length_px_ < 0) {
        leg_length_px_ = std::max(
            1e-9,
            ((y_to - y_from).head<2>().array() * Eigen::Array2d(f1_[0], f1_[1])).matrix().norm());
        leg_start_ = t;
        *ramp = 0;
      }
      *y_star = y_from + *ramp * (y_to - y_from);
    } else {
      have_star = false;
    }
  } else if (have_to) {
    *y_star = y_to;
  }
  if (*ramp >= 1 && ramp_done_ < 0) ramp_done_ = t;
  return have_star;
}

Eigen::Vector3d SetPointSchedule::TrueSetPoint(double ramp, const TrueScene& scene,
                                               int rig_version) {
  if (ramp >= 1 && cache_key_ == std::make_pair(leg_target_, rig_version)) return cached_;
  const SetPoint& target = task_.set_points[leg_target_];
  Vec4 y_true_to, y_true_star;
  Combine(scene.targets.data(), target.w, &y_true_to);
  y_true_star = y_true_to;
  if (ramp < 1) {
    // The frozen start (or the previous set point) mapped into the true rig's images.
    Vec4 y_true_from = Vec4::Zero();
    if (leg_from_frozen_) {
      geometry::StereoProject(scene.views, start_, &y_true_from);
    } else {
      Combine(scene.targets.data(), from_w_, &y_true_from);
    }
    y_true_star = y_true_from + ramp * (y_true_to - y_true_from);
  }
  Eigen::Vector3d set_point = goal_;
  geometry::Triangulate(scene.views, y_true_star, -1, &set_point);
  if (ramp >= 1) {
    cache_key_ = {leg_target_, rig_version};
    cached_ = set_point;
  }
  return set_point;
}

void SetPointSchedule::Advance(double t, bool measured, double image_error_px,
                               const Eigen::Vector3d& r) {
  if (ramp_done_ >= 0 && !final_leg_ && arrived_ < 0 && measured &&
      image_error_px <= task_.arrive_px) {
    arrived_ = t;
  }
  if (arrived_ >= 0 && !final_leg_ && t - arrived_ >= task_.dwell_s - 1e-12) {
    ++legs_completed_;
    arrived_ = -1;
    from_w_ = task_.set_points[leg_target_].w;
    leg_from_frozen_ = false;
    from_y_.reset();
    ++leg_target_;
    if (leg_target_ == task_.set_points.size()) {
      leg_target_ = task_.repeat ? 1 : leg_target_ - 1;
    }
    leg_length_px_ = -1;
    ramp_done_ = task_.image_speed_px_s > 0 ? -1 : t;
    if (!task_.repeat && leg_target_ + 1 == task_.set_points.size()) {
      final_leg_ = true;
      approach_from_ = r;
    }
  }
}

// ---------------------------------------------------------------------------------------
// Commands in flight

void CommandQueue::Deliver(double t, Robot* robot) {
  while (!pending_.empty() && pending_.front().arrival <= t) {
    const Pending c = pending_.front();
    pending_.pop_front();
    robot->AdvanceTo(c.arrival);
    if (c.seq > last_applied_) {
      robot->Command(c.u);
      last_applied_ = c.seq;
    }
  }
}

void CommandQueue::Push(int64_t seq, double arrival, const Eigen::Vector3d& u) {
  auto pos = pending_.end();  // kept sorted by arrival (usually: at the back)
  while (pos != pending_.begin() && std::prev(pos)->arrival > arrival) --pos;
  pending_.insert(pos, {seq, arrival, u});
}

// ---------------------------------------------------------------------------------------
// Metrics

RunMetrics::RunMetrics(int64_t frames, double tolerance) : tolerance_(tolerance) {
  errors_.reserve(frames + 1);
  times_.reserve(frames + 1);
}

void RunMetrics::Record(double t, const Eigen::Vector3d& err) {
  errors_.push_back(err);
  times_.push_back(t);
}

void RunMetrics::Approach(double t, const Eigen::Vector3d& err, const Eigen::Vector3d& set_point,
                          const Eigen::Vector3d& from) {
  if (final_ramp_end_ < 0) final_ramp_end_ = t;
  const Eigen::Vector3d axis = (set_point - from).norm() > 0
                                   ? Eigen::Vector3d((set_point - from).normalized())
                                   : Eigen::Vector3d::UnitX();
  const double along = err.dot(axis);
  overshoot_ = std::max(overshoot_, along);
  // Reversals (gyration): sign changes of the along-track error outside a band of 2 % of the
  // approach's length.
  if (std::abs(along) > 0.02 * (set_point - from).norm()) {
    const double sign = along > 0 ? 1 : -1;
    if (along_sign_ != 0 && sign != along_sign_) ++reversals_;
    along_sign_ = sign;
  }
  if (err.norm() > tolerance_) {
    settle_ = -1;
  } else if (settle_ < 0) {
    settle_ = t;
  }
}

void RunMetrics::Finish(bool final_leg, int set_points, ServoSummary* s) const {
  s->overshoot_m = overshoot_;
  s->reversals = reversals_;
  s->final_error_m = errors_.empty() ? Eigen::Vector3d::Constant(NAN) : errors_.back();
  s->final_position_error_m = s->final_error_m.norm();
  if (final_leg) {
    s->converged = !s->diverged && settle_ >= 0;
    s->settling_time_s = s->converged ? settle_ - final_ramp_end_ : NAN;
    if (final_ramp_end_ >= 0) {
      const auto first = std::lower_bound(times_.begin(), times_.end(), final_ramp_end_);
      const std::vector<Eigen::Vector3d> tail(errors_.begin() + (first - times_.begin()),
                                              errors_.end());
      s->oscillating = !s->diverged && PersistentOscillation(tail, tolerance_);
    }
  } else {
    s->converged = !s->diverged && s->legs_completed >= set_points;
  }
  if (s->converged && final_leg) {
    Eigen::Vector3d acc = Eigen::Vector3d::Zero();
    int count = 0;
    for (size_t k = 0; k < errors_.size(); ++k) {
      if (times_[k] >= settle_) {
        acc += errors_[k].cwiseAbs2();
        ++count;
      }
    }
    if (count > 0) s->station_rms_m = (acc / count).cwiseSqrt();
  }
}

}  // namespace vergence::sim::internal
