// Why the closed-loop matrix M is or is not defined at a set point: the checks of
// control::Controller::Linearise, named. Plain types only, so the vectorised map kernels
// (compiled with other flags) can include it.
#pragma once

#include <cstdint>

namespace vergence::control {

// Why M is or is not defined at a point: the first of the linearisation's checks that fails,
// in the order they are made (a closed vocabulary: docs/formats.md, the map's `reason`).
enum class PointStatus : uint8_t {
  kOk = 0,                 // M is defined
  kBehindCamera,           // r not strictly in front of a true camera (behind it, in its focal
                           // plane, at its centre): it cannot be measured
  kSingularTriangulation,  // the controller's triangulation of r̂ is rank deficient (r on the
                           // baseline, the cameras at one place, a kept row parallel to a ray)
  kEstimateInFocalPlane,   // r̂ lies in an estimated camera's focal plane (Ĵ undefined)
  kSingularInteraction,    // the controller's matrix S (Ĵ₃ or ĴᵀĴ) is rank deficient at r̂
};
constexpr int kPointStatusCount = 5;
// The token of a status: ok, behind_camera, singular_triangulation, estimate_in_focal_plane,
// singular_interaction.
const char* ToString(PointStatus status);

// The status from the outcomes of the checks (true: passed), the first failure in Linearise's
// order. Bit masks instead of selects: a chain of `cond ? code : reason` compiles to branches
// that stop the map kernels' loops from vectorising, masks do not.
inline uint8_t FirstFailure(bool in_front, bool triangulated, bool estimate_defined,
                            bool interaction) {
  // fail_k - 1 is all ones when check k passed, zero when it failed; -fail_k the reverse.
  const int fail_front = !in_front, fail_tri = !triangulated, fail_est = !estimate_defined;
  int reason = static_cast<int>(PointStatus::kSingularInteraction) * !interaction;
  reason = (reason & (fail_est - 1)) |
           (static_cast<int>(PointStatus::kEstimateInFocalPlane) & -fail_est);
  reason = (reason & (fail_tri - 1)) |
           (static_cast<int>(PointStatus::kSingularTriangulation) & -fail_tri);
  reason =
      (reason & (fail_front - 1)) | (static_cast<int>(PointStatus::kBehindCamera) & -fail_front);
  return static_cast<uint8_t>(reason);
}

}  // namespace vergence::control
