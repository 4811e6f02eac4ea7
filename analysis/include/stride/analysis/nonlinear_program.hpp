#pragma once
/// \file nonlinear_program.hpp
/// Smooth constrained minimization with exact derivatives, the layer under the trajectory
/// optimizations of Bauer2016 Sec. 3.1 (and Farrell's gait optimization):
///
///   min f(x)  subject to  c_I(x) ≤ 0,  c_E(x) = 0,  lower ≤ x ≤ upper.
///
/// The solver is NLopt's SLSQP (Kraft 1988, sequential quadratic programming with a BFGS
/// Lagrangian Hessian; NLopt 2.7, Debian `libnlopt-cxx-dev`), the same algorithm family as the
/// MATLAB SQP of Bauer2016. Why SLSQP and not Ipopt: the problems here are dense and small
/// (≈ 80 variables, a few thousand sampled inequality constraints), SLSQP needs first derivatives
/// only, and it is a single light dependency. The model provides f, c_I, c_E and their exact
/// Jacobians in one call (`NonlinearProgram::evaluate`); NLopt asks for the objective and the
/// two constraint blocks separately at the same point, and the wrapper evaluates the model once
/// per point.
///
/// Outcomes are results, not exceptions: `NlpResult::status` says whether the tolerances were met,
/// a limit stopped the run, the final point violates the constraints beyond the tolerance
/// (`kInfeasible`), or the model returned a non-finite value.

#include <Eigen/Core>
#include <functional>
#include <string>

namespace stride::analysis {

/// One evaluation of the program at x. Sizes are set by the model (see NonlinearProgram).
struct NlpEvaluation {
  double objective = 0.0;
  Eigen::VectorXd gradient;             ///< ∂f/∂x (n); needed when derivatives are requested
  Eigen::VectorXd inequality;           ///< c_I(x) (m_I), feasible when ≤ 0
  Eigen::MatrixXd inequality_jacobian;  ///< ∂c_I/∂x (m_I × n)
  Eigen::VectorXd equality;             ///< c_E(x) (m_E), feasible when = 0
  Eigen::MatrixXd equality_jacobian;    ///< ∂c_E/∂x (m_E × n)
};

/// The program: sizes, bounds and one evaluation callback.
struct NonlinearProgram {
  int num_variables = 0;
  int num_inequality = 0;
  int num_equality = 0;
  Eigen::VectorXd lower, upper;  ///< bounds (n each; ±inf for none); empty: unbounded
  /// Fills `out` at x: values always, the gradient and Jacobians when `derivatives` is true.
  /// May throw; the exception ends the solve with NlpStatus::kModelError and its message.
  std::function<void(const Eigen::VectorXd& x, bool derivatives, NlpEvaluation& out)> evaluate;
  /// \throws std::invalid_argument on negative sizes, no callback or bounds of the wrong size.
  void validate() const;
};

/// Stopping rules of solve_nlp (NLopt's, applied by SLSQP).
struct NlpOptions {
  double ftol_rel = 1e-10;             ///< relative change of f between iterations
  double xtol_rel = 1e-10;             ///< relative change of x
  double constraint_tolerance = 1e-8;  ///< allowed violation of each constraint (NLopt's tol)
  int max_evaluations = 2000;          ///< model evaluations at most
  double max_seconds = 0.0;            ///< wall-clock limit (0: none)
  /// \throws std::invalid_argument on negative tolerances or a non-positive evaluation limit.
  void validate() const;
};

/// How a solve ended.
enum class NlpStatus {
  kConverged,        ///< ftol/xtol met and the constraints hold within the tolerance
  kMaxEvaluations,   ///< stopped by max_evaluations (x is the best feasible point seen, if any)
  kMaxTime,          ///< stopped by max_seconds
  kInfeasible,       ///< SLSQP stopped, but the final point violates a constraint beyond tolerance
  kRoundoffLimited,  ///< NLopt: roundoff limited progress (the point may still be usable)
  kFailure,          ///< NLopt failed (e.g. a singular or inconsistent linearization)
  kModelError,       ///< the model threw or returned a non-finite value
};

/// "converged", "max_evaluations", ...
std::string to_string(NlpStatus status);

/// Result of solve_nlp.
struct NlpResult {
  NlpStatus status = NlpStatus::kFailure;
  std::string message;             ///< NLopt's return code and any model error
  Eigen::VectorXd x;               ///< final point
  double objective = 0.0;          ///< f(x)
  double max_violation = 0;        ///< max(max c_I⁺, max |c_E|) at x
  int evaluations = 0;             ///< model evaluations (each one computed values and derivatives)
  int value_only_evaluations = 0;  ///< of those, evaluations without derivatives
  [[nodiscard]] bool usable() const {
    return status == NlpStatus::kConverged || status == NlpStatus::kRoundoffLimited;
  }
};

/// Minimizes the program from x0 with SLSQP. \throws std::invalid_argument on an invalid program,
/// options, or an x0 of the wrong size or non-finite.
NlpResult solve_nlp(const NonlinearProgram& program, const Eigen::VectorXd& x0,
                    const NlpOptions& options = {});

}  // namespace stride::analysis
