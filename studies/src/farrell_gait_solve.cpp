#include "stride/studies/farrell_gait_solve.hpp"

#include <chrono>
#include <stdexcept>
#include <utility>

namespace stride::studies {

analysis::NonlinearProgram farrell_program(const FarrellGaitProblem& problem) {
  analysis::NonlinearProgram prog;
  const int np = problem.num_parameters();
  prog.num_variables = np;
  prog.num_inequality = problem.layout().num_inequality;
  prog.num_equality = problem.layout().num_equality;
  prog.lower = problem.options().lower.head(np);
  prog.upper = problem.options().upper.head(np);
  prog.evaluate = [problem](const Eigen::VectorXd& x, bool derivatives, analysis::NlpEvaluation& out) {
    models::rabbit::FarrellGaitEvaluation e;
    problem.evaluate(x, derivatives, e);
    out.objective = e.objective;
    out.gradient = std::move(e.gradient);
    out.inequality = std::move(e.inequality);
    out.inequality_jacobian = std::move(e.inequality_jacobian);
    out.equality = std::move(e.equality);
    out.equality_jacobian = std::move(e.equality_jacobian);
  };
  return prog;
}

FarrellGaitSolve optimize_farrell_gait(const RabbitModel& model, const FarrellGaitOptions& options,
                                       const analysis::NlpOptions& nlp_options,
                                       const Eigen::VectorXd& start) {
  const FarrellGaitProblem problem(model, options);
  const Eigen::VectorXd x0 = problem.extend(start);
  const auto t0 = std::chrono::steady_clock::now();
  FarrellGaitSolve r;
  r.nlp = analysis::solve_nlp(farrell_program(problem), x0, nlp_options);
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.parameters = r.nlp.x;
  r.values = problem.values(r.parameters);
  return r;
}

FarrellMultistartResult optimize_farrell_gait_multistart(const RabbitModel& model,
                                                         const FarrellGaitOptions& options,
                                                         const analysis::NlpOptions& nlp_options,
                                                         const std::vector<Eigen::VectorXd>& starts,
                                                         double feasibility_tolerance) {
  if (starts.empty())
    throw std::invalid_argument("optimize_farrell_gait_multistart: expected >= 1 start, got 0");
  FarrellMultistartResult m;
  bool best_feasible = false;
  for (std::size_t k = 0; k < starts.size(); ++k) {
    FarrellGaitSolve r = optimize_farrell_gait(model, options, nlp_options, starts[k]);
    m.costs.push_back(r.values.cost);
    m.violations.push_back(r.values.max_violation);
    m.statuses.push_back(r.nlp.status);
    m.evaluations += r.nlp.evaluations;
    m.wall_seconds += r.wall_seconds;
    const bool feasible =
        r.nlp.usable() && r.values.max_violation <= feasibility_tolerance && r.values.profile.exists();
    const bool better = m.best_index < 0 ||
                        (feasible && (!best_feasible || r.values.cost < m.best.values.cost)) ||
                        (!feasible && !best_feasible && r.values.max_violation < m.best.values.max_violation);
    if (better) {
      m.best = std::move(r);
      m.best_index = static_cast<int>(k);
      best_feasible = feasible;
    }
  }
  return m;
}

}  // namespace stride::studies
