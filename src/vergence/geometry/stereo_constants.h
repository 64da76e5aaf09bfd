// Constants shared by the Eigen geometry code and the plain-scalar grid kernels.
#pragma once

namespace vergence::geometry {

// Relative tolerance for rank loss: |det| below kRankTol times the product of the
// row norms (square) or below kRankTol² times ‖AᵀA‖_F³ (least squares).
inline constexpr double kRankTol = 1e-10;

}  // namespace vergence::geometry
