#pragma once
/// \file port_hamiltonian.hpp
/// Input-state-output port-Hamiltonian flows ẋ = (J − R)∇H + B u, y = Bᵀ∇H.

#include "stride/hybrid/flow.hpp"

namespace stride::hybrid {

/// The ingredients of a port-Hamiltonian system (van der Schaft; Visser eqs. (5)–(6)):
/// energy H(x), its gradient, the skew-symmetric interconnection J(x), the symmetric
/// positive-semidefinite dissipation R(x), the input matrix B(x) and an input law u(t, x).
/// `dissipation`, `input_matrix` and `input` may be left empty (no damping, no ports).
struct PortHamiltonianSpec {
  int dimension = 0;               ///< n
  int inputs = 0;                  ///< m
  ScalarFunction hamiltonian;      ///< H(t, x) [J]
  VectorFunction gradient;         ///< ∇H (n)
  MatrixFunction interconnection;  ///< J (n × n)
  MatrixFunction dissipation;      ///< R (n × n), optional
  MatrixFunction input_matrix;     ///< B (n × m), optional when m = 0
  VectorFunction input;            ///< u(t, x) (m), optional when m = 0
};

/// A port-Hamiltonian flow with its energy, output and power, so that tests and reports can
/// close the balance dH/dt = yᵀu − ∇HᵀR∇H.
class PortHamiltonianFlow {
 public:
  /// \throws std::invalid_argument when a required function is missing or sizes are invalid.
  explicit PortHamiltonianFlow(PortHamiltonianSpec spec);

  [[nodiscard]] int dimension() const { return spec_.dimension; }
  [[nodiscard]] int inputs() const { return spec_.inputs; }

  /// The flow ẋ = (J − R)∇H + B u as a plain Flow (no Jacobian: solvers use differences).
  [[nodiscard]] Flow flow() const;
  /// The flow extended by two quadrature states, [x; W_port; W_diss] with
  /// Ẇ_port = yᵀu and Ẇ_diss = ∇HᵀR∇H, so H(t) − H(0) = W_port − W_diss along a run.
  [[nodiscard]] Flow audited_flow() const;

  [[nodiscard]] double energy(double t, VecRef x) const;
  /// y = Bᵀ∇H (m).
  [[nodiscard]] Vector output(double t, VecRef x) const;
  /// u(t, x) (m).
  [[nodiscard]] Vector input(double t, VecRef x) const;
  /// Power delivered through the port, yᵀu [W].
  [[nodiscard]] double port_power(double t, VecRef x) const;
  /// Power dissipated, ∇HᵀR∇H ≥ 0 [W].
  [[nodiscard]] double dissipated_power(double t, VecRef x) const;
  /// Evaluates ẋ into dx.
  void evaluate(double t, VecRef x, VecOut dx) const;

  [[nodiscard]] const PortHamiltonianSpec& spec() const { return spec_; }

 private:
  PortHamiltonianSpec spec_;
};

}  // namespace stride::hybrid
