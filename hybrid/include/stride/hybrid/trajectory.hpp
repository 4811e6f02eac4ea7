#pragma once
/// \file trajectory.hpp
/// The output of a hybrid simulation: mode segments with dense output and an event log.

#include <string>
#include <vector>

#include "stride/hybrid/guard.hpp"
#include "stride/hybrid/types.hpp"

namespace stride::hybrid {

/// The interpolant of one integrator step: x(t) = Σ_k coefficients.col(k) · (t − t_ref)^k for
/// t in [t_begin, t_end]. CVODE steps store the Nordsieck polynomial of the step (exactly
/// CVODE's own dense output); odeint steps store the quartic through five points of the
/// stepper's continuous extension (which it reproduces: both extensions have degree ≤ 4).
struct StepPolynomial {
  double t_begin = 0.0;
  double t_end = 0.0;
  double t_ref = 0.0;
  Matrix coefficients;  // n × (degree + 1)

  /// Evaluates the polynomial at t (no range check).
  void evaluate(double t, VecOut x) const;
};

/// A stretch of continuous flow in one mode, from one event (or t0) to the next.
struct Segment {
  int mode = 0;
  double t_begin = 0.0;
  double t_end = 0.0;
  Vector x_begin;
  Vector x_end;
  std::vector<StepPolynomial> steps;  ///< empty when dense output was not recorded

  /// State at t ∈ [t_begin, t_end] from the dense output (or a linear blend of the end
  /// points when none was recorded). \throws std::invalid_argument outside the segment.
  [[nodiscard]] Vector sample(double t) const;
};

/// One discrete transition.
struct EventRecord {
  double time = 0.0;
  int mode_before = 0;
  int mode_after = 0;
  int guard = 0;  ///< index, in mode_before, of the guard taken
  std::string guard_name;
  /// The sign change of the guard taken, as observed: kRising (g went from negative to
  /// positive) or kFalling — for a kEither guard the way it actually crossed. For a constraint
  /// guard fired at the start of a segment (Guard::constraint), the guard's own direction.
  Crossing direction = Crossing::kRising;
  std::vector<int> crossing_guards;  ///< every guard that crossed at this event, taken first
  Vector state_before;               ///< x⁻ at the located root (just past the crossing)
  Vector state_after;                ///< x⁺ = R(t, x⁻)
  bool terminal = false;
};

/// Segments and events of one run, in time order.
class HybridTrajectory {
 public:
  std::vector<Segment> segments;
  std::vector<EventRecord> events;

  /// State at time t. At an event time the post-event state is returned (the later segment).
  /// \throws std::invalid_argument when t is outside the simulated interval.
  [[nodiscard]] Vector sample(double t) const;
  /// Index of the segment that holds t (the later one at an event time).
  [[nodiscard]] int segment_at(double t) const;
  [[nodiscard]] double t_begin() const;
  [[nodiscard]] double t_end() const;
};

}  // namespace stride::hybrid
