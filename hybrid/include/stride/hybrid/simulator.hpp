#pragma once
/// \file simulator.hpp
/// Runs a HybridSystem mode by mode through its events, on CVODE or Boost.Odeint.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "stride/hybrid/hybrid_system.hpp"
#include "stride/hybrid/trajectory.hpp"

namespace stride::hybrid {

/// Which integrator library advances the flows.
enum class Backend {
  kCvode,   ///< SUNDIALS CVODE with its own root finding (CVodeRootInit)
  kOdeint,  ///< Boost.Odeint dense-output steppers, events located on the interpolant
};

/// CVODE's linear multistep family.
enum class CvodeMethod {
  kAdams,  ///< non-stiff: Adams–Moulton with fixed-point iteration
  kBdf,    ///< stiff: BDF with Newton iteration and the linear solver below
};

/// Linear solver of CVODE's Newton iteration (BDF only).
enum class LinearSolver {
  kDense,
  kBanded,  ///< needs `band_upper` and `band_lower`
  kKlu,     ///< SuiteSparse KLU; needs `Flow::sparsity` and a Jacobian
};

/// Boost.Odeint stepper.
enum class OdeintStepper {
  kDormandPrince5,  ///< runge_kutta_dopri5 dense output (non-stiff)
  kRosenbrock4,     ///< rosenbrock4 dense output (stiff; uses the flow's Jacobian or differences)
};

/// Settings of a run; `validate()` throws std::invalid_argument on nonsense.
struct SimulatorOptions {
  Backend backend = Backend::kCvode;
  double rtol = 1e-8;
  double atol = 1e-10;
  /// Per-component absolute tolerance (CVODE); empty means the scalar `atol`. The odeint back
  /// end, whose controllers take one scalar, uses the smallest entry.
  Vector atol_vector;
  double max_step = 0.0;      ///< 0: unlimited
  double initial_step = 0.0;  ///< 0: chosen by the integrator
  long max_steps_per_segment = 500000;
  CvodeMethod cvode_method = CvodeMethod::kBdf;
  LinearSolver linear_solver = LinearSolver::kDense;
  int band_upper = -1;
  int band_lower = -1;
  OdeintStepper odeint_stepper = OdeintStepper::kDormandPrince5;

  int max_events = 100000;  ///< the run stops with kEventLimit after this many events
  /// Zeno detection: `zeno_event_count` consecutive events each closer than
  /// `zeno_min_interval` (seconds) to the previous one stop the run with kZeno.
  double zeno_min_interval = 1e-9;
  int zeno_event_count = 8;
  /// Zeno detection, second rule: `zeno_unresolved_count` consecutive events whose guard never
  /// got farther than `rearm_tolerance` from zero since the previous event (the motion between
  /// events is below what the tolerances resolve; e.g. a ball bouncing lower than 1 nm) stop
  /// the run with kZeno — before integration error can carry the state through the guard.
  int zeno_unresolved_count = 3;
  /// Guards whose crossings lie within this time (times max(1, |t|)) of the first located
  /// crossing are reported as simultaneous.
  double simultaneity_tolerance = 1e-10;
  /// A guard that starts a segment on the wrong side by more than this is treated as a
  /// genuine crossing instead of being re-armed (see Guard).
  double rearm_tolerance = 1e-9;
  bool record_dense_output = true;

  void validate() const;
};

/// Why a run stopped.
enum class StopReason {
  kEndTime,        ///< reached t_end
  kTerminalEvent,  ///< a terminal guard fired
  kEventLimit,     ///< `max_events` events
  kZeno,           ///< events accumulating (see SimulatorOptions)
  kNonFinite,      ///< a flow, guard or reset produced NaN/Inf
  kSolverFailure,  ///< the integrator failed (step size underflow, too much work, ...)
  kObserverStop,   ///< a SimulationObserver callback returned ObserverAction::kStop
};

/// Human-readable name of a StopReason ("end_time", "zeno", ...).
std::string_view to_string(StopReason reason);

/// Outcome of a run: a reason, the time it happened, the guard that ended it (typed, so that
/// no caller parses `message`) and a message for people.
struct SimulationStatus {
  StopReason reason = StopReason::kEndTime;
  double time = 0.0;
  std::string message;
  /// The guard that ended the run, as its index in the guard list of mode `guard_mode`: the
  /// terminal guard (kTerminalEvent); the guard of the last event (kZeno, kEventLimit, and
  /// kObserverStop when SimulationObserver::on_event stopped the run); the guard whose reset
  /// returned a non-finite state (kNonFinite). Empty for every other ending.
  std::optional<int> guard;
  std::string guard_name;  ///< name of `guard` ("" when empty)
  int guard_mode = -1;     ///< the mode `guard` belongs to (EventRecord::mode_before); −1 when empty
  /// True for the normal endings: end time, a terminal event, or a stop the observer asked for.
  [[nodiscard]] bool ok() const {
    return reason == StopReason::kEndTime || reason == StopReason::kTerminalEvent ||
           reason == StopReason::kObserverStop;
  }
};

/// Work done by the integrator during a run.
struct SolverCounters {
  long rhs_evaluations = 0;       ///< calls of flow.rhs (including difference-quotient Jacobians)
  long jacobian_evaluations = 0;  ///< calls of a user Jacobian
  long guard_evaluations = 0;     ///< evaluations of the mode's guard vector
  long steps = 0;                 ///< accepted integrator steps
  long segments = 0;              ///< (re)starts of the integrator
};

/// Everything a run produces.
struct SimulationResult {
  SimulationStatus status;
  HybridTrajectory trajectory;
  SolverCounters counters;
  int final_mode = 0;
  Vector final_state;
  double final_time = 0.0;
};

/// What an observer callback tells the simulator to do next.
enum class ObserverAction {
  kContinue,  ///< go on
  kStop,      ///< end the run with StopReason::kObserverStop (see SimulationObserver)
};

/// Callbacks a run calls as it advances (Boost.Odeint's observers, Ceres' IterationCallback):
/// the library computes, the caller watches, streams or stops. Either may be empty. With
/// `SimulatorOptions::record_dense_output = false` a caller can stream the steps instead of
/// storing them. An exception thrown by a callback propagates out of Simulator::run unchanged.
///
/// A kStop ends the run at the time of the call that returned it, unless the run ends there
/// anyway (end time, or an event that ends the run: those keep their reason):
/// - from `on_step` at the end of a step: at (t, x), in `mode`;
/// - from `on_step` at a step cut short by an event (see below): at (t_event, x⁻), before the
///   event, which is not recorded;
/// - from `on_event`: right after the event, at x⁺ in the event's target mode; the status names
///   the event's guard.
struct SimulationObserver {
  /// Called once for every accepted integrator step (SolverCounters::steps of a run that ends
  /// normally), with the time the step ended, the state there and the current mode. A step cut
  /// short by an event that restarts the integration (reset, mode change, terminal guard,
  /// simultaneous crossings) or ends the run ends at that event: on_step gets (t_event, x⁻, mode
  /// before) and is called before on_event. A step through which a pass-through event was only
  /// logged is reported once, at its end. A step after which the integrator fails is not reported.
  std::function<ObserverAction(double t, VecRef x, int mode)> on_step;
  /// Called after every event has been recorded in the trajectory (also for the event that ends
  /// the run).
  std::function<ObserverAction(const EventRecord& event)> on_event;
};

/// Per-run workspace around one HybridSystem (Drake's Context): owns the integrator memory
/// (RAII around SUNDIALS handles), is move-only, and may be reused for many runs. Use one per
/// thread; the system itself is shared read-only.
class Simulator {
 public:
  explicit Simulator(std::shared_ptr<const HybridSystem> system, SimulatorOptions options = {});
  /// Convenience: copies `system`.
  explicit Simulator(const HybridSystem& system, SimulatorOptions options = {});
  ~Simulator();
  Simulator(Simulator&&) noexcept;
  Simulator& operator=(Simulator&&) noexcept;
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  /// Simulates from (t0, x0) in `mode` until t_end or another StopReason, calling `observer`
  /// after every step and every event (see SimulationObserver).
  /// \throws std::invalid_argument on misuse: wrong dimension of x0, non-finite x0,
  ///   t_end < t0, unknown mode, a reset returning the wrong dimension, or an exception
  ///   thrown by a user callback (rethrown with context).
  SimulationResult run(int mode, double t0, const Vector& x0, double t_end,
                       const SimulationObserver& observer = {});
  /// The same with the mode given by name. \throws std::invalid_argument for an unknown mode.
  SimulationResult run(std::string_view mode, double t0, const Vector& x0, double t_end,
                       const SimulationObserver& observer = {});

  [[nodiscard]] const HybridSystem& system() const;
  [[nodiscard]] const SimulatorOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace stride::hybrid
