#include "vergence/stability/criteria.h"

#include <Eigen/Eigenvalues>
#include <algorithm>

namespace vergence::stability {
namespace {
bool Less(const std::complex<double>& a, const std::complex<double>& b) {
  return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
}
}  // namespace

std::array<std::complex<double>, 2> Eigenvalues2(const Eigen::Matrix2d& m) {
  const double tr = m.trace(), det = m.determinant();
  const std::complex<double> disc = std::sqrt(std::complex<double>(tr * tr / 4 - det));
  std::array<std::complex<double>, 2> out{tr / 2 - disc, tr / 2 + disc};
  std::sort(out.begin(), out.end(), Less);
  return out;
}

std::array<std::complex<double>, 3> Eigenvalues3(const Eigen::Matrix3d& m) {
  Eigen::EigenSolver<Eigen::Matrix3d> solver(m, false);
  std::array<std::complex<double>, 3> out;
  for (int i = 0; i < 3; ++i) out[i] = solver.eigenvalues()(i);
  std::sort(out.begin(), out.end(), Less);
  return out;
}

}  // namespace vergence::stability
