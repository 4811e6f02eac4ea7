#pragma once
/// \file farrell_gait_solve.hpp
/// Farrell's gait optimization (Sec. V-B) solved: models::rabbit::FarrellGaitProblem as an
/// analysis::NonlinearProgram for `solve_nlp` (NLopt SLSQP with the problem's exact AD
/// Jacobians), a single solve from a start and a multistart. The problem itself (objective,
/// constraints, derivatives) is in models/rabbit/gait_problem.hpp; the solve lives in the studies
/// layer because models do not depend on analysis.
#include <vector>

#include "stride/analysis/nonlinear_program.hpp"
#include "stride/models/rabbit/gait_problem.hpp"

namespace stride::studies {

using models::rabbit::FarrellGaitOptions;
using models::rabbit::FarrellGaitProblem;
using models::rabbit::FarrellGaitValues;
using models::rabbit::RabbitModel;

/// The program for solve_nlp: bounds from the problem's options, evaluations by
/// FarrellGaitProblem::evaluate (it captures a copy of the problem).
analysis::NonlinearProgram farrell_program(const FarrellGaitProblem& problem);

/// Result of `optimize_farrell_gait`.
struct FarrellGaitSolve {
  analysis::NlpResult nlp;     ///< the solver's outcome (objective = objective_scale·C_w)
  Eigen::VectorXd parameters;  ///< the final p (15 or 17)
  FarrellGaitValues values;    ///< profile and constraints at p
  double wall_seconds = 0;     ///< wall time of the solve [s]
};

/// Minimizes C_w from `start` (15 entries, or 17 with free_spring; a 15-entry start of a
/// free-spring problem gets the model's K, q0: warm starts from a no-spring optimum).
/// \throws std::invalid_argument on invalid options or a start of the wrong size.
FarrellGaitSolve optimize_farrell_gait(const RabbitModel& model, const FarrellGaitOptions& options,
                                       const analysis::NlpOptions& nlp_options, const Eigen::VectorXd& start);

/// Result of `optimize_farrell_gait_multistart`.
struct FarrellMultistartResult {
  FarrellGaitSolve best;                      ///< the chosen run
  int best_index = -1;                        ///< its start
  std::vector<double> costs;                  ///< final cost of each start (FarrellGaitValues::cost)
  std::vector<double> violations;             ///< final max violation of each start
  std::vector<analysis::NlpStatus> statuses;  ///< solver outcome of each start
  int evaluations = 0;                        ///< model evaluations over all starts
  double wall_seconds = 0;                    ///< over all starts [s]
};

/// optimize_farrell_gait from every start; the best is the lowest cost among the runs that are
/// `usable()` with max_violation ≤ feasibility_tolerance and an existing gait, otherwise the
/// run with the smallest violation (SLSQP is local and the problem is not convex, e.g. the
/// |Γᵀ q̇| of eq. (31) is not smooth). \throws std::invalid_argument on no starts (or as
/// optimize_farrell_gait).
FarrellMultistartResult optimize_farrell_gait_multistart(const RabbitModel& model,
                                                         const FarrellGaitOptions& options,
                                                         const analysis::NlpOptions& nlp_options,
                                                         const std::vector<Eigen::VectorXd>& starts,
                                                         double feasibility_tolerance = 1e-6);

}  // namespace stride::studies
