/// \file simulator.cpp
/// The event loop shared by both back ends: integrate a mode until a crossing, collect every
/// guard crossing within the simultaneity window, take the one of highest priority (then
/// lowest index), apply its reset, log the event, watch for Zeno behaviour, and go on.
///
/// The loop is split into its parts: `integrate_segment` (one mode's flow up to an event or the
/// end, with dense output and the step observer), `make_event` (the event record, the reset
/// and its dimension check), `ZenoMonitor` (the two Zeno rules) and `transition` (what the
/// event does to the run).

#include "stride/hybrid/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>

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

/// The two Zeno rules of SimulatorOptions, applied event by event over one run.
class ZenoMonitor {
 public:
  explicit ZenoMonitor(const SimulatorOptions& options) : options_(options) {}

  /// Records an event of guard `guard_name` at `time`. `resolved`: the guard got farther than
  /// `rearm_tolerance` from zero since the previous event (or the event is a constraint
  /// violated at a segment start). Returns the kZeno message when a rule fires.
  std::optional<std::string> record(double time, bool resolved, const std::string& guard_name) {
    short_intervals_ = (time - last_event_time_ < options_.zeno_min_interval) ? short_intervals_ + 1 : 0;
    last_event_time_ = time;
    unresolved_events_ = resolved ? 0 : unresolved_events_ + 1;
    if (short_intervals_ >= options_.zeno_event_count) {
      std::ostringstream msg;
      msg << "Zeno behaviour: " << short_intervals_ + 1 << " events of guard '" << guard_name
          << "' and others less than " << options_.zeno_min_interval << " s apart, at t = " << time;
      return msg.str();
    }
    if (unresolved_events_ >= options_.zeno_unresolved_count) {
      std::ostringstream msg;
      msg << "Zeno behaviour: guard '" << guard_name << "' fired " << unresolved_events_
          << " times in a row without moving more than rearm_tolerance = " << options_.rearm_tolerance
          << " away from zero between events (accumulating events), at t = " << time;
      return msg.str();
    }
    return std::nullopt;
  }

 private:
  const SimulatorOptions& options_;
  double last_event_time_ = -std::numeric_limits<double>::infinity();
  int short_intervals_ = 0;    ///< consecutive events closer than zeno_min_interval
  int unresolved_events_ = 0;  ///< consecutive events whose guard never left the band
};

/// A guard crossing found at an event, with the direction it was observed in.
struct Crossed {
  int guard = 0;
  Crossing direction = Crossing::kRising;
};

/// Where a segment's integration stopped for an event: a located crossing (or a constraint
/// violated at the segment's start, `at_start`).
struct PendingEvent {
  double time = 0.0;
  Vector x_minus;
  std::vector<Crossed> crossing;  ///< taken first
  bool at_start = false;
};

/// One run as the event loop advances it.
struct RunState {
  SimulationResult result;
  int mode = 0;
  double t = 0.0;
  Vector x;
  bool restart = true;     ///< false after a pass-through event: the integration just continues
  bool step_open = false;  ///< a counted step whose end on_step has not seen (observer only)
  bool done = false;
};

/// The kObserverStop message: which callback stopped the run, after which guard, and when.
std::string observer_stop_message(const char* callback, double t, const std::string& guard = {}) {
  std::ostringstream msg;
  msg << "stopped by the observer's " << callback;
  if (!guard.empty()) msg << " after guard '" << guard << "'";
  msg << " at t = " << t;
  return msg.str();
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
    case StopReason::kObserverStop:
      return "observer_stop";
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

  SimulationResult run(int mode_index, double t0, const Vector& x0, double t_end,
                       const SimulationObserver& observer);

 private:
  void check_arguments(int mode_index, double t0, const Vector& x0, double t_end) const;
  std::optional<PendingEvent> integrate_segment(RunState& s, const Mode& mode, double t_end,
                                                const SimulationObserver& observer);
  std::vector<Crossed> crossing_set(const Mode& mode, const detail::StepOutcome& out, double t_event);
  EventRecord make_event(const RunState& s, const Mode& mode, const PendingEvent& pending) const;
  void transition(RunState& s, const Mode& mode, const PendingEvent& pending, ZenoMonitor& zeno,
                  const SimulationObserver& observer);

  /// Ends the run: status, final mode, state and time (the guard of `event`, if given).
  static void finish(RunState& s, StopReason reason, double time, std::string message,
                     const EventRecord* event = nullptr) {
    s.result.status = SimulationStatus{};
    s.result.status.reason = reason;
    s.result.status.time = time;
    s.result.status.message = std::move(message);
    if (event != nullptr) {
      s.result.status.guard = event->guard;
      s.result.status.guard_name = event->guard_name;
      s.result.status.guard_mode = event->mode_before;
    }
    s.result.final_mode = s.mode;
    s.result.final_state = s.x;
    s.result.final_time = time;
    s.done = true;
  }

  /// Reports the end of the open step at (t, x) to on_step; true when the observer says stop.
  static bool close_step(RunState& s, double t, VecRef x, int mode, const SimulationObserver& observer) {
    if (!s.step_open) return false;
    s.step_open = false;
    return observer.on_step(t, x, mode) == ObserverAction::kStop;
  }
};

void Simulator::Impl::check_arguments(int mode_index, double t0, const Vector& x0, double t_end) const {
  const Mode& first = system->mode(mode_index);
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
}

/// Every guard that crosses within the simultaneity window around t_event (those the back end
/// located first, with their observed directions), taken first.
std::vector<Crossed> Simulator::Impl::crossing_set(const Mode& mode, const detail::StepOutcome& out,
                                                   double t_event) {
  std::vector<Crossed> set;
  for (std::size_t k = 0; k < out.roots.size(); ++k) set.push_back({out.roots[k], out.directions[k]});
  const auto in_set = [&](int i) {
    return std::any_of(set.begin(), set.end(), [i](const Crossed& c) { return c.guard == i; });
  };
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
      const double before = ga[static_cast<size_t>(i)];
      if (monitor.crossed(i, before, gb[static_cast<size_t>(i)]) && !in_set(i)) {
        set.push_back({i, before < 0.0 ? Crossing::kRising : Crossing::kFalling});
      }
    }
  }
  std::sort(set.begin(), set.end(), [&](const Crossed& a, const Crossed& b) {
    const int pa = mode.guards[static_cast<size_t>(a.guard)].priority;
    const int pb = mode.guards[static_cast<size_t>(b.guard)].priority;
    return pa != pb ? pa > pb : a.guard < b.guard;
  });
  return set;
}

/// Integrates the current mode from (s.t, s.x): restarts the back end (or resumes after a
/// pass-through event), records the segment with its dense output, reports steps to the
/// observer. Returns the crossing that stopped it, or nothing when the run finished (end time,
/// failure, observer stop; `s` then holds the ending).
std::optional<PendingEvent> Simulator::Impl::integrate_segment(RunState& s, const Mode& mode, double t_end,
                                                               const SimulationObserver& observer) {
  HybridTrajectory& traj = s.result.trajectory;
  Segment seg;
  seg.mode = s.mode;
  seg.t_begin = seg.t_end = s.t;
  seg.x_begin = seg.x_end = s.x;
  if (s.restart) {
    Vector dx0(mode.dimension);
    ++counters.rhs_evaluations;
    mode.flow.rhs(s.t, s.x, dx0);
    if (!dx0.allFinite()) {
      traj.segments.push_back(std::move(seg));
      std::ostringstream msg;
      msg << "flow of mode '" << mode.name << "' returned a non-finite derivative at t = " << s.t;
      finish(s, StopReason::kNonFinite, s.t, msg.str());
      return std::nullopt;
    }
    monitor.configure(mode, options, &counters);
    monitor.arm(s.t, s.x, dx0);
    backend->start(s.mode, mode, s.t, s.x, t_end, monitor);
  } else {
    backend->resume_after_root();
  }

  using Kind = detail::StepOutcome::Kind;
  detail::StepOutcome out;
  double t_prev = s.t;
  bool observer_stop = false;
  while (true) {
    const long steps_before = counters.steps;
    out = backend->step();
    backend->rethrow_pending();
    const bool failed = out.kind == Kind::kFailure;
    if (!failed && observer.on_step && counters.steps != steps_before) {
      // A new step while one is still open: the previous step ended at the pass-through event
      // that began this segment (the back end returned no rest of it), i.e. at (s.t, s.x).
      if (close_step(s, s.t, s.x, s.mode, observer)) {
        traj.segments.push_back(std::move(seg));
        finish(s, StopReason::kObserverStop, s.t, observer_stop_message("on_step", s.t));
        return std::nullopt;
      }
      s.step_open = true;
    }
    if (!failed && options.record_dense_output && out.t > t_prev) {
      seg.steps.push_back(backend->step_polynomial(t_prev, out.t));
    }
    if ((out.kind == Kind::kStep || out.kind == Kind::kStop) && s.step_open &&
        close_step(s, out.t, backend->state(), s.mode, observer) && out.kind == Kind::kStep) {
      observer_stop = true;
      break;
    }
    if (out.kind != Kind::kStep) break;
    t_prev = out.t;
  }
  seg.t_end = out.kind == Kind::kFailure ? t_prev : out.t;
  seg.x_end = backend->state();
  if (out.kind == Kind::kFailure) {
    seg.x_end = seg.steps.empty() ? seg.x_begin : seg.sample(seg.t_end);
    s.x = seg.x_end;
    traj.segments.push_back(std::move(seg));
    finish(s, out.reason, t_prev, out.message);
    return std::nullopt;
  }
  s.x = seg.x_end;
  traj.segments.push_back(std::move(seg));
  if (out.kind == Kind::kStop) {
    finish(s, StopReason::kEndTime, t_end, "reached the end time");
    return std::nullopt;
  }
  if (observer_stop) {
    finish(s, StopReason::kObserverStop, out.t, observer_stop_message("on_step", out.t));
    return std::nullopt;
  }
  PendingEvent pending;
  pending.time = out.t;
  pending.x_minus = backend->state();
  pending.crossing = crossing_set(mode, out, out.t);
  return pending;
}

/// The record of the event `pending` in the current mode: the guard taken (the first of the
/// crossing set), its reset applied. \throws std::invalid_argument when the reset returns a
/// state of the wrong dimension for the target mode.
EventRecord Simulator::Impl::make_event(const RunState& s, const Mode& mode,
                                        const PendingEvent& pending) const {
  EventRecord event;
  event.time = pending.time;
  event.mode_before = s.mode;
  for (const Crossed& c : pending.crossing) event.crossing_guards.push_back(c.guard);
  event.guard = pending.crossing.front().guard;
  event.direction = pending.crossing.front().direction;
  const Guard& guard = mode.guards[static_cast<size_t>(event.guard)];
  event.guard_name = guard.name;
  event.mode_after = system->target_of(s.mode, event.guard);
  event.terminal = guard.terminal;
  event.state_before = pending.x_minus;
  const Mode& target = system->mode(event.mode_after);
  event.state_after = guard.reset ? guard.reset(pending.time, pending.x_minus) : pending.x_minus;
  if (event.state_after.size() != target.dimension) {
    std::ostringstream msg;
    msg << "reset of guard '" << guard.name << "' (mode '" << mode.name << "' -> '" << target.name
        << "'): expected dimension " << target.dimension << ", got " << event.state_after.size();
    misuse(msg.str());
  }
  return event;
}

/// Takes the event `pending`: records it, applies it to the run (mode, state, restart), reports
/// it to the observer, and ends the run when the event does (non-finite reset, Zeno, terminal
/// guard, event limit) or the observer says stop.
void Simulator::Impl::transition(RunState& s, const Mode& mode, const PendingEvent& pending,
                                 ZenoMonitor& zeno, const SimulationObserver& observer) {
  EventRecord event = make_event(s, mode, pending);
  const Guard& guard = mode.guards[static_cast<size_t>(event.guard)];
  // A lone crossing of a guard without reset that stays in its mode changes nothing: the
  // integration goes on without a restart (CVODE keeps its order and step; this is how
  // SUNDIALS' own examples treat roots, and what Poincaré sections without resets need).
  const bool restart = guard.reset || event.mode_after != event.mode_before || guard.terminal ||
                       event.crossing_guards.size() != 1;

  // Does the event end the run? (The Zeno rules are not consulted after a non-finite reset.)
  std::optional<std::pair<StopReason, std::string>> ending;
  if (!event.state_after.allFinite()) {
    std::ostringstream msg;
    msg << "reset of guard '" << guard.name << "' returned a non-finite state at t = " << event.time;
    ending.emplace(StopReason::kNonFinite, msg.str());
  } else {
    const bool resolved = pending.at_start || monitor.left_band(event.guard);
    std::optional<std::string> zeno_message = zeno.record(event.time, resolved, guard.name);
    if (!restart) monitor.forget_band(event.guard);
    if (zeno_message) {
      ending.emplace(StopReason::kZeno, std::move(*zeno_message));
    } else if (guard.terminal) {
      ending.emplace(StopReason::kTerminalEvent, "terminal guard '" + guard.name + "' fired");
    } else if (static_cast<int>(s.result.trajectory.events.size()) + 1 >= options.max_events) {
      ending.emplace(StopReason::kEventLimit,
                     "reached the event limit of " + std::to_string(options.max_events));
    }
  }

  // The step this event cuts short ends at x⁻, unless the integration goes on through it.
  if ((restart || ending) && close_step(s, event.time, event.state_before, event.mode_before, observer) &&
      !ending) {
    s.x = event.state_before;
    finish(s, StopReason::kObserverStop, event.time, observer_stop_message("on_step", event.time));
    return;
  }

  s.t = event.time;
  s.result.trajectory.events.push_back(std::move(event));
  const EventRecord& recorded = s.result.trajectory.events.back();
  const bool observer_stop = observer.on_event && observer.on_event(recorded) == ObserverAction::kStop;
  if (ending && ending->first == StopReason::kNonFinite) {  // mode and state stay before the event
    finish(s, ending->first, recorded.time, std::move(ending->second), &recorded);
    return;
  }
  s.mode = recorded.mode_after;
  s.x = recorded.state_after;
  s.restart = restart;
  if (ending) {
    finish(s, ending->first, recorded.time, std::move(ending->second), &recorded);
  } else if (observer_stop) {
    finish(s, StopReason::kObserverStop, recorded.time,
           observer_stop_message("on_event", recorded.time, recorded.guard_name), &recorded);
  }
}

Simulator::Simulator(std::shared_ptr<const HybridSystem> system, SimulatorOptions options)
    : impl_(std::make_unique<Impl>(std::move(system), std::move(options))) {}
Simulator::Simulator(const HybridSystem& system, SimulatorOptions options)
    : Simulator(std::make_shared<const HybridSystem>(system), std::move(options)) {}
Simulator::~Simulator() = default;
Simulator::Simulator(Simulator&&) noexcept = default;
Simulator& Simulator::operator=(Simulator&&) noexcept = default;

const HybridSystem& Simulator::system() const { return *impl_->system; }
const SimulatorOptions& Simulator::options() const { return impl_->options; }

SimulationResult Simulator::run(std::string_view mode, double t0, const Vector& x0, double t_end,
                                const SimulationObserver& observer) {
  return run(impl_->system->mode_index(mode), t0, x0, t_end, observer);
}

SimulationResult Simulator::run(int mode, double t0, const Vector& x0, double t_end,
                                const SimulationObserver& observer) {
  if (!impl_) misuse("Simulator: used after being moved from");
  return impl_->run(mode, t0, x0, t_end, observer);
}

SimulationResult Simulator::Impl::run(int mode_index, double t0, const Vector& x0, double t_end,
                                      const SimulationObserver& observer) {
  check_arguments(mode_index, t0, x0, t_end);
  counters = SolverCounters{};
  RunState s;
  s.mode = mode_index;
  s.t = t0;
  s.x = x0;
  ZenoMonitor zeno(options);
  const double end_tolerance = 16.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(t_end));

  while (!s.done) {
    const Mode& mode = system->mode(s.mode);
    if (t_end - s.t <= end_tolerance) {
      Segment seg;
      seg.mode = s.mode;
      seg.t_begin = seg.t_end = s.t;
      seg.x_begin = seg.x_end = s.x;
      s.result.trajectory.segments.push_back(std::move(seg));
      close_step(s, s.t, s.x, s.mode, observer);  // after a pass-through event at the very end
      finish(s, StopReason::kEndTime, t_end, "reached the end time");
      break;
    }
    // A constraint guard already violated at the start of the segment fires at once.
    const int violated = s.restart ? violated_constraint(mode, s.t, s.x, options.rearm_tolerance) : -1;
    std::optional<PendingEvent> pending;
    if (violated >= 0) {
      Segment seg;
      seg.mode = s.mode;
      seg.t_begin = seg.t_end = s.t;
      seg.x_begin = seg.x_end = s.x;
      s.result.trajectory.segments.push_back(std::move(seg));
      pending.emplace();
      pending->time = s.t;
      pending->x_minus = s.x;
      pending->crossing = {{violated, mode.guards[static_cast<size_t>(violated)].direction}};
      pending->at_start = true;
    } else {
      pending = integrate_segment(s, mode, t_end, observer);
      if (!pending) break;
    }
    transition(s, mode, *pending, zeno, observer);
  }
  s.result.counters = counters;
  return std::move(s.result);
}

}  // namespace stride::hybrid
