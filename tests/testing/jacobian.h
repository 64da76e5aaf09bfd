// Numerical Jacobian by central differences, the tests' independent reference for the
// analytic derivatives.
#pragma once

#include <Eigen/Core>

namespace vergence::testing {

// J(:, k) = (f(x + h e_k) - f(x - h e_k)) / (2 h) for a vector function f of a vector x
// (any Eigen vector type in, any Eigen vector type out). Truncation error O(h^2 f''').
template <typename F, typename Derived>
Eigen::MatrixXd NumericalJacobian(const F& f, const Eigen::MatrixBase<Derived>& x,
                                  double h = 1e-6) {
  using Vector = Eigen::Matrix<typename Derived::Scalar, Derived::RowsAtCompileTime, 1>;
  const Vector x0 = x;
  Eigen::MatrixXd J;
  for (int k = 0; k < x0.size(); ++k) {
    Vector xp = x0, xm = x0;
    xp(k) += h;
    xm(k) -= h;
    const Eigen::VectorXd column = (f(xp) - f(xm)) / (2 * h);
    if (k == 0) J.resize(column.size(), x0.size());
    J.col(k) = column;
  }
  return J;
}

}  // namespace vergence::testing
