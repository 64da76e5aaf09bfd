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

}  // namespace vergence::geometry
