#include "stride/analysis/nonlinear_program.hpp"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <stdexcept>

namespace stride::analysis {

namespace {

// The model evaluated once per point: NLopt asks for f, c_I and c_E at the same x in turn.
struct Session {
  const NonlinearProgram* program = nullptr;
  NlpEvaluation eval;
  Eigen::VectorXd x;
  bool valid = false;
  bool with_derivatives = false;
  int evaluations = 0;
  int value_only = 0;
  std::string error;
  nlopt_opt opt = nullptr;

  // Returns false (and forces NLopt to stop) when the model threw or returned non-finite values.
  bool at(const double* xp, bool derivatives) {
    const int n = program->num_variables;
    const Eigen::Map<const Eigen::VectorXd> xv(xp, n);
    if (valid && x.size() == n && x == xv && (with_derivatives || !derivatives)) return error.empty();
    x = xv;
    valid = true;
    with_derivatives = derivatives;
    ++evaluations;
    if (!derivatives) ++value_only;
    try {
      program->evaluate(x, derivatives, eval);
      check_sizes(derivatives);
    } catch (const std::exception& e) {
      error = e.what();
    }
    if (error.empty() && !finite(derivatives)) error = "the model returned a non-finite value";
    if (!error.empty()) nlopt_force_stop(opt);
    return error.empty();
  }

  void check_sizes(bool derivatives) const {
    const NonlinearProgram& p = *program;
    auto expect = [](const char* what, Eigen::Index got, Eigen::Index want) {
      if (got != want)
        throw std::invalid_argument(std::string("nonlinear program: ") + what + " has size " +
                                    std::to_string(got) + ", expected " + std::to_string(want));
    };
    expect("inequality", eval.inequality.size(), p.num_inequality);
    expect("equality", eval.equality.size(), p.num_equality);
    if (!derivatives) return;
    expect("gradient", eval.gradient.size(), p.num_variables);
    expect("inequality_jacobian rows", eval.inequality_jacobian.rows(), p.num_inequality);
    expect("equality_jacobian rows", eval.equality_jacobian.rows(), p.num_equality);
    if (p.num_inequality > 0)
      expect("inequality_jacobian cols", eval.inequality_jacobian.cols(), p.num_variables);
    if (p.num_equality > 0) expect("equality_jacobian cols", eval.equality_jacobian.cols(), p.num_variables);
  }

  bool finite(bool derivatives) const {
    if (!std::isfinite(eval.objective) || !eval.inequality.allFinite() || !eval.equality.allFinite())
      return false;
    if (!derivatives) return true;
    return eval.gradient.allFinite() && eval.inequality_jacobian.allFinite() &&
           eval.equality_jacobian.allFinite();
  }

  double violation() const {
    double v = 0.0;
    if (eval.inequality.size() > 0) v = std::max(v, eval.inequality.maxCoeff());
    if (eval.equality.size() > 0) v = std::max(v, eval.equality.cwiseAbs().maxCoeff());
    return v;
  }
};

double objective(unsigned n, const double* x, double* grad, void* data) {
  auto* s = static_cast<Session*>(data);
  if (!s->at(x, grad != nullptr)) return std::numeric_limits<double>::quiet_NaN();
  if (grad) Eigen::Map<Eigen::VectorXd>(grad, n) = s->eval.gradient;
  return s->eval.objective;
}

template <bool kEquality>
void constraints(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  auto* s = static_cast<Session*>(data);
  if (!s->at(x, grad != nullptr)) {
    std::fill(result, result + m, std::numeric_limits<double>::quiet_NaN());
    return;
  }
  const Eigen::VectorXd& c = kEquality ? s->eval.equality : s->eval.inequality;
  const Eigen::MatrixXd& j = kEquality ? s->eval.equality_jacobian : s->eval.inequality_jacobian;
  Eigen::Map<Eigen::VectorXd>(result, m) = c;
  // NLopt wants the m × n Jacobian row-major.
  if (grad)
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(grad, m, n) = j;
}

struct OptDeleter {
  void operator()(nlopt_opt o) const { nlopt_destroy(o); }
};

std::string nlopt_code(nlopt_result r) {
  switch (r) {
    case NLOPT_SUCCESS:
      return "NLOPT_SUCCESS";
    case NLOPT_STOPVAL_REACHED:
      return "NLOPT_STOPVAL_REACHED";
    case NLOPT_FTOL_REACHED:
      return "NLOPT_FTOL_REACHED";
    case NLOPT_XTOL_REACHED:
      return "NLOPT_XTOL_REACHED";
    case NLOPT_MAXEVAL_REACHED:
      return "NLOPT_MAXEVAL_REACHED";
    case NLOPT_MAXTIME_REACHED:
      return "NLOPT_MAXTIME_REACHED";
    case NLOPT_FAILURE:
      return "NLOPT_FAILURE";
    case NLOPT_INVALID_ARGS:
      return "NLOPT_INVALID_ARGS";
    case NLOPT_OUT_OF_MEMORY:
      return "NLOPT_OUT_OF_MEMORY";
    case NLOPT_ROUNDOFF_LIMITED:
      return "NLOPT_ROUNDOFF_LIMITED";
    case NLOPT_FORCED_STOP:
      return "NLOPT_FORCED_STOP";
    default:
      return "NLOPT code " + std::to_string(static_cast<int>(r));
  }
}

}  // namespace

void NonlinearProgram::validate() const {
  if (num_variables < 1)
    throw std::invalid_argument("nonlinear program: expected at least one variable, got " +
                                std::to_string(num_variables));
  if (num_inequality < 0 || num_equality < 0)
    throw std::invalid_argument("nonlinear program: negative number of constraints");
  if (!evaluate) throw std::invalid_argument("nonlinear program: no evaluate callback");
  if ((lower.size() != 0 && lower.size() != num_variables) ||
      (upper.size() != 0 && upper.size() != num_variables))
    throw std::invalid_argument("nonlinear program: bounds must have " + std::to_string(num_variables) +
                                " entries (or none)");
}

void NlpOptions::validate() const {
  if (!(ftol_rel >= 0) || !(xtol_rel >= 0) || !(constraint_tolerance >= 0) || !(max_seconds >= 0))
    throw std::invalid_argument("nlp options: tolerances and max_seconds must be non-negative");
  if (max_evaluations < 1)
    throw std::invalid_argument("nlp options: expected max_evaluations >= 1, got " +
                                std::to_string(max_evaluations));
}

std::string to_string(NlpStatus status) {
  switch (status) {
    case NlpStatus::kConverged:
      return "converged";
    case NlpStatus::kMaxEvaluations:
      return "max_evaluations";
    case NlpStatus::kMaxTime:
      return "max_time";
    case NlpStatus::kInfeasible:
      return "infeasible";
    case NlpStatus::kRoundoffLimited:
      return "roundoff_limited";
    case NlpStatus::kFailure:
      return "failure";
    case NlpStatus::kModelError:
      return "model_error";
  }
  return "unknown";
}

NlpResult solve_nlp(const NonlinearProgram& program, const Eigen::VectorXd& x0, const NlpOptions& options) {
  program.validate();
  options.validate();
  if (x0.size() != program.num_variables || !x0.allFinite())
    throw std::invalid_argument("solve_nlp: expected a finite start of size " +
                                std::to_string(program.num_variables) + ", got size " +
                                std::to_string(x0.size()));
  const unsigned n = static_cast<unsigned>(program.num_variables);
  std::unique_ptr<nlopt_opt_s, OptDeleter> opt(nlopt_create(NLOPT_LD_SLSQP, n));
  if (!opt) throw std::runtime_error("solve_nlp: nlopt_create failed");
  Session s;
  s.program = &program;
  s.opt = opt.get();
  nlopt_set_min_objective(opt.get(), objective, &s);
  if (program.num_inequality > 0) {
    const std::vector<double> tol(static_cast<std::size_t>(program.num_inequality),
                                  options.constraint_tolerance);
    nlopt_add_inequality_mconstraint(opt.get(), static_cast<unsigned>(program.num_inequality),
                                     constraints<false>, &s, tol.data());
  }
  if (program.num_equality > 0) {
    const std::vector<double> tol(static_cast<std::size_t>(program.num_equality),
                                  options.constraint_tolerance);
    nlopt_add_equality_mconstraint(opt.get(), static_cast<unsigned>(program.num_equality), constraints<true>,
                                   &s, tol.data());
  }
  if (program.lower.size() > 0) nlopt_set_lower_bounds(opt.get(), program.lower.data());
  if (program.upper.size() > 0) nlopt_set_upper_bounds(opt.get(), program.upper.data());
  nlopt_set_ftol_rel(opt.get(), options.ftol_rel);
  nlopt_set_xtol_rel(opt.get(), options.xtol_rel);
  nlopt_set_maxeval(opt.get(), options.max_evaluations);
  if (options.max_seconds > 0) nlopt_set_maxtime(opt.get(), options.max_seconds);

  NlpResult r;
  r.x = x0;
  double fmin = 0.0;
  const nlopt_result code = nlopt_optimize(opt.get(), r.x.data(), &fmin);
  r.message = nlopt_code(code);
  if (!s.error.empty()) {
    r.status = NlpStatus::kModelError;
    r.message += ": " + s.error;
  } else {
    // The values at the returned point (usually cached: SLSQP returns its last iterate).
    s.at(r.x.data(), false);
    if (!s.error.empty()) {
      r.status = NlpStatus::kModelError;
      r.message += ": " + s.error;
    } else {
      r.objective = s.eval.objective;
      r.max_violation = s.violation();
      const bool feasible = r.max_violation <= options.constraint_tolerance;
      switch (code) {
        case NLOPT_SUCCESS:
        case NLOPT_FTOL_REACHED:
        case NLOPT_XTOL_REACHED:
        case NLOPT_STOPVAL_REACHED:
          r.status = feasible ? NlpStatus::kConverged : NlpStatus::kInfeasible;
          break;
        case NLOPT_MAXEVAL_REACHED:
          r.status = NlpStatus::kMaxEvaluations;
          break;
        case NLOPT_MAXTIME_REACHED:
          r.status = NlpStatus::kMaxTime;
          break;
        case NLOPT_ROUNDOFF_LIMITED:
          r.status = feasible ? NlpStatus::kRoundoffLimited : NlpStatus::kInfeasible;
          break;
        default:
          r.status = NlpStatus::kFailure;
          break;
      }
    }
  }
  r.evaluations = s.evaluations;
  r.value_only_evaluations = s.value_only;
  return r;
}

}  // namespace stride::analysis
