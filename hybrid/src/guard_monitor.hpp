#pragma once
/// \file guard_monitor.hpp
/// Evaluates a mode's guards for the integrator back ends, with the re-arming rule and the
/// underflow-safe scaling both back ends share (DESIGN.md, event failure modes 3 and 7).

#include <string>
#include <vector>

#include "stride/hybrid/hybrid_system.hpp"
#include "stride/hybrid/simulator.hpp"

namespace stride::hybrid::detail {

/// Values of |g| below this are reported as ±kTinyGuard, so that the product of two guard
/// values never underflows to zero in SUNDIALS 6.4.1's `glo * ghi < 0` sign test.
inline constexpr double kTinyGuard = 1e-150;

/// The guard vector of the current mode, as seen by the root finders.
///
/// Re-arming (DESIGN.md failure mode 3). At the start t0 of every segment (`arm`), a guard
/// with |g(t0)| ≤ `rearm_tolerance` that is not already strictly on the side it moves to is
/// measured from where it starts:
///  - at t0 itself it reports s·kTinyGuard, with s = sign(ġ(t0)) (so no root sits at t0);
///  - after t0 it reports g − g(t0), so leaving the surface in direction s is no crossing,
///    while returning to the start (a ball reset a rounding error below the floor with a tiny
///    rebound, even within one integrator step) is one, located where it comes back;
///  - once g itself has the strict sign s it reports g (keyed on the time that happened, so
///    evaluations that go back in time during root finding see the same values).
class GuardMonitor {
 public:
  void configure(const Mode& mode, const SimulatorOptions& options, SolverCounters* counters);

  /// Starts a segment at (t0, x0); `dx0` is f(t0, x0), used to estimate each guard's motion.
  void arm(double t0, VecRef x0, VecRef dx0);

  /// Writes the (masked, scaled) guard values at (t, x) into `out`. Returns false when a
  /// guard is not finite; `error()` then says which.
  bool evaluate(double t, VecRef x, double* out);

  /// True when guard i changed sign from `before` to `after` in its allowed direction.
  [[nodiscard]] bool crossed(int i, double before, double after) const;

  /// True once guard i has been seen farther than `rearm_tolerance` from zero since the
  /// segment began (or since `forget_band(i)`). A guard that fires again without this is an
  /// unresolved event: the motion between events is below the tolerance (Zeno, grazing).
  [[nodiscard]] bool left_band(int i) const { return states_[static_cast<size_t>(i)].left_band; }
  /// Clears `left_band` for guard i (after a pass-through event of that guard).
  void forget_band(int i) { states_[static_cast<size_t>(i)].left_band = false; }

  [[nodiscard]] int size() const { return static_cast<int>(states_.size()); }
  [[nodiscard]] const Mode& mode() const { return *mode_; }
  [[nodiscard]] const std::string& error() const { return error_; }
  /// CVODE's convention for the guard's direction: +1 rising, −1 falling, 0 either.
  [[nodiscard]] int cvode_direction(int i) const;

 private:
  struct State {
    bool masked = false;        ///< measured from g(t0) (else: true value from the start)
    double sign = 1.0;          ///< s, the sign of the initial motion
    double offset = 0.0;        ///< g(t0)
    bool true_started = false;  ///< reports g itself from true_time on
    double true_time = 0.0;
    bool left_band = false;
  };
  [[nodiscard]] double phased_value(State& st, double t, double g) const;
  [[nodiscard]] double motion_rate(int i, double t0, VecRef x0, VecRef dx0, double g0);

  const Mode* mode_ = nullptr;
  double rearm_tolerance_ = 1e-9;
  double t0_ = 0.0;
  SolverCounters* counters_ = nullptr;
  std::vector<State> states_;
  Vector scratch_;
  std::string error_;
};

}  // namespace stride::hybrid::detail
