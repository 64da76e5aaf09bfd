// Reductions Π: R⁴ -> R³ of the stereo measurement, and the controller's Jacobian.
//
//   drop1..drop4  Π deletes one row of y = (y_1x, y_1y, y_2x, y_2y); the paper deletes
//                 row 4 (y_2y) for near-parallel cameras. J = Π J_g (3×3). The robot
//                 point is triangulated with the same three rows (square solve).
//   position      Π(y) = (AᵀA)⁻¹Aᵀb, the least-squares triangulated point (eq. 18); its
//                 Jacobian is dΠ/dy · J_g.
//   full          no reduction: the 4-row law u = -(JᵀJ)⁻¹Jᵀ e (eq. 6), with the
//                 least-squares point.
#pragma once

#include <string>
#include <vector>

namespace vergence::control {

enum class Reduction { kDrop1, kDrop2, kDrop3, kDrop4, kPosition, kFull };

// Row deleted by a drop reduction (0..3), or -1 for position and full. The rows it keeps, in
// order: geometry::kKeptRows[DroppedRow(p)] (geometry/stereo_constants.h).
int DroppedRow(Reduction p);

// Row dropped when triangulating the robot point: the same as DroppedRow, -1 (least
// squares over all four rows) for position and full.
inline int TriangulationDropRow(Reduction p) { return DroppedRow(p); }

std::string ToString(Reduction p);

// "drop1".."drop4", "position", "full"; throws InputError otherwise.
Reduction ParseReduction(const std::string& text);

// Every reduction's name, in the order above.
std::vector<std::string> ReductionNames();

}  // namespace vergence::control
