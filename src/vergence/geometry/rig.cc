#include "vergence/geometry/rig.h"

#include <Eigen/LU>
#include <algorithm>
#include <charconv>
#include <cmath>

#include "vergence/util/error.h"
#include "vergence/util/grid.h"

namespace vergence::geometry {
namespace {
bool AllFinite(const Eigen::MatrixXd& m) { return m.allFinite(); }
}  // namespace

void ValidateRig(const Rig& rig, const std::string& source, const RigCheckOptions& options) {
  Require(!rig.cameras.empty(), "the rig has no cameras", source, 0, "cameras");
  for (size_t i = 0; i < rig.cameras.size(); ++i) {
    const Camera& cam = rig.cameras[i];
    const std::string field =
        "cameras[" + std::to_string(i) + "]" + (cam.name.empty() ? "" : " (" + cam.name + ")");
    Require(AllFinite(cam.K), "K must hold finite numbers", source, 0, field + ".K");
    Require(cam.K(0, 0) > 0 && cam.K(1, 1) > 0, "focal lengths K[0][0], K[1][1] must be > 0",
            source, 0, field + ".K");
    Require(cam.K(2, 0) == 0 && cam.K(2, 1) == 0 && cam.K(2, 2) == 1,
            "the last row of K must be [0, 0, 1]", source, 0, field + ".K");
    for (double d : cam.distortion) {
      Require(std::isfinite(d), "distortion coefficients must be finite", source, 0,
              field + ".distortion");
    }
    if (options.require_extrinsics) {
      Require(cam.has_extrinsics, "the camera has no pose (R and c are required here)", source, 0,
              field);
    }
    if (!cam.has_extrinsics) continue;
    Require(AllFinite(cam.R), "R must hold finite numbers", source, 0, field + ".R");
    Require(AllFinite(cam.c), "c must hold finite numbers", source, 0, field + ".c");
    const double orth =
        (cam.R * cam.R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    Require(orth <= options.orthonormal_tol,
            "R must be orthonormal (rows are the camera axes); max |R Rᵀ - I| is " +
                std::to_string(orth),
            source, 0, field + ".R");
    Require(std::abs(cam.R.determinant() - 1) <= options.orthonormal_tol,
            "R must be a rotation (det R = +1, right-handed axes), det R = " +
                std::to_string(cam.R.determinant()),
            source, 0, field + ".R");
  }
  for (size_t i = 0; i < rig.cameras.size(); ++i) {
    for (size_t j = i + 1; j < rig.cameras.size(); ++j) {
      // A camera is picked by name (--cameras, CAM.PARAM): two of one name would be ambiguous.
      Require(rig.cameras[i].name.empty() || rig.cameras[i].name != rig.cameras[j].name,
              "duplicate camera name '" + rig.cameras[j].name + "' (also cameras[" +
                  std::to_string(i) + "]); every camera needs its own name",
              source, 0, "cameras[" + std::to_string(j) + "].name");
      if (!rig.cameras[i].has_extrinsics || !rig.cameras[j].has_extrinsics) continue;
      const double d = (rig.cameras[i].c - rig.cameras[j].c).norm();
      Require(d > options.min_centre_distance,
              "cameras " + std::to_string(i + 1) + " and " + std::to_string(j + 1) +
                  " have coincident optical centres (distance " + std::to_string(d) +
                  " m); a stereo rig needs distinct centres",
              source, 0, "cameras[" + std::to_string(j) + "].c");
    }
  }
}

int FindCamera(const Rig& rig, const std::string& key) {
  for (size_t i = 0; i < rig.cameras.size(); ++i) {
    if (rig.cameras[i].name == key) return static_cast<int>(i);
  }
  if (!key.empty() && key.find_first_not_of("0123456789") == std::string::npos) {
    // from_chars: a number too large for a long is no camera (std::stol threw out_of_range).
    long idx = 0;
    const auto [end, ec] = std::from_chars(key.data(), key.data() + key.size(), idx);
    if (ec == std::errc() && idx >= 1 && idx <= static_cast<long>(rig.cameras.size())) {
      return static_cast<int>(idx - 1);
    }
  }
  return -1;
}

Rig SelectStereoPair(const Rig& rig, const std::string& names, const std::string& source) {
  if (names.empty()) {
    Require(rig.cameras.size() == 2,
            "stereo analysis needs exactly two cameras, the rig has " +
                std::to_string(rig.cameras.size()) + " (pick two with " + Param("cameras") +
                " A,B)",
            source, 0, "cameras");
    return rig;
  }
  const std::vector<std::string> parts = Split(names, ',');
  Require(parts.size() == 2, "cameras expects two camera names or numbers, got '" + names + "'");
  Rig out;
  for (const std::string& p : parts) {
    const int idx = FindCamera(rig, p);
    Require(idx >= 0, "no camera named '" + p + "' in the rig", source, 0, "cameras");
    out.cameras.push_back(rig.cameras[idx]);
  }
  Require(FindCamera(rig, parts[0]) != FindCamera(rig, parts[1]),
          "cameras names the same camera twice");
  return out;
}

void RequireSameCameraModel(const Rig& truth, const std::string& truth_source, const Rig& estimate,
                            const std::string& estimate_source) {
  const size_t n = std::min(truth.cameras.size(), estimate.cameras.size());
  for (size_t i = 0; i < n; ++i) {
    const bool t = truth.cameras[i].has_intrinsics, e = estimate.cameras[i].has_intrinsics;
    Require(t == e, "camera " + std::to_string(i + 1) + " ('" + estimate.cameras[i].name +
                        "') has intrinsics in " + (t ? truth_source : estimate_source) +
                        " but none in " + (t ? estimate_source : truth_source) +
                        ": give both rigs with K (a tf, URDF, MoveIt or easy_handeye2 file holds "
                        "poses only: merge it with the intrinsics, as vergence convert does with "
                        "the intrinsics file and the poses as its world)");
  }
}

TruthAndEstimate SelectTruthAndEstimate(const Rig& truth, const std::string& truth_source,
                                        const Rig& estimate, const std::string& estimate_source,
                                        const std::string& names) {
  TruthAndEstimate out{SelectStereoPair(truth, names, truth_source),
                       SelectStereoPair(estimate, names, estimate_source)};
  RequireSameCameraModel(out.truth, truth_source, out.estimate, estimate_source);
  return out;
}

}  // namespace vergence::geometry
