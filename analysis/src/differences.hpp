#pragma once
/// \file differences.hpp
/// Central finite differences, the fallback wherever a model gives no analytic derivative.

#include <algorithm>
#include <cmath>

#include "stride/hybrid/types.hpp"

namespace stride::analysis::detail {

/// Relative step of the central differences: h_j = kDifferenceStep · max(1, |x_j|), which
/// balances the O(h²) truncation error against the O(U/h) rounding error of smooth functions.
inline constexpr double kDifferenceStep = 1e-6;

/// ∂F/∂x (rows × x.size()) of F: Vector → Vector by central differences.
template <class F>
hybrid::Matrix central_jacobian(F&& f, const hybrid::Vector& x, Eigen::Index rows) {
  hybrid::Matrix jac(rows, x.size());
  hybrid::Vector xp = x;
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    const double h = kDifferenceStep * std::max(1.0, std::abs(x[j]));
    xp[j] = x[j] + h;
    const hybrid::Vector fp = f(xp);
    xp[j] = x[j] - h;
    const hybrid::Vector fm = f(xp);
    xp[j] = x[j];
    jac.col(j) = (fp - fm) / (2.0 * h);
  }
  return jac;
}

/// ∇g of a scalar function by central differences.
template <class G>
hybrid::Vector central_gradient(G&& g, const hybrid::Vector& x) {
  return central_jacobian([&](const hybrid::Vector& y) { return hybrid::Vector::Constant(1, g(y)); }, x, 1)
      .transpose();
}

}  // namespace stride::analysis::detail
