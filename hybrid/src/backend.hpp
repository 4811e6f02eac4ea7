#pragma once
/// \file backend.hpp
/// The interface the event loop drives: one integrator library advancing one mode's flow,
/// one internal step at a time, locating the guard crossings of a GuardMonitor.

#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "guard_monitor.hpp"
#include "stride/hybrid/simulator.hpp"
#include "stride/hybrid/trajectory.hpp"

namespace stride::hybrid::detail {

/// What one call of `IntegratorBackend::step` did.
struct StepOutcome {
  enum class Kind {
    kStep,     ///< an internal step ended at `t`, no crossing in it
    kRoot,     ///< a guard crossing was located at `t` (state() is the state there)
    kStop,     ///< the stop time was reached (state() is the state there)
    kFailure,  ///< the integrator failed; `reason` and `message` say why
  };
  Kind kind = Kind::kStep;
  double t = 0.0;
  StopReason reason = StopReason::kSolverFailure;
  std::string message;
  std::vector<int> roots;  ///< guards the back end located at `t` (kRoot)
  /// The sign change of each of `roots` (kRising or kFalling), in the same order.
  std::vector<Crossing> directions;
};

/// One integrator library. A back end instance is owned by one Simulator and reused across
/// segments and runs.
class IntegratorBackend {
 public:
  virtual ~IntegratorBackend() = default;
  /// Begins integrating mode `mode_index` from (t0, x0) towards `t_stop`, watching the
  /// guards of `monitor` (already configured and armed for this segment).
  virtual void start(int mode_index, const Mode& mode, double t0, const Vector& x0, double t_stop,
                     GuardMonitor& monitor) = 0;
  /// Takes one internal step (or locates a crossing inside it).
  virtual StepOutcome step() = 0;
  /// After a kRoot outcome whose event leaves mode and state unchanged (no reset), continues
  /// the same integration from the root without a restart: the next `step()` goes on from
  /// there, and the guard just located is not reported again.
  virtual void resume_after_root() = 0;
  /// State at the time of the last outcome.
  [[nodiscard]] virtual const Vector& state() const = 0;
  /// Dense output at t within the last internal step [step_begin(), step_end()].
  virtual void interpolate(double t, VecOut x) = 0;
  [[nodiscard]] virtual double step_begin() const = 0;
  [[nodiscard]] virtual double step_end() const = 0;
  /// The interpolant of the last internal step, restricted to [t_begin, t_end].
  [[nodiscard]] virtual StepPolynomial step_polynomial(double t_begin, double t_end) = 0;
  /// If a user callback threw inside the integrator, rethrows it (then clears it).
  void rethrow_pending() {
    if (pending_) {
      auto e = pending_;
      pending_ = nullptr;
      std::rethrow_exception(e);
    }
  }

 protected:
  /// An exception from a user callback, caught at the C/odeint boundary.
  std::exception_ptr pending_;
};

std::unique_ptr<IntegratorBackend> make_cvode_backend(const HybridSystem& system,
                                                      const SimulatorOptions& options,
                                                      SolverCounters& counters);
std::unique_ptr<IntegratorBackend> make_odeint_backend(const HybridSystem& system,
                                                       const SimulatorOptions& options,
                                                       SolverCounters& counters);

}  // namespace stride::hybrid::detail
