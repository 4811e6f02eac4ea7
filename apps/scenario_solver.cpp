// [solver] of a scenario file, and the spelling of the solver settings.

#include <limits>
#include <stdexcept>

#include "error.hpp"
#include "json.hpp"
#include "scenario.hpp"
#include "scenario_toml.hpp"

namespace stride::cli {

void parse_solver(const TomlTable& solver, hybrid::SimulatorOptions& o) {
  solver.check_keys({"backend", "method", "linear_solver", "band_upper", "band_lower", "stepper", "rtol",
                     "atol", "max_step", "initial_step", "max_steps_per_segment", "max_events",
                     "zeno_min_interval", "zeno_event_count", "simultaneity_tolerance", "rearm_tolerance"});
  if (const auto i = solver.choice("backend", {"cvode", "odeint"})) {
    o.backend = *i == 0 ? hybrid::Backend::kCvode : hybrid::Backend::kOdeint;
  }
  if (const auto i = solver.choice("method", {"bdf", "adams"})) {
    o.cvode_method = *i == 0 ? hybrid::CvodeMethod::kBdf : hybrid::CvodeMethod::kAdams;
  }
  if (const auto i = solver.choice("linear_solver", {"dense", "banded", "klu"})) {
    o.linear_solver = *i == 0   ? hybrid::LinearSolver::kDense
                      : *i == 1 ? hybrid::LinearSolver::kBanded
                                : hybrid::LinearSolver::kKlu;
  }
  if (const auto i = solver.choice("stepper", {"dopri5", "rosenbrock4"})) {
    o.odeint_stepper = *i == 0 ? hybrid::OdeintStepper::kDormandPrince5 : hybrid::OdeintStepper::kRosenbrock4;
  }
  constexpr long kIntMax = std::numeric_limits<int>::max();
  if (const auto v = solver.integer("band_upper", 0, kIntMax)) o.band_upper = static_cast<int>(*v);
  if (const auto v = solver.integer("band_lower", 0, kIntMax)) o.band_lower = static_cast<int>(*v);
  if (const auto v = solver.number("rtol")) o.rtol = *v;
  if (const auto v = solver.number("atol")) o.atol = *v;
  if (const auto v = solver.number("max_step")) o.max_step = *v;
  if (const auto v = solver.number("initial_step")) o.initial_step = *v;
  if (const auto v = solver.integer("max_steps_per_segment", 1, std::numeric_limits<long>::max())) {
    o.max_steps_per_segment = *v;
  }
  if (const auto v = solver.integer("max_events", 1, kIntMax)) o.max_events = static_cast<int>(*v);
  if (const auto v = solver.number("zeno_min_interval")) o.zeno_min_interval = *v;
  if (const auto v = solver.integer("zeno_event_count", 1, kIntMax))
    o.zeno_event_count = static_cast<int>(*v);
  if (const auto v = solver.number("simultaneity_tolerance")) o.simultaneity_tolerance = *v;
  if (const auto v = solver.number("rearm_tolerance")) o.rearm_tolerance = *v;
}

void validate_options(const Scenario& s, const Diagnostics& diag, long solver_line) {
  try {
    s.options.validate();
  } catch (const std::invalid_argument& e) {
    diag.fail(solver_line, std::string("[solver]: ") + e.what());
  }
  if (s.options.linear_solver == hybrid::LinearSolver::kKlu && s.options.backend == hybrid::Backend::kCvode &&
      s.options.cvode_method == hybrid::CvodeMethod::kBdf) {
    const hybrid::HybridSystem& sys = *s.instance.system;
    for (const hybrid::Mode& mode : sys.modes()) {
      if (!mode.flow.has_sparsity()) {
        diag.fail(solver_line, "[solver] linear_solver = \"klu\" needs a sparsity pattern, but mode '" +
                                   mode.name + "' of model '" + s.model +
                                   "' has none; use \"dense\" or \"banded\"");
      }
    }
  }
}

hybrid::Backend parse_backend(std::string_view name) {
  if (name == "cvode") return hybrid::Backend::kCvode;
  if (name == "odeint") return hybrid::Backend::kOdeint;
  throw InputError("unknown backend '" + one_line(name) + "' (expected 'cvode' or 'odeint')");
}

void override_backend(Scenario& scenario, std::string_view backend) {
  scenario.options.backend = parse_backend(backend);
  validate_options(scenario, Diagnostics(scenario.path.string()), 0);
}

std::string_view backend_name(hybrid::Backend backend) {
  return backend == hybrid::Backend::kCvode ? "cvode" : "odeint";
}

std::string_view method_name(hybrid::CvodeMethod method) {
  return method == hybrid::CvodeMethod::kBdf ? "bdf" : "adams";
}

std::string_view linear_solver_name(hybrid::LinearSolver solver) {
  switch (solver) {
    case hybrid::LinearSolver::kDense:
      return "dense";
    case hybrid::LinearSolver::kBanded:
      return "banded";
    case hybrid::LinearSolver::kKlu:
      return "klu";
  }
  return "?";
}

std::string_view stepper_name(hybrid::OdeintStepper stepper) {
  return stepper == hybrid::OdeintStepper::kDormandPrince5 ? "dopri5" : "rosenbrock4";
}

std::string describe_solver(const hybrid::SimulatorOptions& o) {
  std::string text(backend_name(o.backend));
  if (o.backend == hybrid::Backend::kCvode) {
    text += " " + std::string(method_name(o.cvode_method));
    if (o.cvode_method == hybrid::CvodeMethod::kBdf)
      text += "/" + std::string(linear_solver_name(o.linear_solver));
  } else {
    text += " " + std::string(stepper_name(o.odeint_stepper));
  }
  text += ", rtol " + format_number(o.rtol) + ", atol " + format_number(o.atol);
  if (o.max_step > 0.0) text += ", max_step " + format_number(o.max_step);
  text += ", max_events " + std::to_string(o.max_events);
  return text;
}

}  // namespace stride::cli
