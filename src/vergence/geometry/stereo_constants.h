// Constants shared by the Eigen geometry code and the plain-scalar grid kernels.
#pragma once

namespace vergence::geometry {

// Relative tolerance for rank loss of a square system: |det| below kRankTol times the
// product of the row norms.
inline constexpr double kRankTol = 1e-10;
// The same for the least-squares triangulation: |det AᵀA| below kLeastSquaresRankTol times
// ‖AᵀA‖_F³. Forming AᵀA squares the condition number, so where A is rank deficient (two
// cameras at one centre) det AᵀA is rounding noise of about 1e-19 ‖AᵀA‖³, not 0; the
// tolerance sits above that noise (kRankTol² = 1e-20 did not, and such points were valid).
// Rigs a millimetre apart at a metre give about 1e-7 and stay valid.
inline constexpr double kLeastSquaresRankTol = 1e-16;

// The rows of the stereo measurement y = (y_1x, y_1y, y_2x, y_2y) that a square solve without
// row `drop` (0..3) keeps, in order: kKeptRows[drop][j], j < 3. The one table of the drop-row
// reductions drop1..drop4 (control/reduction.h) and the drop-row triangulation (stereo.h).
inline constexpr int kKeptRows[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};

}  // namespace vergence::geometry
