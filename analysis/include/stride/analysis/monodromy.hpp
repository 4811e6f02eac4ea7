#pragma once
/// \file monodromy.hpp
/// The Jacobian of a Poincaré map (the monodromy matrix of a periodic orbit), two ways:
/// (a) central finite differences of the map, (b) variational equations along every mode
/// segment with the saltation matrix at every event, and the Floquet multipliers.

#include <complex>
#include <string>

#include "stride/analysis/poincare.hpp"

namespace stride::analysis {

/// How the Jacobian of a Poincaré map is computed.
enum class JacobianMethod {
  kFiniteDifferences,  ///< central differences of P in section coordinates
  kVariational,        ///< variational equations with saltation matrices
};

/// P and its Jacobian at a section point.
struct MapJacobian {
  ReturnFailure failure = ReturnFailure::kNone;
  std::string message;
  hybrid::Vector image;  ///< P(x), full coordinates
  double return_time = 0.0;
  hybrid::Matrix full;      ///< ∂P/∂x in full coordinates, n × n (variational method only)
  hybrid::Matrix chart;     ///< ∂P/∂z in section coordinates, (n−1) × (n−1)
  int map_evaluations = 0;  ///< simulations spent
  [[nodiscard]] bool ok() const { return failure == ReturnFailure::kNone; }
};

/// (a) Central differences of P in the chart of `map` (whose reference must be set), with
/// step h_j = cbrt(rtol)·max(1, |z_j|) unless `step` > 0 — the step that balances the O(h²)
/// truncation against the O(rtol/h) integration noise. 2(n−1) + 1 map evaluations.
MapJacobian jacobian_finite_differences(PoincareMap& map, const hybrid::Vector& x, double step = 0.0);

/// (b) Integrates the variational equations Φ' = (∂f/∂x) Φ together with the flow in every
/// mode and jumps Φ⁺ = S Φ⁻ at every event with the saltation matrix
///   S = ∂R/∂x + (f⁺ − ∂R/∂x·f⁻)·∇gᵀ / (∇g·f⁻ + ∂g/∂t),
/// which handles dimension changes between modes (S is n⁺ × n⁻). At the section's own return
/// the jump is the projection onto the section, I − f⁻∇gᵀ/(∇g·f⁻ + ∂g/∂t). Derivatives come from
/// the model (Flow::jacobian, Guard::gradient, time_derivative, reset_jacobian) where given
/// and from central differences otherwise. One simulation of the augmented system.
MapJacobian jacobian_variational(PoincareMap& map, const hybrid::Vector& x);

/// Eigen-analysis of a monodromy matrix.
struct FloquetAnalysis {
  Eigen::VectorXcd multipliers;       ///< eigenvalues of the section-coordinate monodromy, by |λ| descending
  Eigen::VectorXcd full_multipliers;  ///< eigenvalues of the full-state monodromy (if given)
  int trivial_index = -1;             ///< index in full_multipliers of the trivial one (≈ 0: the
                                      ///< direction the section projects out), or −1
  double spectral_radius = 0.0;       ///< max |λ| over `multipliers`
  bool stable = false;                ///< spectral_radius < 1
  /// Asymptotic convergence rate: the distance to the orbit shrinks by spectral_radius per step
  /// (per period); −log10(spectral_radius) digits per step.
  double digits_per_step = 0.0;
};

/// Floquet multipliers of `chart` (and `full`, whose trivial multiplier is identified as the
/// one not matched by a chart multiplier).
FloquetAnalysis floquet_analysis(const hybrid::Matrix& chart, const hybrid::Matrix& full = {});

}  // namespace stride::analysis
