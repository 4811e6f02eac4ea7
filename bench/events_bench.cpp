/// \file events_bench.cpp
/// What an event costs, on every integrator back end.
///
/// Measures, for CVODE BDF, CVODE Adams, odeint Dormand–Prince 5 and odeint Rosenbrock 4
/// (rtol 1e-10, atol 1e-12 throughout):
///
/// - `events/ball/<backend>`: the bouncing ball (e = 0.8, dropped from 1 m) run to t = 3.5 s
///   (9 impacts, each with a reset v⁺ = −e v⁻ and an integrator restart);
/// - `events/oscillator_<variant>/<backend>`: the harmonic oscillator x'' = −x from
///   (x, v) = (1, 0) run to t = 20π, in three variants that differ only in the guard:
///     `no_guard`      (a) no guard at all: the cost of the flow alone;
///     `pass_through`  (b) guard g = x, direction either, no reset: 20 crossings that are
///                         located and logged without restarting the integrator;
///     `restart`       (c) the same guard with an explicit identity reset lambda, which forces
///                         a restart (order 1, fresh step size) at each of the 20 events.
///
/// How to read it. The benchmark time ("Time", manual wall-clock timing of `Simulator::run`)
/// is per whole run. The counters are per run, except the `*_per_event` ones:
///   events               events logged in the run
///   us_per_event         wall time of the run divided by its events [µs]
///   rhs_per_event        flow evaluations (including difference-quotient Jacobians) / events
///   guard_evals_per_event guard-vector evaluations / events
///   rhs_evals, guard_evals, jac_evals, steps, segments   the raw SolverCounters
///   extra_rhs_fraction   (variants b and c) (rhs(b or c) − rhs(a)) / rhs(a): the share of
///                        flow evaluations added by event location (b) and by restarts (c)
///   extra_steps_fraction the same for accepted steps
///   max_event_time_error largest |t_event − analytic event time| [s]
///   final_error          (oscillator) |x(20π) − 1|, to see that the variants are equally
///                        accurate
/// The rhs and step counts are deterministic; only the times vary between machines.
/// bench/summarize.py turns the JSON output into a per-back-end table.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "stride/hybrid/simulator.hpp"
#include "stride/models/classic/bouncing_ball.hpp"

namespace {

using stride::hybrid::HybridSystem;
using stride::hybrid::SimulationResult;
using stride::hybrid::Simulator;
using stride::hybrid::SimulatorOptions;
using stride::hybrid::Vector;

constexpr double kRtol = 1e-10;
constexpr double kAtol = 1e-12;
constexpr double kBallEndTime = 3.5;
constexpr double kOscillatorEndTime = 20.0 * std::numbers::pi;

/// One integrator configuration under test.
struct BackendCase {
  const char* name;
  stride::hybrid::Backend backend;
  stride::hybrid::CvodeMethod cvode_method;
  stride::hybrid::OdeintStepper odeint_stepper;
};

const std::vector<BackendCase>& backend_cases() {
  using stride::hybrid::Backend;
  using stride::hybrid::CvodeMethod;
  using stride::hybrid::OdeintStepper;
  static const std::vector<BackendCase> cases = {
      {"cvode_bdf", Backend::kCvode, CvodeMethod::kBdf, OdeintStepper::kDormandPrince5},
      {"cvode_adams", Backend::kCvode, CvodeMethod::kAdams, OdeintStepper::kDormandPrince5},
      {"odeint_dopri5", Backend::kOdeint, CvodeMethod::kBdf, OdeintStepper::kDormandPrince5},
      {"odeint_rosenbrock4", Backend::kOdeint, CvodeMethod::kBdf, OdeintStepper::kRosenbrock4},
  };
  return cases;
}

/// Options of a back end at the benchmark's tolerances (dense output off: only the events and
/// the work are of interest).
SimulatorOptions options_for(const BackendCase& c) {
  SimulatorOptions options;
  options.backend = c.backend;
  options.cvode_method = c.cvode_method;
  options.odeint_stepper = c.odeint_stepper;
  options.linear_solver = stride::hybrid::LinearSolver::kDense;
  options.rtol = kRtol;
  options.atol = kAtol;
  options.record_dense_output = false;
  return options;
}

/// Guard variant of the oscillator.
enum class OscillatorGuard {
  kNone,         ///< (a) no guard
  kPassThrough,  ///< (b) g = x, either direction, no reset: logged without restart
  kRestart,      ///< (c) g = x with an explicit identity reset: restart at every event
};

/// Harmonic oscillator x'' = −x, state (x, v), with analytic Jacobian, and the chosen guard.
std::shared_ptr<const HybridSystem> make_oscillator(OscillatorGuard variant) {
  using stride::hybrid::MatOut;
  using stride::hybrid::VecOut;
  using stride::hybrid::VecRef;
  stride::hybrid::Mode mode;
  mode.name = "oscillator";
  mode.dimension = 2;
  mode.flow.rhs = [](double, VecRef x, VecOut dx) {
    dx[0] = x[1];
    dx[1] = -x[0];
  };
  mode.flow.jacobian = [](double, VecRef, MatOut jac) {
    jac(0, 1) = 1.0;
    jac(1, 0) = -1.0;
  };
  if (variant != OscillatorGuard::kNone) {
    stride::hybrid::Guard guard;
    guard.name = "zero_crossing";
    guard.function = [](double, VecRef x) { return x[0]; };
    guard.direction = stride::hybrid::Crossing::kEither;
    guard.gradient = [](double, VecRef, VecOut grad) { grad << 1.0, 0.0; };
    if (variant == OscillatorGuard::kRestart) {
      guard.reset = [](double, VecRef x) { return Vector(x); };
    }
    mode.guards.push_back(std::move(guard));
  }
  return std::make_shared<const HybridSystem>(std::vector<stride::hybrid::Mode>{std::move(mode)});
}

/// Analytic event times of the oscillator from (1, 0): π/2 + kπ.
double oscillator_event_time(int k) { return std::numbers::pi * (0.5 + k); }

/// Largest |t_event − analytic(k)| over the run's events (k = 0, 1, ...).
template <class Analytic>
double max_event_time_error(const SimulationResult& result, Analytic analytic) {
  double worst = 0.0;
  for (size_t k = 0; k < result.trajectory.events.size(); ++k) {
    worst = std::max(worst, std::abs(result.trajectory.events[k].time - analytic(static_cast<int>(k))));
  }
  return worst;
}

/// Runs `simulator` once per iteration under manual wall-clock timing and returns the last
/// result; reports an error (and returns nothing) if a run did not end normally.
std::optional<SimulationResult> timed_runs(benchmark::State& state, Simulator& simulator, const Vector& x0,
                                           double t_end, double* seconds) {
  SimulationResult result;
  *seconds = 0.0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    SimulationResult r = simulator.run(0, 0.0, x0, t_end);
    const auto stop = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(stop - start).count();
    state.SetIterationTime(elapsed);
    *seconds += elapsed;
    benchmark::DoNotOptimize(r.final_state.data());
    result = std::move(r);
  }
  if (!result.status.ok()) {
    state.SkipWithError(("run did not end normally: " + result.status.message).c_str());
    return std::nullopt;
  }
  return result;
}

/// Sets the counters shared by all event benchmarks.
void report_work(benchmark::State& state, const SimulationResult& result, double seconds) {
  const auto& c = result.counters;
  const double events = static_cast<double>(result.trajectory.events.size());
  const double iterations = static_cast<double>(state.iterations());
  state.counters["events"] = events;
  state.counters["rhs_evals"] = static_cast<double>(c.rhs_evaluations);
  state.counters["jac_evals"] = static_cast<double>(c.jacobian_evaluations);
  state.counters["guard_evals"] = static_cast<double>(c.guard_evaluations);
  state.counters["steps"] = static_cast<double>(c.steps);
  state.counters["segments"] = static_cast<double>(c.segments);
  state.counters["us_per_run"] = 1e6 * seconds / iterations;
  if (events > 0) {
    state.counters["us_per_event"] = 1e6 * seconds / iterations / events;
    state.counters["rhs_per_event"] = static_cast<double>(c.rhs_evaluations) / events;
    state.counters["guard_evals_per_event"] = static_cast<double>(c.guard_evaluations) / events;
    state.counters["steps_per_event"] = static_cast<double>(c.steps) / events;
  }
}

/// `events/ball/<backend>`: bouncing ball to t = 3.5 s.
void bm_ball(benchmark::State& state, const BackendCase& backend) {
  stride::models::BouncingBallParams params;
  params.restitution = 0.8;
  params.height = 1.0;
  Simulator simulator(stride::models::make_bouncing_ball(params), options_for(backend));
  const Vector x0 = stride::models::bouncing_ball_initial_state(params);
  double seconds = 0.0;
  const auto result = timed_runs(state, simulator, x0, kBallEndTime, &seconds);
  if (!result) return;
  report_work(state, *result, seconds);
  state.counters["max_event_time_error"] = max_event_time_error(
      *result, [&](int k) { return stride::models::bouncing_ball_impact_time(params, k + 1); });
}

/// `events/oscillator_<variant>/<backend>`: harmonic oscillator to t = 20π.
void bm_oscillator(benchmark::State& state, const BackendCase& backend, OscillatorGuard variant) {
  const SimulatorOptions options = options_for(backend);
  Vector x0(2);
  x0 << 1.0, 0.0;
  // Variant (a) once, untimed, as the reference of the extra-work fractions (the counts are
  // deterministic, so this is the same run the no_guard benchmark times).
  stride::hybrid::SolverCounters baseline;
  if (variant != OscillatorGuard::kNone) {
    Simulator reference(make_oscillator(OscillatorGuard::kNone), options);
    baseline = reference.run(0, 0.0, x0, kOscillatorEndTime).counters;
  }
  Simulator simulator(make_oscillator(variant), options);
  double seconds = 0.0;
  const auto result = timed_runs(state, simulator, x0, kOscillatorEndTime, &seconds);
  if (!result) return;
  report_work(state, *result, seconds);
  state.counters["final_error"] = std::abs(result->final_state[0] - std::cos(kOscillatorEndTime));
  if (variant != OscillatorGuard::kNone) {
    const auto& c = result->counters;
    state.counters["extra_rhs_fraction"] = static_cast<double>(c.rhs_evaluations - baseline.rhs_evaluations) /
                                           static_cast<double>(baseline.rhs_evaluations);
    state.counters["extra_steps_fraction"] =
        static_cast<double>(c.steps - baseline.steps) / static_cast<double>(baseline.steps);
    state.counters["max_event_time_error"] = max_event_time_error(*result, oscillator_event_time);
  }
}

}  // namespace

int main(int argc, char** argv) {
  for (const BackendCase& backend : backend_cases()) {
    const std::string suffix = std::string("/") + backend.name;
    benchmark::RegisterBenchmark(("events/ball" + suffix).c_str(), bm_ball, backend)
        ->UseManualTime()
        ->Unit(benchmark::kMicrosecond);
    const std::pair<const char*, OscillatorGuard> variants[] = {
        {"no_guard", OscillatorGuard::kNone},
        {"pass_through", OscillatorGuard::kPassThrough},
        {"restart", OscillatorGuard::kRestart},
    };
    for (const auto& [name, variant] : variants) {
      benchmark::RegisterBenchmark(("events/oscillator_" + std::string(name) + suffix).c_str(), bm_oscillator,
                                   backend, variant)
          ->UseManualTime()
          ->Unit(benchmark::kMicrosecond);
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
