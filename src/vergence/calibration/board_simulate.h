// Simulated recordings of a calibration board on the tool (docs/method.md, "Simulated board
// recordings"): robot poses with ground truth and each camera's rendered 8-bit image of the
// board at each pose, for the board detectors (board_detect.h) to run on.
//
// Poses: as SimulateLog (simulate.h) with orientations, the tracked point being the board's
// centre: uniform in the box, the tool tilted by up to max_tilt_deg about a random axis from a
// base orientation that turns the board's front (z) to the cameras' mean centre and its y axis
// up in their images (against their mean image-down axis); then turned about the board's
// normal by an angle uniform in [-board_spin, board_spin] (the centre stays). The board's pose in W
// at sample k: W_from_board = (x_k, Q_k) * board_in_tool, p_in_tool = R p_in_board + t.
//
// Images: the printed page (board/draw.h: BoardTexture, the same shapes as the printed board)
// as a textured plane through each camera's model with its distortion (imaging/render.h), on a
// background of `background`; an optional occluder, a box fixed to the board (board frame,
// metres: e.g. a gripper finger or a clamp over part of the board), drawn in front of it; then
// the renderer's blur, gain and noise (imaging::Imaging). Deterministic for the seed: a view's
// noise is hashed from (seed, sample, camera).
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "vergence/board/board.h"
#include "vergence/calibration/simulate.h"
#include "vergence/geometry/rig.h"
#include "vergence/imaging/image_file.h"
#include "vergence/imaging/options.h"

namespace vergence::calibration {

struct BoardSimulateOptions {
  // samples, box, plan, max_tilt_deg, sample_period_s, seed as SimulateLog; orientations,
  // tool_offset and base_orientation are set from the board (see the file comment), the pixel
  // options (noise_px, outliers, drop) are not used.
  SimulateOptions poses;
  Eigen::Isometry3d board_in_tool = Eigen::Isometry3d::Identity();
  double board_spin =
      0;  // degrees: in-plane turn about the board's normal, uniform in [-spin, spin]
  imaging::Imaging imaging;  // blur, noise, gain, brightness (supersample: the disks' strips)
  int supersample = 8;       // S x S samples in a pixel across the board's edges, 1..32
  double black = 0.05, white = 0.85, background = 0.45;  // radiances, 0..1
  std::optional<Box> occluder;                           // board frame, metres; nullopt: none
  double occluder_reflectance = 0.25;
  // Throws InputError naming the field that is out of range.
  void Check() const;
};

// The poses of a board recording from the true rig (every camera needs intrinsics and
// extrinsics); BoardPoses is simulate.h's (partly_seen stays 0 here: the board's centre is
// uniform in the box, whatever the cameras see of it).
BoardPoses SimulateBoardPoses(const geometry::Rig& truth, const board::Board& board,
                              const BoardSimulateOptions& options);

// Camera `cam`'s image of the board at `world_from_board` (grey, the camera's image size);
// `view_seed` seeds its noise.
imaging::Image RenderBoardView(const geometry::Camera& cam, const board::Board& board,
                               const Eigen::Isometry3d& world_from_board,
                               const BoardSimulateOptions& options, uint64_t view_seed);

// The noise seed of sample `sample` in camera `camera` for the recording's seed.
uint64_t BoardViewSeed(uint64_t seed, int sample, int camera);

}  // namespace vergence::calibration
