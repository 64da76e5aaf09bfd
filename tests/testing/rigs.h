// Rigs and stereo views shared by the tests and benchmarks.
//
// PaperRig() is data/rigs/paper.json (the paper-like rig with intrinsics, cameras at
// x = 0.9 m looking toward -x). PlanarRig / PaperLikeRig build the same geometry in the
// simplest frame: cameras on the x axis looking along +z, no intrinsics.
#pragma once

#include <Eigen/Core>
#include <random>
#include <string>

#include "vergence/geometry/rig.h"
#include "vergence/geometry/stereo.h"

namespace vergence::testing {

// VERGENCE_SOURCE_DIR + "/" + rel.
std::string SourcePath(const std::string& rel);

// data/rigs/paper.json, read with io::ReadVergenceRig.
geometry::Rig PaperRig();

// The planar problem as a 3-D rig: cameras "left" at (-L/2, 0, 0) and "right" at
// (L/2, 0, 0), R = RotY(-theta) (optical axis turned toward +x for theta > 0).
geometry::Rig PlanarRig(double L, double theta_left, double theta_right);

// PlanarRig(0.3, 9.46 deg, -9.46 deg): 0.3 m baseline verging on (0, 0, 0.9).
geometry::Rig PaperLikeRig();

// A random two-camera rig near the paper-like one: centres ~0.3 m apart (+-2 cm), looking
// at a workspace ~0.9 m away, with small random rotations; extrinsics only.
geometry::Rig RandomRig(std::mt19937* rng);

// The views of a random rig drawn as RandomRig does; with `skew_rows`, each camera's
// projection rows are non-orthonormal (an intrinsics mismatch K_hat^-1 K).
geometry::StereoViews<double> RandomViews(std::mt19937* rng, bool skew_rows = false);

// A point in the box |x|, |y| <= half, |z - 0.9| <= half.
Eigen::Vector3d RandomPoint(std::mt19937* rng, double half = 0.15);

}  // namespace vergence::testing
