#include "guard_monitor.hpp"

#include <cmath>
#include <sstream>

namespace stride::hybrid::detail {
namespace {

double sign_of(double v) { return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0); }

/// Keeps the sign, lifts magnitudes below kTinyGuard to kTinyGuard (exact zero stays zero).
double underflow_safe(double g) {
  if (g == 0.0 || std::abs(g) >= kTinyGuard) return g;
  return g > 0.0 ? kTinyGuard : -kTinyGuard;
}

}  // namespace

void GuardMonitor::configure(const Mode& mode, const SimulatorOptions& options, SolverCounters* counters) {
  mode_ = &mode;
  rearm_tolerance_ = options.rearm_tolerance;
  counters_ = counters;
  states_.assign(mode.guards.size(), State{});
  scratch_.resize(mode.dimension);
  error_.clear();
}

double GuardMonitor::motion_rate(int i, double t0, VecRef x0, VecRef dx0, double g0) {
  const Guard& guard = mode_->guards[static_cast<size_t>(i)];
  if (guard.gradient) {
    scratch_.setZero();
    guard.gradient(t0, x0, scratch_);
    double rate = scratch_.dot(dx0);
    if (guard.time_derivative) rate += guard.time_derivative(t0, x0);
    return rate;
  }
  // Forward difference along the flow: ġ ≈ (g(t0 + h, x0 + h f) − g(t0, x0)) / h.
  const double h = 1e-7 * std::max(1.0, std::abs(t0)) / std::max(1.0, dx0.lpNorm<Eigen::Infinity>());
  scratch_ = x0 + h * dx0;
  return (guard.function(t0 + h, scratch_) - g0) / h;
}

void GuardMonitor::arm(double t0, VecRef x0, VecRef dx0) {
  error_.clear();
  t0_ = t0;
  for (int i = 0; i < size(); ++i) {
    const Guard& guard = mode_->guards[static_cast<size_t>(i)];
    State& st = states_[static_cast<size_t>(i)];
    st = State{};
    const double g0 = guard.function(t0, x0);
    st.left_band = !std::isfinite(g0) || std::abs(g0) > rearm_tolerance_;
    if (st.left_band) continue;  // armed
    double s = sign_of(motion_rate(i, t0, x0, dx0, g0));
    if (!std::isfinite(s) || s == 0.0) {
      // No first-order motion: assume the side a crossing in the guard's direction leaves.
      s = guard.direction == Crossing::kRising ? -1.0 : 1.0;
    }
    if (g0 != 0.0 && sign_of(g0) == s) continue;  // already strictly where it is heading
    st.masked = true;
    st.sign = s;
    st.offset = g0;
  }
}

bool GuardMonitor::evaluate(double t, VecRef x, double* out) {
  if (counters_ != nullptr) ++counters_->guard_evaluations;
  for (int i = 0; i < size(); ++i) {
    const Guard& guard = mode_->guards[static_cast<size_t>(i)];
    const double g = guard.function(t, x);
    if (!std::isfinite(g)) {
      std::ostringstream msg;
      msg << "guard '" << guard.name << "' of mode '" << mode_->name << "' returned " << g << " at t = " << t;
      error_ = msg.str();
      return false;
    }
    State& st = states_[static_cast<size_t>(i)];
    if (std::abs(g) > rearm_tolerance_) st.left_band = true;
    const double value = st.masked ? phased_value(st, t, g) : g;
    out[i] = underflow_safe(value);
  }
  return true;
}

double GuardMonitor::phased_value(State& st, double t, double g) const {
  if (t <= t0_) return st.sign * kTinyGuard;
  if (!st.true_started && g != 0.0 && sign_of(g) == st.sign) {
    st.true_started = true;
    st.true_time = t;
  }
  if (st.true_started && t >= st.true_time) return g;
  return g - st.offset;
}

bool GuardMonitor::crossed(int i, double before, double after) const {
  switch (mode_->guards[static_cast<size_t>(i)].direction) {
    case Crossing::kRising:
      return before < 0.0 && after >= 0.0;
    case Crossing::kFalling:
      return before > 0.0 && after <= 0.0;
    case Crossing::kEither:
      return (before < 0.0 && after >= 0.0) || (before > 0.0 && after <= 0.0);
  }
  return false;
}

int GuardMonitor::cvode_direction(int i) const {
  switch (mode_->guards[static_cast<size_t>(i)].direction) {
    case Crossing::kRising:
      return 1;
    case Crossing::kFalling:
      return -1;
    case Crossing::kEither:
      return 0;
  }
  return 0;
}

}  // namespace stride::hybrid::detail
