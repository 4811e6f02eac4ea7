#include "stride/analysis/derivative_free.hpp"

#include <nlopt.h>

#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>

namespace stride::analysis {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

[[noreturn]] void invalid(const std::string& what) {
  throw std::invalid_argument("derivative-free search: " + what);
}

void check_start(const Eigen::VectorXd& x0, const DerivativeFreeOptions& o) {
  if (x0.size() == 0) invalid("the start has no coordinates");
  o.validate(x0.size());
  for (Eigen::Index j = 0; j < x0.size(); ++j)
    if (!std::isfinite(x0(j)) || x0(j) < o.lower(j) || x0(j) > o.upper(j))
      invalid("start coordinate " + std::to_string(j) + " = " + std::to_string(x0(j)) +
              " is not finite or outside its bounds [" + std::to_string(o.lower(j)) + ", " +
              std::to_string(o.upper(j)) + "]");
}

double finite_or_inf(double v) { return std::isfinite(v) ? v : kInf; }

// Exact ordering of points for the cache: the coordinates as doubles, compared bit for bit.
struct PointLess {
  bool operator()(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const {
    for (Eigen::Index j = 0; j < a.size(); ++j)
      if (a(j) != b(j)) return a(j) < b(j);
    return false;
  }
};

}  // namespace

void DerivativeFreeOptions::validate(Eigen::Index n) const {
  if (lower.size() != n || upper.size() != n)
    invalid("expected " + std::to_string(n) + " lower and upper bounds, got " + std::to_string(lower.size()) +
            " and " + std::to_string(upper.size()));
  for (Eigen::Index j = 0; j < n; ++j)
    if (!std::isfinite(lower(j)) || !std::isfinite(upper(j)) || !(lower(j) < upper(j)))
      invalid("bounds of coordinate " + std::to_string(j) + " must be finite with lower < upper");
  if (!(initial_step > 0) || !std::isfinite(initial_step)) invalid("initial_step must be positive");
  if (!(mesh_tolerance > 0) || !(mesh_tolerance <= initial_step))
    invalid("mesh_tolerance must be positive and at most initial_step");
  if (!(xtol_abs > 0)) invalid("xtol_abs must be positive");
  if (max_evaluations < 1) invalid("max_evaluations must be at least 1");
}

std::string to_string(DerivativeFreeStatus s) {
  switch (s) {
    case DerivativeFreeStatus::kConverged:
      return "converged";
    case DerivativeFreeStatus::kMaxEvaluations:
      return "max_evaluations";
    case DerivativeFreeStatus::kFailure:
      return "failure";
  }
  return "unknown";
}

DerivativeFreeResult pattern_search(const BatchObjective& objective, const Eigen::VectorXd& x0,
                                    const DerivativeFreeOptions& o) {
  if (!objective) invalid("no objective");
  check_start(x0, o);
  const Eigen::Index n = x0.size();
  DerivativeFreeResult r;
  r.method = "pattern search";
  std::map<Eigen::VectorXd, double, PointLess> cache;
  auto evaluate = [&](const std::vector<Eigen::VectorXd>& points) {
    const std::vector<double> values = objective(points);
    if (values.size() != points.size())
      throw std::runtime_error("pattern search: the objective returned " + std::to_string(values.size()) +
                               " values for " + std::to_string(points.size()) + " points");
    for (std::size_t k = 0; k < points.size(); ++k) {
      const double v = finite_or_inf(values[k]);
      cache.emplace(points[k], v);
      r.history.push_back({points[k], v});
      ++r.evaluations;
    }
  };
  evaluate({x0});
  r.x = x0;
  r.value = cache.at(x0);
  if (!std::isfinite(r.value)) {
    r.status = DerivativeFreeStatus::kFailure;
    r.message = "the objective failed at the start";
    return r;
  }
  double step = o.initial_step;
  while (true) {
    if (step < o.mesh_tolerance) {
      r.status = DerivativeFreeStatus::kConverged;
      r.message = "mesh " + std::to_string(step) + " below the tolerance " + std::to_string(o.mesh_tolerance);
      break;
    }
    // The complete poll, in a fixed order: +Δ e_0, −Δ e_0, +Δ e_1, ...
    std::vector<Eigen::VectorXd> poll, fresh;
    for (Eigen::Index j = 0; j < n; ++j)
      for (const double sign : {1.0, -1.0}) {
        Eigen::VectorXd p = r.x;
        p(j) += sign * step;
        if (p(j) < o.lower(j) || p(j) > o.upper(j)) continue;
        poll.push_back(p);
        if (!cache.count(p)) fresh.push_back(p);
      }
    if (r.evaluations + static_cast<int>(fresh.size()) > o.max_evaluations) {
      r.status = DerivativeFreeStatus::kMaxEvaluations;
      r.message = "the next poll would exceed " + std::to_string(o.max_evaluations) + " evaluations (mesh " +
                  std::to_string(step) + ")";
      break;
    }
    if (!fresh.empty()) evaluate(fresh);
    ++r.iterations;
    const Eigen::VectorXd* best = nullptr;
    double best_value = r.value;
    for (const Eigen::VectorXd& p : poll) {
      const double v = cache.at(p);
      if (v < best_value) {
        best_value = v;
        best = &p;
      }
    }
    if (best) {
      r.x = *best;
      r.value = best_value;
    } else {
      step *= 0.5;
    }
  }
  r.final_step = step;
  return r;
}

namespace {

struct NloptState {
  nlopt_opt opt;
  const BatchObjective* objective;
  DerivativeFreeResult* result;
  std::string error;
};

double nlopt_objective(unsigned n, const double* x, double*, void* data) {
  auto* s = static_cast<NloptState*>(data);
  Eigen::VectorXd p = Eigen::Map<const Eigen::VectorXd>(x, n);
  double v = kInf;
  try {
    const std::vector<double> values = (*s->objective)({p});
    if (values.size() != 1) throw std::runtime_error("the objective did not return one value");
    v = finite_or_inf(values[0]);
  } catch (const std::exception& e) {
    // No exception may cross NLopt's C code: stop the run and rethrow after nlopt_optimize.
    s->error = e.what();
    nlopt_force_stop(s->opt);
    return 0.0;
  }
  s->result->history.push_back({p, v});
  ++s->result->evaluations;
  if (v < s->result->value || s->result->x.size() == 0) {
    s->result->x = p;
    s->result->value = v;
  }
  // NLopt's BOBYQA cannot use +inf; a large finite value steers it away from failed points.
  return std::isfinite(v) ? v : std::numeric_limits<double>::max() / 1e10;
}

struct OptDeleter {
  void operator()(nlopt_opt o) const { nlopt_destroy(o); }
};

}  // namespace

DerivativeFreeResult minimize_nlopt(NloptMethod method, const BatchObjective& objective,
                                    const Eigen::VectorXd& x0, const DerivativeFreeOptions& o) {
  if (!objective) invalid("no objective");
  check_start(x0, o);
  const auto n = static_cast<unsigned>(x0.size());
  DerivativeFreeResult r;
  r.method = method == NloptMethod::kBobyqa ? "BOBYQA" : "Sbplx";
  r.value = kInf;
  std::unique_ptr<nlopt_opt_s, OptDeleter> opt(
      nlopt_create(method == NloptMethod::kBobyqa ? NLOPT_LN_BOBYQA : NLOPT_LN_SBPLX, n));
  if (!opt) throw std::runtime_error("minimize_nlopt: nlopt_create failed");
  NloptState state{opt.get(), &objective, &r, {}};
  nlopt_set_min_objective(opt.get(), nlopt_objective, &state);
  nlopt_set_lower_bounds(opt.get(), o.lower.data());
  nlopt_set_upper_bounds(opt.get(), o.upper.data());
  nlopt_set_xtol_abs1(opt.get(), o.xtol_abs);
  nlopt_set_maxeval(opt.get(), o.max_evaluations);
  const Eigen::VectorXd dx = Eigen::VectorXd::Constant(x0.size(), o.initial_step);
  nlopt_set_initial_step(opt.get(), dx.data());
  Eigen::VectorXd x = x0;
  double fmin = 0;
  const nlopt_result code = nlopt_optimize(opt.get(), x.data(), &fmin);
  if (!state.error.empty()) throw std::runtime_error("minimize_nlopt: the objective threw: " + state.error);
  switch (code) {
    case NLOPT_XTOL_REACHED:
    case NLOPT_FTOL_REACHED:
    case NLOPT_SUCCESS:
      r.status = DerivativeFreeStatus::kConverged;
      break;
    case NLOPT_MAXEVAL_REACHED:
      r.status = DerivativeFreeStatus::kMaxEvaluations;
      break;
    default:
      r.status = DerivativeFreeStatus::kFailure;
  }
  r.message = "NLopt return code " + std::to_string(static_cast<int>(code));
  if (!std::isfinite(r.value)) r.status = DerivativeFreeStatus::kFailure;
  return r;
}

}  // namespace stride::analysis
