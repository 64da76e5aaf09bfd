// The order of a board's points where a half turn maps the board onto itself (a checkerboard
// with cols + rows even, a symmetric circle grid, an asymmetric one with an even number of
// rows): a grid detector numbers such a board from either end, and one image cannot tell which
// (board_detect.h). The robot's tool orientations can, over the views of a recording:
//
// Prediction (a rig estimate with the board's pose on the tool, as calibrate --board writes):
//   each view's points are compared with the board's points projected through the camera at
//   the logged tool pose, in the detector's order and turned; the order whose mean distance is
//   under half the other's is kept.
// Consistency (otherwise): each view's board rotation A = cam_from_board by PnP (the rig's
//   intrinsics when given, else cv::calibrateCamera over the camera's views: focal length
//   and k1, the principal point at the image's centre; each view's own pose absorbs its
//   order).
//   Two views k, l of one camera numbered alike have angle(A_k A_l^T) = angle(Q_k Q_l^T) (the
//   tool's relative rotation; the camera's and the board-on-tool rotations cancel); if one is
//   turned, angle(A_k H A_l^T) does, H the half turn about the board's z. A pair where one of
//   the two agrees within max_angle_error_deg and the other is off by over twice that says
//   "alike" or "turned"; each camera's
//   views are numbered from the view with the most such pairs, along them; a view whose pairs
//   disagree with the numbering more often than they agree, or that no pair relates to the
//   others, is dropped. Cameras: for two views of one pose in cameras i and j, A^i A^j^T is
//   the constant rotation between the cameras if their numberings agree, and varies with the
//   tool's orientation if not; camera j is turned as a whole where that says so. Which end is
//   first is then the detector's for the most views (the board is the same either way).
// Views dropped say why; they are never numbered by guess.
#pragma once

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vergence/board/board.h"
#include "vergence/geometry/rig.h"
#include "vergence/io/motions_csv.h"

namespace vergence::calibration {

// One view of the board: its points in the detector's order (one of the two).
struct HalfTurnView {
  int sample = 0, camera = 0;
  std::vector<int> ids;
  std::vector<Eigen::Vector2d> pixels;
  int width = 0, height = 0;  // the image's size
};

struct HalfTurnOptions {
  // A rig estimate: with board_in_tool, the prediction; without, its intrinsics for PnP.
  std::optional<geometry::Rig> rig;
  std::optional<Eigen::Isometry3d> board_in_tool;  // p_in_tool = R p_in_board + t
  double max_angle_error_deg = 8.0;                // consistency: angles agree within this, and the
                                                   // other order is off by over twice it
};

struct HalfTurnDecision {
  bool turned = false;   // the ids are the half turn's of the detector's
  std::string rejected;  // "" when kept
};

struct HalfTurnResult {
  std::string method;                   // "prediction" or "consistency"
  std::vector<HalfTurnDecision> views;  // per input view
  int turned = 0, dropped = 0;
};

// For every board point (index), the index of the point a half turn about the board's centre
// puts in its place (itself at the centre). Throws InputError for a board that a half turn
// does not map onto its points.
std::vector<int> HalfTurnPartners(const board::Board& board);

// Decides the order of every view. `poses` needs orientations (its samples are the views'
// sample numbers). Throws InputError about "rig" for a rig without the views' cameras or
// their intrinsics (and extrinsics, for the prediction).
HalfTurnResult ResolveHalfTurns(const board::Board& board, const io::MotionLog& poses,
                                const std::vector<HalfTurnView>& views,
                                const HalfTurnOptions& options);

// The board's pose on the tool from a rig document's "board_in_tool" ({"R": 3 rows of 3,
// "t": 3}, as calibrate --board writes it); nullopt when it has none. Throws InputError naming
// `source` for one that is not a rotation and a translation.
std::optional<Eigen::Isometry3d> ReadBoardInTool(const nlohmann::json& rig_document,
                                                 const std::string& source);

}  // namespace vergence::calibration
