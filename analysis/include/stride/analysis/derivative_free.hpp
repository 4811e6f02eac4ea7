#pragma once
/// \file derivative_free.hpp
/// Bound-constrained minimization without derivatives, for objectives that are themselves the
/// outcome of an inner optimization (noisy, non-smooth): the structure optimization of
/// Bauer2016 Sec. 3.2 (eq. (74)).
///
/// Two methods on the same problem statement:
/// - `pattern_search`: the paper's algorithm — a complete coordinate poll β ± Δ e_j with steps of
///   equal size Δ in every coordinate; the best poll point becomes the new centre when it is
///   better, otherwise Δ is halved, until Δ < mesh_tolerance (Bauer2016 Sec. 3.2, Table 2:
///   To1Mesh = 1e-5). Poll points outside the bounds are skipped. A poll is handed to the
///   caller as one batch, so that the caller may evaluate its points in parallel; points seen
///   before are answered from a cache (their first value), so the search is deterministic
///   whatever the evaluation order.
/// - `minimize_nlopt`: NLopt's BOBYQA (Powell's quadratic model) or Sbplx (Rowan's subplex, a
///   Nelder–Mead variant), NLopt 2.7 (Debian libnlopt-cxx-dev), as an independent comparison.
///
/// Both work in the caller's coordinates; scale the variables so that a unit step means the same
/// in each (the mesh is one number for every coordinate). A non-finite objective value marks
/// a failed point: it is never accepted as an improvement.

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

namespace stride::analysis {

/// Evaluates the objective at every point of a batch; returns one value per point (+inf or NaN
/// for a point that failed). May evaluate the points in any order or in parallel.
using BatchObjective = std::function<std::vector<double>(const std::vector<Eigen::VectorXd>& points)>;

/// Stopping rules and the box of a derivative-free search.
struct DerivativeFreeOptions {
  Eigen::VectorXd lower, upper;  ///< bounds (n each, finite, lower < upper)
  double initial_step = 0.25;    ///< Δ0 (pattern search's mesh; NLopt's initial step)
  double mesh_tolerance = 1e-5;  ///< pattern search stops when Δ < this (To1Mesh, Table 2)
  double xtol_abs = 1e-5;        ///< NLopt: absolute change of x per coordinate
  int max_evaluations = 1000;    ///< objective evaluations at most (cache hits not counted)
  /// \throws std::invalid_argument naming the offending field (n is the start's size).
  void validate(Eigen::Index n) const;
};

/// How a derivative-free search ended.
enum class DerivativeFreeStatus {
  kConverged,       ///< mesh below mesh_tolerance (pattern search) or NLopt's xtol met
  kMaxEvaluations,  ///< stopped by max_evaluations
  kFailure,         ///< the start failed (non-finite value) or NLopt reported a failure
};
std::string to_string(DerivativeFreeStatus status);

/// One evaluated point, in the order of evaluation.
struct DerivativeFreeEvaluation {
  Eigen::VectorXd x;
  double value = 0;
};

/// Result of a search: the best point and its value, the evaluations and the history.
struct DerivativeFreeResult {
  DerivativeFreeStatus status = DerivativeFreeStatus::kFailure;
  std::string method;     ///< "pattern search", "BOBYQA", "Sbplx"
  std::string message;    ///< how it stopped (NLopt's return code, the final mesh)
  Eigen::VectorXd x;      ///< best point found
  double value = 0;       ///< objective there
  int evaluations = 0;    ///< objective evaluations (distinct points for pattern search)
  int iterations = 0;     ///< polls (pattern search) — 0 for NLopt
  double final_step = 0;  ///< pattern search: the mesh Δ when it stopped
  std::vector<DerivativeFreeEvaluation> history;
};

/// Bauer2016's pattern search from x0 (inside the bounds). The objective is called once per
/// poll with the new (uncached) points of that poll; the first call has x0 alone.
/// \throws std::invalid_argument on invalid options or x0 (size, non-finite, out of bounds).
DerivativeFreeResult pattern_search(const BatchObjective& objective, const Eigen::VectorXd& x0,
                                    const DerivativeFreeOptions& options);

/// The NLopt methods of `minimize_nlopt`.
enum class NloptMethod { kBobyqa, kSbplx };

/// NLopt's BOBYQA or Sbplx from x0 on the same box; the objective gets one point per call.
/// \throws std::invalid_argument as pattern_search.
DerivativeFreeResult minimize_nlopt(NloptMethod method, const BatchObjective& objective,
                                    const Eigen::VectorXd& x0, const DerivativeFreeOptions& options);

}  // namespace stride::analysis
