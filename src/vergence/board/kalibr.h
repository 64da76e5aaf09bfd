// Kalibr's calibration target files (YAML, "target_type": aprilgrid, checkerboard or
// circlegrid) as board options.
//   aprilgrid: tagCols, tagRows, tagSize (m), tagSpacing (ratio) -> apriltag-grid, tag36h11.
//   checkerboard: targetCols, targetRows (inner corners), rowSpacingMeters, colSpacingMeters
//     (equal: a board has one square) -> checkerboard of (targetCols + 1) x (targetRows + 1)
//     squares.
//   circlegrid: targetCols, targetRows, spacingMeters, asymmetricGrid (false only) -> circles.
#pragma once

#include <string>

#include "vergence/board/board.h"

namespace vergence::board {

// Throws InputError naming the file, its line and the key for a file that is not such a
// target.
BoardOptions ParseKalibrTarget(const std::string& text, const std::string& source);
BoardOptions ReadKalibrTarget(const std::string& path);

}  // namespace vergence::board
