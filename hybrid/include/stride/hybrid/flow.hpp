#pragma once
/// \file flow.hpp
/// The continuous part of a mode: ẋ = f(t, x), with optional dense or sparse Jacobian.

#include "stride/hybrid/types.hpp"

namespace stride::hybrid {

/// A plain ODE flow ẋ = f(t, x) (Boost.Odeint's System concept, with the time first).
///
/// Only `rhs` is required. Stiff solvers use `jacobian` when given and finite differences
/// otherwise (CVODE's difference quotients for the dense and banded solvers). The KLU sparse
/// solver needs `sparsity` (the nonzero structure of ∂f/∂x) together with `sparse_jacobian`
/// or `jacobian` (whose entries on the pattern are then copied).
struct Flow {
  RhsFunction rhs;
  JacobianFunction jacobian;
  SparseMatrix sparsity;
  SparseJacobianFunction sparse_jacobian;

  /// True when a sparsity pattern was given (non-empty).
  [[nodiscard]] bool has_sparsity() const { return sparsity.rows() > 0; }
};

}  // namespace stride::hybrid
