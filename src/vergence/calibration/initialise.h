// Initial camera poses from 3D-2D pairs, before the joint refinement.
//
// DLT: the 3×4 projection matrix P (pixels ~ P [r; 1]) from ≥ 6 pairs, Hartley-normalised,
// inside RANSAC (minimal sets of 6); P = K R [I | -c] by RQ decomposition (K with positive
// diagonal, skew set to 0, distortion none). PnP: cv::solvePnPRansac with known K and
// distortion, then cv::solvePnP (iterative) on the inliers.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "vergence/geometry/camera.h"

namespace cv {
class Mat;
}  // namespace cv

namespace vergence::calibration {

struct PoseInitOptions {
  double threshold_px = 8.0;  // RANSAC inlier threshold
  int iterations = 300;
  uint64_t seed = 1;
};

// Intrinsics and pose from nothing. nullopt when the points are degenerate (coplanar,
// collinear, fewer than 6) or no consistent model is found. `inliers` (optional) per pair.
std::optional<geometry::Camera> InitialiseDlt(const std::vector<Eigen::Vector3d>& points,
                                              const std::vector<Eigen::Vector2d>& pixels,
                                              const PoseInitOptions& options,
                                              std::vector<uint8_t>* inliers = nullptr);

// The camera of an OpenCV pose (cv::solvePnP, cv::calibrateCamera: x_cam = R x + t with
// R = Rodrigues(rvec)): `intrinsics` with that R, c = −Rᵀ t and has_extrinsics set. rvec, tvec:
// 3 doubles each (CV_64F).
geometry::Camera CameraFromOpenCvPose(const geometry::Camera& intrinsics, const cv::Mat& rvec,
                                      const cv::Mat& tvec);

// The pose of a camera with known intrinsics (`intrinsics.K`, `.distortion`).
std::optional<geometry::Camera> InitialisePnp(const geometry::Camera& intrinsics,
                                              const std::vector<Eigen::Vector3d>& points,
                                              const std::vector<Eigen::Vector2d>& pixels,
                                              const PoseInitOptions& options,
                                              std::vector<uint8_t>* inliers = nullptr);

}  // namespace vergence::calibration
