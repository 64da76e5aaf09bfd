#include "vergence/sim/scene_layout.h"

#include <Eigen/Geometry>
#include <cmath>

#include "vergence/util/error.h"

namespace vergence::sim {

SceneLayout::SceneLayout(const geometry::Rig& rig, const Eigen::Vector3d& goal) {
  Require(rig.cameras.size() == 2, "the servo scene needs a two-camera rig");
  const Eigen::Vector3d mid = 0.5 * (rig.cameras[0].c + rig.cameras[1].c);
  Require((mid - goal).norm() > 1e-6, "the goal coincides with the cameras' midpoint");
  normal = (mid - goal).normalized();
  Eigen::Vector3d ref = Eigen::Vector3d::UnitZ();
  if (std::abs(ref.dot(normal)) > 0.95) ref = Eigen::Vector3d::UnitX();
  up = (ref - ref.dot(normal) * normal).normalized();
  right = up.cross(normal);
  target.corner0 = goal;
  target.edge_u = -kDiskSideU * right;
  target.edge_v = -kDiskSideV * up;
}

imaging::Disk SceneLayout::RobotDisk(const Eigen::Vector3d& robot_point) const {
  imaging::Disk d = target;
  d.corner0 = robot_point;
  d.edge_u = kDiskSideU * right;
  d.edge_v = kDiskSideV * up;
  return d;
}

std::array<Eigen::Vector3d, 3> SceneLayout::TargetFeatures() const {
  return {target.corner0, target.corner0 + target.edge_u, target.corner0 + target.edge_v};
}

}  // namespace vergence::sim
