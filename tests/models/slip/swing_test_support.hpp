#pragma once
// Shared checks of the swing-leg models' tests (vslip_feet_test.cpp, vslip_knees_test.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "stride/hybrid/simulator.hpp"

namespace stride::models::slip::testing {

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

}  // namespace stride::models::slip::testing
