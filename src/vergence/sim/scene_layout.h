// Where the servo scene's disks are: the target disk faces the cameras with its corner A
// at the goal and extends left and down in the images; the robot's disk hangs from the
// robot point (its corner 0) and extends right and up, so the two corners meet without
// the disks overlapping. "Facing": the front normal points from the goal to the midpoint
// of the cameras; "up" is W's z axis made orthogonal to it (W's x axis when z is nearly
// along the normal); "right" = up × normal. The robot holds its disk at a fixed
// orientation (a Cartesian positioner does not rotate).
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>

#include "vergence/geometry/rig.h"
#include "vergence/imaging/scene.h"

namespace vergence::sim {

// Target features, in the order of SetPoint::w (sim/servo_loop.h).
enum TargetFeature { kCornerA = 0, kCornerB = 1, kCornerD = 2 };
constexpr int kTargetFeatures = 3;
// Tracked features: 0 = the robot corner, 1 + TargetFeature = the target corners.
constexpr int kFeatures = 1 + kTargetFeatures;

// One frame's features seen by both cameras ([feature][camera]; nullopt: not found), in
// normalised coordinates of the estimate.
using OptVec2 = std::optional<Eigen::Vector2d>;
using Measurement = std::array<std::array<OptVec2, 2>, kFeatures>;
// The front-corner index (imaging::Disk) of each feature on its disk.
constexpr std::array<int, kFeatures> kFeatureCorner = {0, 0, 1, 3};

constexpr double kDiskSideU = 0.094;  // 3.5-inch floppy disk: 94 mm along its top edge
constexpr double kDiskSideV = 0.090;  // 90 mm along its side edge

struct SceneLayout {
  SceneLayout(const geometry::Rig& rig, const Eigen::Vector3d& goal);

  Eigen::Vector3d normal, up, right;
  imaging::Disk target;
  imaging::Disk RobotDisk(const Eigen::Vector3d& robot_point) const;
  // The target corners A (the goal), B (along the top edge) and D (along the side edge).
  std::array<Eigen::Vector3d, 3> TargetFeatures() const;
  // The disk a feature lies on (the robot's for feature 0).
  imaging::Disk FeatureDisk(int feature, const Eigen::Vector3d& robot_point) const {
    return feature == 0 ? RobotDisk(robot_point) : target;
  }
};

}  // namespace vergence::sim
