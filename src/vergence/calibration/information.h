// The information a set of observations carries about a rig: the Jacobian of the calibration's
// own residuals (reprojection_error.h, the same Ceres problem as the solve: problem.h) with
// respect to the parameters of the covariance (calibrate.h: per camera rx, ry, rz, cx, cy, cz;
// then the tool point tool.x, tool.y, tool.z when the log has orientations), evaluated at a rig.
// The planner (planning/plan.h) asks for it to predict a calibration before it is recorded.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "vergence/calibration/calibrate.h"
#include "vergence/geometry/rig.h"

namespace vergence::calibration {

// Two rows per observation of `data` (u then v, in the order of data.observations), one column
// per parameter, at the cameras of `rig` (each with K, R and c) and the tracked point `tool` in
// the tool frame (zero without orientations: the logged position is the tracked point). The
// observed pixels are not used. nullopt when a camera has no observation (its block is free of
// any residual).
std::optional<Eigen::MatrixXd> ResidualJacobian(const geometry::Rig& rig,
                                                const CalibrationData& data,
                                                const Eigen::Vector3d& tool);

}  // namespace vergence::calibration
