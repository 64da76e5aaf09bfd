// Pinhole camera with the OpenCV distortion model.
//
// Frames: W is the robot base. `R` is the camera-from-world rotation: its rows are the
// camera's x (image right), y (image down) and z (optical axis) axes expressed in W
// (the paper's R_i). `c` is the optical centre in W. A point r in W has camera
// coordinates p = R (r - c); OpenCV's translation is t = -R c.
// Normalised image coordinates: (p_x / p_z, p_y / p_z) (unit focal length).
// Pixels: distort the normalised point with (k1, k2, p1, p2, k3[, k4, k5, k6]), then
// apply K = [[fx, s, cx], [0, fy, cy], [0, 0, 1]].
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace vergence::geometry {

struct Camera {
  std::string name;
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  std::vector<double> distortion;                   // OpenCV order; empty = none
  int width = 0, height = 0;                        // 0 = image size unknown
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // cam_from_world rotation
  Eigen::Vector3d c = Eigen::Vector3d::Zero();      // optical centre in W
  bool has_intrinsics = false;
  bool has_extrinsics = false;

  Eigen::Vector3d PointInCam(const Eigen::Vector3d& r_in_W) const { return R * (r_in_W - c); }
  Eigen::Vector3d OpticalAxis() const { return R.row(2).transpose(); }
};

// Normalised projection of r; nullopt when the point is not in front (p_z <= 0).
std::optional<Eigen::Vector2d> ProjectNormalized(const Camera& cam, const Eigen::Vector3d& r_in_W);

// Applies the distortion model to a normalised point (no K).
Eigen::Vector2d Distort(const std::vector<double>& distortion, const Eigen::Vector2d& xy);

// Inverts Distort by fixed-point iteration (as cv::undistortPoints does); exact for
// an empty model.
Eigen::Vector2d Undistort(const std::vector<double>& distortion, const Eigen::Vector2d& xy_d);

// Normalised -> pixel (distortion then K) and pixel -> normalised.
Eigen::Vector2d NormalizedToPixel(const Camera& cam, const Eigen::Vector2d& xy);
Eigen::Vector2d PixelToNormalized(const Camera& cam, const Eigen::Vector2d& uv);

// Pixel projection; nullopt when behind the camera.
std::optional<Eigen::Vector2d> ProjectPixel(const Camera& cam, const Eigen::Vector3d& r_in_W);

// In front of the camera and, when the image size is known, inside the image less a margin:
// the pixel (u, v) in [m, width - m] x [m, height - m] for margin_px = m (without an image
// size the margin does not apply).
bool IsVisible(const Camera& cam, const Eigen::Vector3d& r_in_W, double margin_px = 0);

// Rotations about the coordinate axes (right-handed, radians).
Eigen::Matrix3d RotX(double a);
Eigen::Matrix3d RotY(double a);
Eigen::Matrix3d RotZ(double a);

}  // namespace vergence::geometry
