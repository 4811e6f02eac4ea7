#pragma once
/// \file types.hpp
/// Linear-algebra aliases and callback signatures shared by the whole hybrid core.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <functional>

namespace stride::hybrid {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;
using SparseMatrix = Eigen::SparseMatrix<double>;  // column-major (CSC), as KLU wants

/// Read-only view of a state vector (any contiguous Eigen vector or Map).
using VecRef = Eigen::Ref<const Vector>;
/// Writable view of a vector the callee fills in (already sized by the caller).
using VecOut = Eigen::Ref<Vector>;
/// Writable view of a matrix the callee fills in (already sized and zeroed by the caller).
using MatOut = Eigen::Ref<Matrix>;

/// Right-hand side of a flow: writes dx = f(t, x). `dx` has the mode's dimension.
using RhsFunction = std::function<void(double t, VecRef x, VecOut dx)>;
/// Dense Jacobian of a flow: writes J = ∂f/∂x (n × n, pre-zeroed).
using JacobianFunction = std::function<void(double t, VecRef x, MatOut jacobian)>;
/// Sparse Jacobian of a flow: overwrites the values of `jacobian`, which arrives with the
/// flow's sparsity pattern already in place (compressed CSC). Entries outside the pattern
/// must not be inserted.
using SparseJacobianFunction = std::function<void(double t, VecRef x, SparseMatrix& jacobian)>;
/// A scalar function of time and state (guards, energies, ∂g/∂t).
using ScalarFunction = std::function<double(double t, VecRef x)>;
/// A vector-valued function written into a pre-sized output (gradients, inputs).
using VectorFunction = std::function<void(double t, VecRef x, VecOut out)>;
/// A matrix-valued function written into a pre-sized, pre-zeroed output.
using MatrixFunction = std::function<void(double t, VecRef x, MatOut out)>;
/// A reset map x⁺ = R(t, x⁻); the result's size is the target mode's dimension.
using ResetFunction = std::function<Vector(double t, VecRef x)>;

}  // namespace stride::hybrid
