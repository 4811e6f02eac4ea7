#pragma once
/// \file autodiff.hpp
/// Forward-mode automatic differentiation (Eigen's AutoDiff module) for models written as
/// templates: a flow, guard or reset written once for a generic scalar type T yields the
/// exact Jacobians and gradients that saltation matrices and stiff solvers need.
///
/// The functors must be callable with T = double and with T = AutoDiffScalar:
///   flow:  template <class T> void operator()(T t, const VectorT<T>& x, VectorT<T>& dx) const;
///   guard: template <class T> T operator()(T t, const VectorT<T>& x) const;
///   reset: template <class T> VectorT<T> operator()(T t, const VectorT<T>& x) const;

// Eigen/Core must come before the unsupported AutoDiff module.
#include <Eigen/Core>
// (keep this order)
#include <unsupported/Eigen/AutoDiff>

#include "stride/hybrid/flow.hpp"
#include "stride/hybrid/guard.hpp"

namespace stride::hybrid {

template <class T>
using VectorT = Eigen::Matrix<T, Eigen::Dynamic, 1>;

/// The scalar type the derivatives are taken with: value and gradient with respect to x.
using AutoDiff = Eigen::AutoDiffScalar<Eigen::VectorXd>;

namespace detail {
/// x as AutoDiff variables: component i has derivative e_i.
inline VectorT<AutoDiff> seed(VecRef x) {
  const auto n = x.size();
  VectorT<AutoDiff> y(n);
  for (Eigen::Index i = 0; i < n; ++i) y[i] = AutoDiff(x[i], n, i);
  return y;
}
/// t as a constant (zero derivative) of the same width.
inline AutoDiff constant(double t, Eigen::Index n) { return AutoDiff(t, Eigen::VectorXd::Zero(n)); }
}  // namespace detail

/// A Flow of dimension n with `rhs` evaluated in double and `jacobian` by forward AD.
template <class F>
Flow autodiff_flow(F f, int n) {
  Flow flow;
  flow.rhs = [f, n](double t, VecRef x, VecOut dx) {
    const VectorT<double> xv = x;
    VectorT<double> out(n);
    f(t, xv, out);
    dx = out;
  };
  flow.jacobian = [f, n](double t, VecRef x, MatOut jac) {
    const VectorT<AutoDiff> xa = detail::seed(x);
    VectorT<AutoDiff> out(n);
    for (int i = 0; i < n; ++i) out[i] = detail::constant(0.0, n);
    f(detail::constant(t, n), xa, out);
    for (int i = 0; i < n; ++i) {
      if (out[i].derivatives().size() == n) {
        jac.row(i) = out[i].derivatives().transpose();
      } else {
        jac.row(i).setZero();  // a constant component (no dependence on x)
      }
    }
  };
  return flow;
}

/// Sets `guard.function` and `guard.gradient` (∂g/∂x by forward AD) from a template functor.
template <class G>
void set_autodiff_guard(Guard& guard, G g) {
  guard.function = [g](double t, VecRef x) {
    const VectorT<double> xv = x;
    return g(t, xv);
  };
  guard.gradient = [g](double t, VecRef x, VecOut grad) {
    const auto n = x.size();
    const AutoDiff v = g(detail::constant(t, n), detail::seed(x));
    if (v.derivatives().size() == n) {
      grad = v.derivatives();
    } else {
      grad.setZero();
    }
  };
}

/// Sets `guard.reset` and `guard.reset_jacobian` (∂R/∂x by forward AD) from a template functor.
template <class R>
void set_autodiff_reset(Guard& guard, R r) {
  guard.reset = [r](double t, VecRef x) {
    const VectorT<double> xv = x;
    return Vector(r(t, xv));
  };
  guard.reset_jacobian = [r](double t, VecRef x, MatOut jac) {
    const auto n = x.size();
    const VectorT<AutoDiff> out = r(detail::constant(t, n), detail::seed(x));
    for (Eigen::Index i = 0; i < out.size(); ++i) {
      if (out[i].derivatives().size() == n) {
        jac.row(i) = out[i].derivatives().transpose();
      } else {
        jac.row(i).setZero();
      }
    }
  };
}

}  // namespace stride::hybrid
