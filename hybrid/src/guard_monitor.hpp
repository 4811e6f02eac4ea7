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
/// At the start of every segment (`arm`), a guard within `rearm_tolerance` of zero that is
/// not already strictly on the side it is moving to is *masked*: it reports a constant of
/// the sign of its initial motion s = sign(ġ(t0)) until its true value has sign s (then it
/// is armed and reports its true value) or until it is more than `rearm_tolerance` on the
/// other side (a genuine crossing: armed, and the jump is located as the crossing). Masking
/// is keyed on the time it ended, so evaluations that go back in time during root finding see
/// the same values.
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

  [[nodiscard]] int size() const { return static_cast<int>(states_.size()); }
  [[nodiscard]] const Mode& mode() const { return *mode_; }
  [[nodiscard]] const std::string& error() const { return error_; }
  /// CVODE's convention for the guard's direction: +1 rising, −1 falling, 0 either.
  [[nodiscard]] int cvode_direction(int i) const;

 private:
  struct State {
    bool masked = false;
    bool armed = true;
    double sign = 1.0;
    double arm_time = 0.0;
  };
  [[nodiscard]] double motion_rate(int i, double t0, VecRef x0, VecRef dx0, double g0);

  const Mode* mode_ = nullptr;
  double rearm_tolerance_ = 1e-9;
  SolverCounters* counters_ = nullptr;
  std::vector<State> states_;
  Vector scratch_;
  std::string error_;
};

}  // namespace stride::hybrid::detail
