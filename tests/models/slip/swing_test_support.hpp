#pragma once
// Shared checks of the swing-leg models' tests (vslip_feet_test.cpp, vslip_knees_test.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "stride/hybrid/simulator.hpp"

namespace stride::models::slip::testing {

/// Closed-form solution of ḧ + a ḣ + b h = 0 with h(0) = h0, ḣ(0) = hd0 at time t (over- or
/// underdamped; a² ≠ 4b), the error dynamics the swing-leg controllers impose.
inline double second_order_solution(double h0, double hd0, double a, double b, double t) {
  const double s = -a / 2, disc = a * a / 4 - b;
  if (disc > 0) {
    const double r1 = s + std::sqrt(disc), r2 = s - std::sqrt(disc);
    const double c1 = (hd0 - r2 * h0) / (r1 - r2);
    return c1 * std::exp(r1 * t) + (h0 - c1) * std::exp(r2 * t);
  }
  const double w = std::sqrt(-disc);
  return std::exp(s * t) * (h0 * std::cos(w * t) + (hd0 - s * h0) / w * std::sin(w * t));
}

/// Pre-event states of every "lift_off" event of a run.
inline std::vector<Eigen::VectorXd> lift_off_states(const hybrid::SimulationResult& r) {
  std::vector<Eigen::VectorXd> out;
  for (const auto& e : r.trajectory.events)
    if (e.guard_name == "lift_off") out.push_back(e.state_before);
  return out;
}

/// From the perturbed start `x0` the closed loop settles: the step-to-step change of the lift-off
/// state shrinks by more than 1000 within 14 s, the last lift-off state is the unperturbed run's
/// (from `nominal_start`) to 1e-6, and so are h1 and h2 there. `errors(mode, x)` returns the
/// model's error functions (h1, h2, ...).
template <typename Errors>
void expect_settles_on_the_nominal_gait(const hybrid::HybridSystem& sys, const Eigen::VectorXd& x0,
                                        const Eigen::VectorXd& nominal_start, Errors errors,
                                        const char* label) {
  hybrid::Simulator sim(sys);
  const auto lift = lift_off_states(sim.run("single_support", 0.0, x0, 14.0));
  ASSERT_GE(lift.size(), 12u);
  const double first = (lift[1] - lift[0]).head(4).norm();
  const double last = (lift.back() - lift[lift.size() - 2]).head(4).norm();
  EXPECT_LT(last, 1e-3 * first);
  const auto e_start = errors("single_support", x0);
  const auto e_end = errors("double_support_band", lift.back());
  // Same gait as the unperturbed start: the lift-off states (in the shifted frame) coincide.
  const auto nominal = lift_off_states(sim.run("single_support", 0.0, nominal_start, 14.0));
  ASSERT_FALSE(nominal.empty());
  ASSERT_EQ(nominal.back().size(), lift.back().size());
  EXPECT_LT((lift.back() - nominal.back()).head(4).cwiseAbs().maxCoeff(), 1e-6);
  const auto e_nominal = errors("double_support_band", nominal.back());
  EXPECT_NEAR(e_end[0], e_nominal[0], 1e-6);
  EXPECT_NEAR(e_end[1], e_nominal[1], 1e-6);
  std::printf("%s: |h1| %.2e -> %.2e, h2 at lift-off %.3e m/s, step change %.2e -> %.2e\n", label,
              std::abs(e_start[0]), std::abs(e_end[0]), e_end[1], first, last);
}

/// The guard gradients and reset Jacobians (used by the saltation matrices) against central
/// differences of the guard and reset functions at every event of a 2.5 s run from `x0` in
/// single support; at least 4 events are checked.
inline void expect_event_derivatives_match_differences(const hybrid::HybridSystem& sys,
                                                       const Eigen::VectorXd& x0) {
  hybrid::Simulator sim(sys);
  const hybrid::SimulationResult r = sim.run("single_support", 0.0, x0, 2.5);
  int checked = 0;
  for (const auto& e : r.trajectory.events) {
    const hybrid::Guard& g = sys.mode(e.mode_before).guards[static_cast<size_t>(e.guard)];
    const Eigen::VectorXd& x = e.state_before;
    const Eigen::Index n = x.size();
    Eigen::VectorXd grad = Eigen::VectorXd::Zero(n);
    g.gradient(e.time, x, grad);
    const double h = 1e-6;
    for (Eigen::Index i = 0; i < n; ++i) {
      Eigen::VectorXd xp = x, xm = x;
      xp[i] += h;
      xm[i] -= h;
      EXPECT_NEAR(grad[i], (g.function(e.time, xp) - g.function(e.time, xm)) / (2 * h), 1e-6)
          << g.name << " entry " << i;
      if (g.reset) {
        const Eigen::Index m = g.reset(e.time, x).size();
        Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(m, n);
        g.reset_jacobian(e.time, x, jac);
        const Eigen::VectorXd col = (g.reset(e.time, xp) - g.reset(e.time, xm)) / (2 * h);
        EXPECT_LT((jac.col(i) - col).cwiseAbs().maxCoeff(), 1e-5 * std::max(1.0, col.cwiseAbs().maxCoeff()))
            << g.name << " column " << i;
      }
    }
    ++checked;
  }
  EXPECT_GE(checked, 4);
}

}  // namespace stride::models::slip::testing
