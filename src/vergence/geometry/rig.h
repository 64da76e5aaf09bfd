// A rig: an ordered list of cameras (camera 1 is cameras[0]).
#pragma once

#include <string>
#include <vector>

#include "vergence/geometry/camera.h"

namespace vergence::geometry {

struct Rig {
  std::vector<Camera> cameras;
};

struct RigCheckOptions {
  double orthonormal_tol = 1e-6;      // |R Rᵀ - I| (max entry) and |det R - 1|
  double min_centre_distance = 1e-9;  // metres between any two centres
  bool require_extrinsics = true;
};

// Validates a rig: finite numbers, orthonormal right-handed R, distinct centres,
// positive focal lengths. Throws InputError naming `source` (a file) and the camera.
void ValidateRig(const Rig& rig, const std::string& source, const RigCheckOptions& options = {});

// Picks the two cameras of a stereo rig. `names` empty: the rig must have exactly two
// cameras. Otherwise two names (or 1-based indices) separated by a comma.
Rig SelectStereoPair(const Rig& rig, const std::string& names, const std::string& source);

// Index of a camera by name or 1-based number; -1 when absent.
int FindCamera(const Rig& rig, const std::string& name_or_index);

// The true rig and the estimate describe their cameras alike: a camera with intrinsics in one
// and none in the other (a tf or URDF file holds poses only) would compare pixels with
// normalised coordinates. InputError naming both sources and the camera.
void RequireSameCameraModel(const Rig& truth, const std::string& truth_source, const Rig& estimate,
                            const std::string& estimate_source);

// The two rigs of a closed-loop analysis, the true one and the controller's calibration: the
// stereo pair of each (SelectStereoPair with the same `names`), checked to describe their
// cameras alike (RequireSameCameraModel). The commands and the Python module take every
// truth/estimate pair through it.
struct TruthAndEstimate {
  Rig truth, estimate;
};
TruthAndEstimate SelectTruthAndEstimate(const Rig& truth, const std::string& truth_source,
                                        const Rig& estimate, const std::string& estimate_source,
                                        const std::string& names);

}  // namespace vergence::geometry
