// Stereo projection g (eq. 1), its Jacobian J_g (eq. 5) and triangulation (eq. 13-16).
//
// A `View` is what the analysis needs of one camera: projection rows P = [a; b; z]
// and the optical centre c. The normalised measurement of r is
//     y = (a·(r - c) / z·(r - c),  b·(r - c) / z·(r - c)).
// For a camera with rotation R, P = R (a = x axis, b = y axis, z = optical axis).
// When the controller normalises pixels with intrinsics K̂ that differ from the true
// K, the measurement it sees is that of P = K̂⁻¹ K R (the same z row), so one
// mechanism covers extrinsic and focal/principal-point errors.
//
// g(r) = (y_1x, y_1y, y_2x, y_2y). With D_i = z_i·(r - c_i), row (i, a) of J_g is
//     (a_i D_i - (a_i·(r - c_i)) z_i)ᵀ / D_i²       (eq. 5, for any rows a, b).
// Triangulation: A(y) r = b(y), row (i, a) = y_ia z_iᵀ - a_iᵀ, b = row · c_i (eq. 14-15).
// All functions are templated on the scalar (double, ceres::Jet).
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <array>
#include <cmath>

#include "vergence/geometry/rig.h"
#include "vergence/geometry/stereo_constants.h"

namespace vergence::geometry {

template <typename T>
struct View {
  Eigen::Matrix<T, 3, 3> P = Eigen::Matrix<T, 3, 3>::Identity();  // rows a, b, z
  Eigen::Matrix<T, 3, 1> c = Eigen::Matrix<T, 3, 1>::Zero();
};

template <typename T>
using StereoViews = std::array<View<T>, 2>;

// Views of a stereo rig as seen by a controller that normalises pixels with the
// intrinsics of `normalising` (pass the rig itself for exact intrinsics).
StereoViews<double> MakeViews(const Rig& rig, const Rig& normalising);
inline StereoViews<double> MakeViews(const Rig& rig) { return MakeViews(rig, rig); }

// g(r) and, when asked, J_g(r). Returns false (outputs unspecified) when r is not
// strictly in front of both views (D_i <= 0). With `require_in_front` false only
// D_i = 0 is rejected: the formulas hold on both sides of a camera's focal plane, which
// the closed-loop analysis needs for a triangulated estimate r̂ behind a camera.
template <typename T>
bool StereoProject(const StereoViews<T>& v, const Eigen::Matrix<T, 3, 1>& r,
                   Eigen::Matrix<T, 4, 1>* y, Eigen::Matrix<T, 4, 3>* d_y_d_r = nullptr,
                   bool require_in_front = true) {
  for (int i = 0; i < 2; ++i) {
    const Eigen::Matrix<T, 3, 1> p = v[i].P * (r - v[i].c);
    if (require_in_front ? !(p(2) > T(0)) : !(p(2) != T(0))) return false;
    const T inv_d = T(1) / p(2);
    (*y)(2 * i) = p(0) * inv_d;
    (*y)(2 * i + 1) = p(1) * inv_d;
    if (d_y_d_r) {
      const T inv_d2 = inv_d * inv_d;
      for (int k = 0; k < 2; ++k) {
        d_y_d_r->row(2 * i + k) = (v[i].P.row(k) * p(2) - p(k) * v[i].P.row(2)) * inv_d2;
      }
    }
  }
  return true;
}

// The linear system A(y) r = b(y) of eq. (13)-(15).
template <typename T>
void TriangulationSystem(const StereoViews<T>& v, const Eigen::Matrix<T, 4, 1>& y,
                         Eigen::Matrix<T, 4, 3>* A, Eigen::Matrix<T, 4, 1>* b) {
  for (int i = 0; i < 2; ++i) {
    for (int k = 0; k < 2; ++k) {
      const int row = 2 * i + k;
      A->row(row) = y(row) * v[i].P.row(2) - v[i].P.row(k);
      (*b)(row) = A->row(row).dot(v[i].c);
    }
  }
}

// Triangulates y. `drop_row` in 0..3 solves the square system without that row;
// -1 solves all four rows in the least-squares sense (eq. 16). Returns false when the
// system is rank deficient (r collinear with the centres, coincident centres).
template <typename T>
bool Triangulate(const StereoViews<T>& v, const Eigen::Matrix<T, 4, 1>& y, int drop_row,
                 Eigen::Matrix<T, 3, 1>* r) {
  using std::abs;
  using std::sqrt;
  Eigen::Matrix<T, 4, 3> A;
  Eigen::Matrix<T, 4, 1> b;
  TriangulationSystem(v, y, &A, &b);
  Eigen::Matrix<T, 3, 3> N;
  Eigen::Matrix<T, 3, 1> rhs;
  T scale;
  if (drop_row >= 0) {
    for (int j = 0; j < 3; ++j) {
      N.row(j) = A.row(kKeptRows[drop_row][j]);
      rhs(j) = b(kKeptRows[drop_row][j]);
    }
    scale = N.row(0).norm() * N.row(1).norm() * N.row(2).norm() * T(kRankTol);
  } else {
    N = A.transpose() * A;
    rhs = A.transpose() * b;
    const T f = N.norm();
    scale = f * f * f * T(kLeastSquaresRankTol);
  }
  const T det = N.determinant();
  if (!(abs(det) > scale)) return false;
  *r = N.inverse() * rhs;
  return true;
}

// Derivative of the least-squares triangulation r̂(y) = (AᵀA)⁻¹Aᵀb (all four rows)
// with respect to y, at y (3×4). Column j: (AᵀA)⁻¹ (-z_i res_j - A_jᵀ D̂_j), with
// res = A r̂ - b and D̂_j = z_i·(r̂ - c_i). Returns false when rank deficient.
template <typename T>
bool TriangulationJacobian(const StereoViews<T>& v, const Eigen::Matrix<T, 4, 1>& y,
                           Eigen::Matrix<T, 3, 1>* r_hat, Eigen::Matrix<T, 3, 4>* d_r_d_y) {
  Eigen::Matrix<T, 4, 3> A;
  Eigen::Matrix<T, 4, 1> b;
  TriangulationSystem(v, y, &A, &b);
  const Eigen::Matrix<T, 3, 3> N = A.transpose() * A;
  const T f = N.norm();
  const T det = N.determinant();
  using std::abs;
  if (!(abs(det) > f * f * f * T(kLeastSquaresRankTol))) return false;
  const Eigen::Matrix<T, 3, 3> N_inv = N.inverse();
  *r_hat = N_inv * (A.transpose() * b);
  for (int j = 0; j < 4; ++j) {
    const int i = j / 2;
    const Eigen::Matrix<T, 3, 1> z = v[i].P.row(2).transpose();
    const T res = A.row(j).dot(*r_hat) - b(j);
    const T depth = z.dot(*r_hat - v[i].c);
    d_r_d_y->col(j) = N_inv * (-z * res - A.row(j).transpose() * depth);
  }
  return true;
}

}  // namespace vergence::geometry
