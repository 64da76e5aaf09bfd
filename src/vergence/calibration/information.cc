#include "vergence/calibration/information.h"

#include <ceres/ceres.h>

#include "vergence/calibration/problem.h"

namespace vergence::calibration {

std::optional<Eigen::MatrixXd> ResidualJacobian(const geometry::Rig& rig,
                                                const CalibrationData& data,
                                                const Eigen::Vector3d& tool) {
  internal::State s;
  for (const geometry::Camera& cam : rig.cameras) {
    internal::CamState cs;
    cs.name = cam.name;
    cs.SetIntrinsics(cam);
    cs.SetPose(cam.R, cam.c);
    s.cams.push_back(cs);
  }
  s.tools.push_back({tool.x(), tool.y(), tool.z()});
  std::unique_ptr<ceres::Problem> problem = internal::BuildProblem(
      data, &s, std::vector<double>(data.observations.size(), 1.0), Loss::kNone, 1.0);
  const std::optional<ceres::CRSMatrix> crs =
      internal::FreeBlockJacobian(problem.get(), &s, data.has_orientations, true);
  if (!crs) return std::nullopt;
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(crs->num_rows, crs->num_cols);
  for (int r = 0; r < crs->num_rows; ++r) {
    for (int idx = crs->rows[r]; idx < crs->rows[r + 1]; ++idx) {
      out(r, crs->cols[idx]) = crs->values[idx];
    }
  }
  return out;
}

}  // namespace vergence::calibration
