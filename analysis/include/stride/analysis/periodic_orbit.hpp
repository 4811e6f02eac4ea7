#pragma once
/// \file periodic_orbit.hpp
/// Periodic orbits (gaits) as fixed points of a Poincaré map, by damped Newton iteration on
/// P^k(z) − z in section coordinates, with their monodromy and Floquet multipliers.

#include <string>
#include <vector>

#include "stride/analysis/monodromy.hpp"

namespace stride::analysis {

/// The nonlinear solver behind `find_periodic_orbit`.
enum class NewtonSolver {
  kStride,  ///< Stride's damped Newton with backtracking (residual history per iteration)
  kKinsol,  ///< SUNDIALS KINSOL, Newton with its line search, dense Jacobian from `jacobian`
};

/// Settings of `find_periodic_orbit`; `validate()` throws std::invalid_argument on nonsense.
struct OrbitOptions {
  NewtonSolver solver = NewtonSolver::kStride;
  int max_iterations = 40;
  double tolerance = 1e-10;  ///< on ‖P(z) − z‖∞ relative to max(1, ‖z‖∞)
  JacobianMethod jacobian = JacobianMethod::kVariational;
  bool line_search = true;  ///< backtracking on ‖P(z) − z‖: halve the step until it decreases
  int max_halvings = 10;
  /// Monodromy of the converged orbit by this method too (for cross-checks), if different.
  bool both_methods = false;
  void validate() const;
};

/// A periodic orbit, or the record of why none was found.
struct PeriodicOrbit {
  bool converged = false;
  std::string reason;              ///< why the iteration stopped
  hybrid::Vector state;            ///< full state on the section
  hybrid::Vector chart_state;      ///< section coordinates
  int chart_drop = -1;             ///< the coordinate the chart of `monodromy` and `chart_state` drops
  double period = 0.0;             ///< return time of P^k
  hybrid::Matrix monodromy;        ///< ∂P/∂z in section coordinates (by options.jacobian)
  hybrid::Matrix full_monodromy;   ///< ∂P/∂x in full coordinates (variational method)
  hybrid::Matrix monodromy_other;  ///< by the other method, when both_methods
  FloquetAnalysis floquet;
  std::vector<double> residual_history;  ///< ‖P(z) − z‖∞ per iteration
  int iterations = 0;
  int map_evaluations = 0;
};

/// Newton's method on F(z) = P(z) − z from `guess` (full coordinates, near the section; it is
/// projected onto the section first). The map's chart is fixed at the guess during the
/// iteration; on convergence its reference is moved to the orbit (same dropped coordinate), so
/// `map.to_chart(orbit.state) == orbit.chart_state` afterwards.
PeriodicOrbit find_periodic_orbit(PoincareMap& map, const hybrid::Vector& guess,
                                  const OrbitOptions& options = {});

}  // namespace stride::analysis
