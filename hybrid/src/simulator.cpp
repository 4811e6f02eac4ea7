/// \file simulator.cpp
/// The event loop shared by both back ends: integrate a mode until a crossing, collect every
/// guard crossing within the simultaneity window, take the one of highest priority (then
/// lowest index), apply its reset, log the event, watch for Zeno behaviour, and go on.

#include "stride/hybrid/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "backend.hpp"
#include "guard_monitor.hpp"

namespace stride::hybrid {
namespace {

[[noreturn]] void misuse(const std::string& what) { throw std::invalid_argument(what); }

/// Index of the first constraint guard of `mode` that is strictly violated at (t, x) — beyond
/// `tolerance` on the side its crossing leads to — or −1 (Guard::constraint).
int violated_constraint(const Mode& mode, double t, const Vector& x, double tolerance) {
  for (std::size_t i = 0; i < mode.guards.size(); ++i) {
    const Guard& g = mode.guards[i];
    if (!g.constraint || g.direction == Crossing::kEither) continue;
    const double v = g.function(t, x);
    if ((g.direction == Crossing::kFalling && v < -tolerance) ||
        (g.direction == Crossing::kRising && v > tolerance))
      return static_cast<int>(i);
  }
  return -1;
}

}  // namespace

std::string_view to_string(StopReason reason) {
  switch (reason) {
    case StopReason::kEndTime:
      return "end_time";
    case StopReason::kTerminalEvent:
      return "terminal_event";
    case StopReason::kEventLimit:
      return "event_limit";
    case StopReason::kZeno:
      return "zeno";
    case StopReason::kNonFinite:
      return "non_finite";
    case StopReason::kSolverFailure:
      return "solver_failure";
  }
  return "unknown";
}

void SimulatorOptions::validate() const {
  auto positive_finite = [](double v) { return std::isfinite(v) && v > 0.0; };
  auto nonneg_finite = [](double v) { return std::isfinite(v) && v >= 0.0; };
  std::ostringstream msg;
  msg << "SimulatorOptions: ";
  if (!positive_finite(rtol))
    misuse(msg.str() + "rtol must be positive and finite, got " + std::to_string(rtol));
  if (!nonneg_finite(atol))
    misuse(msg.str() + "atol must be non-negative and finite, got " + std::to_string(atol));
  if (atol_vector.size() > 0 && (!atol_vector.allFinite() || atol_vector.minCoeff() < 0.0)) {
    misuse(msg.str() + "atol_vector entries must be non-negative and finite");
  }
  if (!nonneg_finite(max_step)) misuse(msg.str() + "max_step must be >= 0 (0: unlimited)");
  if (!nonneg_finite(initial_step)) misuse(msg.str() + "initial_step must be >= 0 (0: automatic)");
  if (max_steps_per_segment <= 0) misuse(msg.str() + "max_steps_per_segment must be positive");
  if (max_events < 0) misuse(msg.str() + "max_events must be >= 0");
  if (!nonneg_finite(zeno_min_interval)) misuse(msg.str() + "zeno_min_interval must be >= 0");
  if (zeno_event_count < 1) misuse(msg.str() + "zeno_event_count must be >= 1");
  if (zeno_unresolved_count < 1) misuse(msg.str() + "zeno_unresolved_count must be >= 1");
  if (!nonneg_finite(simultaneity_tolerance)) misuse(msg.str() + "simultaneity_tolerance must be >= 0");
  if (!nonneg_finite(rearm_tolerance)) misuse(msg.str() + "rearm_tolerance must be >= 0");
  if (backend == Backend::kCvode && linear_solver == LinearSolver::kBanded &&
      (band_upper < 0 || band_lower < 0)) {
    misuse(msg.str() + "the banded linear solver needs band_upper >= 0 and band_lower >= 0");
  }
  if (backend == Backend::kCvode && linear_solver != LinearSolver::kDense &&
      cvode_method != CvodeMethod::kBdf) {
    misuse(msg.str() + "banded and KLU linear solvers need cvode_method = kBdf");
  }
}

struct Simulator::Impl {
  std::shared_ptr<const HybridSystem> system;
  SimulatorOptions options;
  SolverCounters counters;
  detail::GuardMonitor monitor;
  std::unique_ptr<detail::IntegratorBackend> backend;

  Impl(std::shared_ptr<const HybridSystem> sys, SimulatorOptions opts)
      : system(std::move(sys)), options(std::move(opts)) {
    if (!system) misuse("Simulator: the system is null");
    options.validate();
    backend = options.backend == Backend::kCvode ? detail::make_cvode_backend(*system, options, counters)
                                                 : detail::make_odeint_backend(*system, options, counters);
  }

  /// Every guard that crosses within the simultaneity window around t_event, taken first.
  std::vector<int> crossing_set(const Mode& mode, const std::vector<int>& located, double t_event) {
    std::vector<int> set = located;
    const int ng = static_cast<int>(mode.guards.size());
    const double w = options.simultaneity_tolerance * std::max(1.0, std::abs(t_event));
    const double ta = std::max(backend->step_begin(), t_event - w);
    const double tb = std::min(std::max(backend->step_end(), t_event), t_event + w);
    Vector xa(mode.dimension);
    Vector xb(mode.dimension);
    std::vector<double> ga(static_cast<size_t>(ng));
    std::vector<double> gb(static_cast<size_t>(ng));
    backend->interpolate(ta, xa);
    backend->interpolate(tb, xb);
    if (monitor.evaluate(ta, xa, ga.data()) && monitor.evaluate(tb, xb, gb.data())) {
      for (int i = 0; i < ng; ++i) {
        if (monitor.crossed(i, ga[static_cast<size_t>(i)], gb[static_cast<size_t>(i)]) &&
            std::find(set.begin(), set.end(), i) == set.end()) {
          set.push_back(i);
        }
      }
    }
    std::sort(set.begin(), set.end(), [&](int a, int b) {
      const int pa = mode.guards[static_cast<size_t>(a)].priority;
      const int pb = mode.guards[static_cast<size_t>(b)].priority;
      return pa != pb ? pa > pb : a < b;
    });
    return set;
  }

  SimulationResult run(int mode_index, double t0, const Vector& x0, double t_end);
};

Simulator::Simulator(std::shared_ptr<const HybridSystem> system, SimulatorOptions options)
    : impl_(std::make_unique<Impl>(std::move(system), std::move(options))) {}
Simulator::Simulator(const HybridSystem& system, SimulatorOptions options)
    : Simulator(std::make_shared<const HybridSystem>(system), std::move(options)) {}
Simulator::~Simulator() = default;
Simulator::Simulator(Simulator&&) noexcept = default;
Simulator& Simulator::operator=(Simulator&&) noexcept = default;

const HybridSystem& Simulator::system() const { return *impl_->system; }
const SimulatorOptions& Simulator::options() const { return impl_->options; }

SimulationResult Simulator::run(std::string_view mode, double t0, const Vector& x0, double t_end) {
  return run(impl_->system->mode_index(mode), t0, x0, t_end);
}

SimulationResult Simulator::run(int mode, double t0, const Vector& x0, double t_end) {
  if (!impl_) misuse("Simulator: used after being moved from");
  return impl_->run(mode, t0, x0, t_end);
}

SimulationResult Simulator::Impl::run(int mode_index, double t0, const Vector& x0, double t_end) {
  const HybridSystem& sys = *system;
  const Mode& first = sys.mode(mode_index);
  if (x0.size() != first.dimension) {
    std::ostringstream msg;
    msg << "Simulator::run: initial state for mode '" << first.name << "': expected dimension "
        << first.dimension << ", got " << x0.size();
    misuse(msg.str());
  }
  if (!x0.allFinite()) misuse("Simulator::run: the initial state is not finite");
  if (!std::isfinite(t0) || !std::isfinite(t_end) || t_end < t0) {
    std::ostringstream msg;
    msg << "Simulator::run: expected finite t0 <= t_end, got t0 = " << t0 << ", t_end = " << t_end;
    misuse(msg.str());
  }

  counters = SolverCounters{};
  SimulationResult result;
  HybridTrajectory& traj = result.trajectory;
  int m = mode_index;
  double t = t0;
  Vector x = x0;
  const double end_tolerance = 16.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(t_end));
  double last_event_time = -std::numeric_limits<double>::infinity();
  int short_intervals = 0;
  int unresolved_events = 0;
  bool restart = true;  // false after a pass-through event: the integration just continues
  auto finish = [&](StopReason reason, double time, std::string message) {
    result.status = SimulationStatus{reason, time, std::move(message)};
    result.final_mode = m;
    result.final_state = x;
    result.final_time = time;
  };

  while (true) {
    const Mode& mode = sys.mode(m);
    Segment seg;
    seg.mode = m;
    seg.t_begin = seg.t_end = t;
    seg.x_begin = seg.x_end = x;
    if (t_end - t <= end_tolerance) {
      traj.segments.push_back(std::move(seg));
      finish(StopReason::kEndTime, t_end, "reached the end time");
      break;
    }
    // A constraint guard already violated at the start of the segment fires at once.
    const int violated = restart ? violated_constraint(mode, t, x, options.rearm_tolerance) : -1;
    double t_event = t;
    Vector x_minus;
    std::vector<int> crossing;
    if (violated >= 0) {
      traj.segments.push_back(std::move(seg));
      x_minus = x;
      crossing = {violated};
    } else {
      if (restart) {
        Vector dx0(mode.dimension);
        ++counters.rhs_evaluations;
        mode.flow.rhs(t, x, dx0);
        if (!dx0.allFinite()) {
          traj.segments.push_back(std::move(seg));
          std::ostringstream msg;
          msg << "flow of mode '" << mode.name << "' returned a non-finite derivative at t = " << t;
          finish(StopReason::kNonFinite, t, msg.str());
          break;
        }
        monitor.configure(mode, options, &counters);
        monitor.arm(t, x, dx0);
        backend->start(m, mode, t, x, t_end, monitor);
      } else {
        backend->resume_after_root();
      }

      detail::StepOutcome out;
      double t_prev = t;
      while (true) {
        out = backend->step();
        backend->rethrow_pending();
        if (out.kind != detail::StepOutcome::Kind::kFailure && options.record_dense_output &&
            out.t > t_prev) {
          seg.steps.push_back(backend->step_polynomial(t_prev, out.t));
        }
        if (out.kind != detail::StepOutcome::Kind::kStep) break;
        t_prev = out.t;
      }
      seg.t_end = out.kind == detail::StepOutcome::Kind::kFailure ? t_prev : out.t;
      seg.x_end = backend->state();
      if (out.kind == detail::StepOutcome::Kind::kFailure) {
        seg.x_end = seg.steps.empty() ? seg.x_begin : seg.sample(seg.t_end);
        x = seg.x_end;
        traj.segments.push_back(std::move(seg));
        finish(out.reason, t_prev, out.message);
        break;
      }
      x = seg.x_end;
      traj.segments.push_back(std::move(seg));
      if (out.kind == detail::StepOutcome::Kind::kStop) {
        finish(StopReason::kEndTime, t_end, "reached the end time");
        break;
      }
      t_event = out.t;
      x_minus = backend->state();
      crossing = crossing_set(mode, out.roots, t_event);
    }

    // A guard crossing at t_event (or a constraint violated at the segment's start).
    EventRecord event;
    event.time = t_event;
    event.mode_before = m;
    event.crossing_guards = crossing;
    event.guard = event.crossing_guards.front();
    const Guard& guard = mode.guards[static_cast<size_t>(event.guard)];
    event.guard_name = guard.name;
    event.mode_after = sys.target_of(m, event.guard);
    event.terminal = guard.terminal;
    event.state_before = x_minus;
    const Mode& target = sys.mode(event.mode_after);
    event.state_after = guard.reset ? guard.reset(t_event, x_minus) : x_minus;
    if (event.state_after.size() != target.dimension) {
      std::ostringstream msg;
      msg << "reset of guard '" << guard.name << "' (mode '" << mode.name << "' -> '" << target.name
          << "'): expected dimension " << target.dimension << ", got " << event.state_after.size();
      misuse(msg.str());
    }
    t = t_event;
    traj.events.push_back(event);
    if (!event.state_after.allFinite()) {
      std::ostringstream msg;
      msg << "reset of guard '" << guard.name << "' returned a non-finite state at t = " << t_event;
      finish(StopReason::kNonFinite, t_event, msg.str());
      break;
    }
    m = event.mode_after;
    x = event.state_after;
    // A lone crossing of a guard without reset that stays in its mode changes nothing: the
    // integration goes on without a restart (CVODE keeps its order and step; this is how
    // SUNDIALS' own examples treat roots, and what Poincaré sections without resets need).
    restart = guard.reset || event.mode_after != event.mode_before || guard.terminal ||
              event.crossing_guards.size() != 1;

    short_intervals = (t_event - last_event_time < options.zeno_min_interval) ? short_intervals + 1 : 0;
    last_event_time = t_event;
    unresolved_events = violated >= 0 || monitor.left_band(event.guard) ? 0 : unresolved_events + 1;
    if (!restart) monitor.forget_band(event.guard);
    if (short_intervals >= options.zeno_event_count) {
      std::ostringstream msg;
      msg << "Zeno behaviour: " << short_intervals + 1 << " events of guard '" << guard.name
          << "' and others less than " << options.zeno_min_interval << " s apart, at t = " << t_event;
      finish(StopReason::kZeno, t_event, msg.str());
      break;
    }
    if (unresolved_events >= options.zeno_unresolved_count) {
      std::ostringstream msg;
      msg << "Zeno behaviour: guard '" << guard.name << "' fired " << unresolved_events
          << " times in a row without moving more than rearm_tolerance = " << options.rearm_tolerance
          << " away from zero between events (accumulating events), at t = " << t_event;
      finish(StopReason::kZeno, t_event, msg.str());
      break;
    }
    if (guard.terminal) {
      finish(StopReason::kTerminalEvent, t_event, "terminal guard '" + guard.name + "' fired");
      break;
    }
    if (static_cast<int>(traj.events.size()) >= options.max_events) {
      finish(StopReason::kEventLimit, t_event,
             "reached the event limit of " + std::to_string(options.max_events));
      break;
    }
  }
  result.counters = counters;
  return result;
}

}  // namespace stride::hybrid
