// The clock offset δ between the images and the robot (docs/method.md, "Clock offset"). An
// image stamped t saw the tool where the robot's trajectory is at t + δ: a log recorded while
// the robot moves at speed v puts every tracked point v·δ from where it was, and biases the
// calibration by about that much. With the trajectory at the robot's own rate (robot.csv) δ
// is one more parameter of the calibration:
//   - the residual of an observation evaluates the trajectory's interpolant (trajectory.h)
//     at t + δ with Ceres jets, so the solver gets dδ (TimedReprojectionError);
//   - δ starts from the cross-correlation of two speed profiles that need no calibration: the
//     tracked points' image speed between consecutive images and the tool speed over the same
//     interval shifted by δ (InitialTimeOffset), searched over |δ| <= the bound;
//   - δ's σ comes with the covariance; its effect on the centres is their first-order
//     sensitivity to δ (TimeOffsetFigures).
// A log where the robot is still at every image (stop-and-go) determines nothing about δ
// and is refused when δ is to be estimated.
#pragma once

#include <ceres/autodiff_cost_function.h>

#include <Eigen/Core>
#include <array>
#include <vector>

#include "vergence/calibration/calibrate.h"
#include "vergence/calibration/reprojection_error.h"
#include "vergence/calibration/trajectory.h"

namespace vergence::calibration {

// The reprojection error of an image stamped `t` with the tool pose from the trajectory at
// t + δ. Blocks: q[4], c[3], k[4], d[5] (as FullReprojectionError; held constant when the
// intrinsics are known), p[3] (the tracked point in the tool frame; constant and unused
// without orientations, where the tool origin is the tracked point), δ[1] (s).
class TimedReprojectionError {
 public:
  TimedReprojectionError(const Eigen::Vector2d& observed, const TrajectoryInterpolant* trajectory,
                         double t, bool oriented, double skew, const std::array<double, 3>& k456)
      : observed_(observed),
        trajectory_(trajectory),
        t_(t),
        oriented_(oriented),
        skew_(skew),
        k456_(k456) {}

  template <typename T>
  bool operator()(const T* q, const T* c, const T* k, const T* d5, const T* p_in_tool,
                  const T* delta, T* residuals) const {
    T x[3], tool[4];
    trajectory_->PoseAt(T(t_) + delta[0], x, tool);
    T r[3] = {x[0], x[1], x[2]};
    if (oriented_) {
      T rotated[3];
      ceres::UnitQuaternionRotatePoint(tool, p_in_tool, rotated);
      for (int j = 0; j < 3; ++j) r[j] += rotated[j];
    }
    FreeIntrinsicsResidual(q, c, k, d5, skew_, k456_, r, observed_, residuals);
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector2d& observed,
                                     const TrajectoryInterpolant* trajectory, double t,
                                     bool oriented, double skew,
                                     const std::array<double, 3>& k456) {
    return new ceres::AutoDiffCostFunction<TimedReprojectionError, 2, 4, 3, 4, 5, 3, 1>(
        new TimedReprojectionError(observed, trajectory, t, oriented, skew, k456));
  }

 private:
  Eigen::Vector2d observed_;
  const TrajectoryInterpolant* trajectory_;
  double t_;
  bool oriented_;
  double skew_;
  std::array<double, 3> k456_;
};

// The start of δ: the δ in [-max_s, max_s] (1 ms steps, refined by a parabola through the
// best three) that maximises the Pearson correlation between the mean image speed of the
// tracked points between consecutive samples (px/s, over the cameras and points seen in
// both) and the tool's speed over the same interval shifted by δ (m/s).
struct SpeedCorrelation {
  double seconds = 0.0;
  double correlation = NAN;
  int intervals = 0;  // consecutive sample pairs used
};
SpeedCorrelation InitialTimeOffset(const CalibrationData& data, double max_s);

// The RMS tool speed (m/s) and angular speed (rad/s) at the samples' stamps.
Eigen::Vector2d SpeedAtImages(const CalibrationData& data);

// The checks before a calibration with a trajectory (InputError naming the file, line and
// field): every observed sample's stamp, widened by |δ| <= max_time_offset_s (kEstimate) or
// shifted by δ (kFixed), inside the trajectory; with kEstimate, no board and a robot that
// moves at the images (else: "use time_offset none").
void CheckTimeOffsetInput(const CalibrationData& data, const CalibrateOptions& options);

// The data with the poses of the trajectory at t + seconds (kFixed).
CalibrationData WithPosesAt(const CalibrationData& data, double seconds);

}  // namespace vergence::calibration

namespace vergence::calibration::internal {
struct State;
// The figures of `out` (calibrate.h, TimeOffsetResult) at the final solution `s` of `summary`
// over the inliers `use`: the first-order sensitivity of each centre to δ, and, when δ was
// not estimated, the offset the data point to. `out->mode` and `out->seconds` set by the
// caller; false when the Jacobian cannot be evaluated or is singular (the figures stay NaN).
bool TimeOffsetFigures(const CalibrationData& data, const State& s, const std::vector<uint8_t>& use,
                       const CalibrateSummary& summary, TimeOffsetResult* out);
}  // namespace vergence::calibration::internal
