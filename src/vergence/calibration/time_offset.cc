#include "vergence/calibration/time_offset.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "vergence/calibration/problem.h"
#include "vergence/util/error.h"
#include "vergence/util/format.h"
#include "vergence/util/statistics.h"

namespace vergence::calibration {
namespace {

// The samples with at least one observation.
std::vector<uint8_t> ObservedSamples(const CalibrationData& data) {
  std::vector<uint8_t> seen(data.sample_times.size(), 0);
  for (const CalibrationObservation& o : data.observations) seen[o.sample] = 1;
  return seen;
}

double Pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  double ma = 0, mb = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    ma += a[k];
    mb += b[k];
  }
  ma /= n;
  mb /= n;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    sab += (a[k] - ma) * (b[k] - mb);
    saa += (a[k] - ma) * (a[k] - ma);
    sbb += (b[k] - mb) * (b[k] - mb);
  }
  return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : NAN;
}

}  // namespace

SpeedCorrelation InitialTimeOffset(const CalibrationData& data, double max_s) {
  SpeedCorrelation out;
  if (!data.trajectory) return out;
  const TrajectoryInterpolant& tr = *data.trajectory;
  std::map<std::tuple<int, int, int>, Eigen::Vector2d> uv;
  for (const CalibrationObservation& o : data.observations)
    uv[{o.sample, o.camera, o.point}] = o.uv;
  const int n = static_cast<int>(data.sample_times.size());
  std::vector<double> dts;
  for (int k = 0; k + 1 < n; ++k) dts.push_back(data.sample_times[k + 1] - data.sample_times[k]);
  if (dts.empty()) return out;
  const double median_dt = util::UpperMedian(dts);
  // The image speed of every interval with a point seen at both ends.
  std::vector<int> first;
  std::vector<double> image_speed;
  for (int k = 0; k + 1 < n; ++k) {
    const double dt = data.sample_times[k + 1] - data.sample_times[k];
    if (!(dt > 0) || dt > 3 * median_dt) continue;
    double sum = 0;
    int count = 0;
    for (auto it = uv.lower_bound({k, 0, 0}); it != uv.end() && std::get<0>(it->first) == k; ++it) {
      const auto next = uv.find({k + 1, std::get<1>(it->first), std::get<2>(it->first)});
      if (next == uv.end()) continue;
      sum += (next->second - it->second).norm() / dt;
      ++count;
    }
    if (count == 0) continue;
    first.push_back(k);
    image_speed.push_back(sum / count);
  }
  out.intervals = static_cast<int>(first.size());
  if (out.intervals < 3) return out;
  constexpr double kStep = 1e-3;
  const int steps = static_cast<int>(std::floor(max_s / kStep));
  std::vector<double> corr(2 * steps + 1, NAN);
  std::vector<double> tool_speed(first.size());
  int best = -1;
  for (int j = 0; j <= 2 * steps; ++j) {
    const double delta = (j - steps) * kStep;
    for (size_t m = 0; m < first.size(); ++m) {
      const double t0 = data.sample_times[first[m]], t1 = data.sample_times[first[m] + 1];
      tool_speed[m] = (tr.PositionAt(t1 + delta) - tr.PositionAt(t0 + delta)).norm() / (t1 - t0);
    }
    corr[j] = Pearson(image_speed, tool_speed);
    if (std::isfinite(corr[j]) && (best < 0 || corr[j] > corr[best])) best = j;
  }
  if (best < 0) return out;
  double offset = 0;
  if (best > 0 && best < 2 * steps && std::isfinite(corr[best - 1]) &&
      std::isfinite(corr[best + 1])) {
    const double a = corr[best - 1], b = corr[best], c = corr[best + 1];
    const double den = a - 2 * b + c;
    if (den < 0) offset = std::clamp(0.5 * (a - c) / den, -0.5, 0.5);
  }
  out.seconds = std::clamp((best - steps + offset) * kStep, -max_s, max_s);
  out.correlation = corr[best];
  return out;
}

Eigen::Vector2d SpeedAtImages(const CalibrationData& data) {
  if (!data.trajectory) return Eigen::Vector2d::Constant(NAN);
  const std::vector<uint8_t> seen = ObservedSamples(data);
  double v2 = 0, w2 = 0;
  int count = 0;
  for (size_t k = 0; k < seen.size(); ++k) {
    if (!seen[k]) continue;
    v2 += data.trajectory->VelocityAt(data.sample_times[k]).squaredNorm();
    const double w = data.trajectory->AngularSpeedAt(data.sample_times[k]);
    w2 += w * w;
    ++count;
  }
  if (count == 0) return Eigen::Vector2d::Constant(NAN);
  return Eigen::Vector2d(std::sqrt(v2 / count), std::sqrt(w2 / count));
}

void CheckTimeOffsetInput(const CalibrationData& data, const CalibrateOptions& options) {
  const TimeOffsetMode mode = options.time_offset.mode;
  Require(mode == TimeOffsetMode::kNone || data.trajectory != nullptr, Parameter{"trajectory"},
          "a clock offset (" + Param("time_offset") + " " + ToString(mode) +
              ") needs the robot's trajectory at its own rate (robot.csv, as import-recording "
              "writes it)");
  if (!data.trajectory) return;
  const TrajectoryInterpolant& tr = *data.trajectory;
  const std::string& traj = tr.trajectory().source;
  const std::string& log = data.log_source.empty() ? data.source : data.log_source;
  VERGENCE_CHECK(data.sample_times.size() == data.positions.size(),
                 "calibration data without the samples' stamps");
  const std::vector<uint8_t> seen = ObservedSamples(data);
  const double widen = mode == TimeOffsetMode::kEstimate ? options.max_time_offset_s : 0.0;
  const double shift = mode == TimeOffsetMode::kFixed ? options.time_offset.seconds : 0.0;
  int previous = -1;
  for (size_t k = 0; k < seen.size(); ++k) {
    const double t = data.sample_times[k];
    const int line = k < data.sample_lines.size() ? data.sample_lines[k] : 0;
    Require(std::isfinite(t), "expected a finite stamp (s)", log, line, "t");
    if (previous >= 0) {
      Require(t > data.sample_times[previous],
              util::Format("stamps must increase to interpolate the trajectory: %.9f s after "
                           "%.9f s",
                           t, data.sample_times[previous]),
              log, line, "t");
    }
    previous = static_cast<int>(k);
    if (!seen[k]) continue;
    const double lo = t + shift - widen, hi = t + shift + widen;
    Require(lo >= tr.first_time() && hi <= tr.last_time(),
            util::Format("the stamp %.9f s", t) +
                (mode == TimeOffsetMode::kEstimate
                     ? util::Format(" ± %g s (", widen) + Param("max_time_offset") + ")"
                 : mode == TimeOffsetMode::kFixed ? util::Format(" %+g s", shift)
                                                  : std::string()) +
                util::Format(" is outside the trajectory %s, which covers %.9f .. %.9f s",
                             traj.c_str(), tr.first_time(), tr.last_time()),
            log, line, "t");
  }
  if (mode != TimeOffsetMode::kEstimate) return;
  Require(data.board_points.empty(), Parameter{"time_offset"},
          "estimate is not available with a board; give the offset in seconds or none");
  const Eigen::Vector2d speed = SpeedAtImages(data);
  Require(!(speed[0] < options.min_time_offset_speed_m_s &&
            speed[1] < options.min_time_offset_angular_speed),
          Parameter{"time_offset"},
          util::Format("estimate: the robot is still at every image (RMS tool speed %.3g m/s, "
                       "%.3g rad/s at the image stamps, below %g m/s and %g rad/s), so the "
                       "images pin nothing about the clock offset; a stop-and-go log needs "
                       "none: use ",
                       speed[0], speed[1], options.min_time_offset_speed_m_s,
                       options.min_time_offset_angular_speed) +
              Param("time_offset") + " none");
}

CalibrationData WithPosesAt(const CalibrationData& data, double seconds) {
  CalibrationData out = data;
  if (!data.trajectory) return out;
  for (size_t k = 0; k < out.positions.size(); ++k) {
    const double t = data.sample_times[k] + seconds;
    out.positions[k] = data.trajectory->PositionAt(t);
    if (data.has_orientations) out.orientations[k] = data.trajectory->OrientationAt(t);
  }
  return out;
}

namespace internal {

bool TimeOffsetFigures(const CalibrationData& data, const State& s, const std::vector<uint8_t>& use,
                       const CalibrateSummary& summary, TimeOffsetResult* out) {
  if (!data.trajectory) return false;
  const bool estimated = out->mode == TimeOffsetMode::kEstimate;
  State w = s;
  w.time_offset_free = true;
  w.time_offset[0] = out->seconds;
  w.max_time_offset = std::abs(out->seconds) + 1.0;
  std::unique_ptr<ceres::Problem> problem =
      BuildProblem(data, &w, std::vector<double>(use.begin(), use.end()), Loss::kNone, 1.0);
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks.clear();
  for (double* b : FreeBlocks(&w, data.has_orientations)) {
    if (!problem->HasParameterBlock(b)) return false;
    eo.parameter_blocks.push_back(b);
  }
  eo.apply_loss_function = false;
  std::vector<double> residuals;
  ceres::CRSMatrix crs;
  if (!problem->Evaluate(eo, nullptr, &residuals, nullptr, &crs)) return false;
  std::vector<std::string> names = summary.parameter_names;
  if (!estimated) names.push_back("time_offset");
  const int n = crs.num_cols;
  if (n != static_cast<int>(names.size())) return false;
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, n);
  for (int r = 0; r < crs.num_rows; ++r) {
    for (int p = crs.rows[r]; p < crs.rows[r + 1]; ++p) J(r, crs.cols[p]) = crs.values[p];
  }
  const Eigen::Map<const Eigen::VectorXd> res(residuals.data(), residuals.size());
  // Column scaling keeps the normal equations of radians, metres, pixels and seconds sane.
  Eigen::VectorXd scale = J.colwise().norm().transpose();
  for (int c = 0; c < n; ++c) scale[c] = scale[c] > 0 ? 1.0 / scale[c] : 1.0;
  const Eigen::MatrixXd Js = J * scale.asDiagonal();
  const Eigen::MatrixXd A = Js.transpose() * Js;
  const Eigen::LDLT<Eigen::MatrixXd> full(A);
  const Eigen::LDLT<Eigen::MatrixXd> rest(A.topLeftCorner(n - 1, n - 1));
  if (full.info() != Eigen::Success || rest.info() != Eigen::Success ||
      !(full.vectorD().minCoeff() > 0) || !(rest.vectorD().minCoeff() > 0)) {
    return false;
  }
  // dθ/dδ with δ held: -(JθᵀJθ)⁻¹ Jθᵀ j, in SI units (per second).
  const Eigen::VectorXd g =
      -(rest.solve(A.topRightCorner(n - 1, 1))).cwiseProduct(scale.head(n - 1)) / scale[n - 1];
  const double sigma = summary.sigma_px;
  double shift = 0;  // δ's error (s) whose effect is reported
  if (estimated) {
    shift = out->std_s;
  } else {
    const Eigen::VectorXd step = -full.solve(Js.transpose() * res).cwiseProduct(scale);
    Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
    e[n - 1] = 1.0;
    out->indicated_s = out->seconds + step[n - 1];
    out->indicated_std_s = sigma * std::sqrt(full.solve(e)[n - 1]) * scale[n - 1];
    shift = step[n - 1];
  }
  out->sensitivity_mm_per_ms.clear();
  out->effect_mm.clear();
  for (const geometry::Camera& cam : summary.rig.cameras) {
    const auto it = std::find(names.begin(), names.end(), cam.name + ".cx");
    if (it == names.end()) return false;
    const int c = static_cast<int>(it - names.begin());
    // m per s is mm per ms.
    const double sens = g.segment<3>(c).norm();
    out->sensitivity_mm_per_ms.push_back(sens);
    out->effect_mm.push_back(sens * std::abs(shift) * 1e3);
  }
  return true;
}

}  // namespace internal
}  // namespace vergence::calibration
