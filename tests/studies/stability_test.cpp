// The stability pipeline of studies/stability.hpp on the rimless wheel, against its closed forms:
// fixed point ω⁻* = sqrt(4 (g/l) sin α sin γ) / sin(2α), multiplier cos²(2α), and the basin's
// lower end along ω⁻ where the wheel just gets over the top after an impact.
#include "stride/studies/stability.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "stride/models/classic/rimless_wheel.hpp"

namespace {

using namespace stride;

TEST(StabilityPipeline, RimlessWheelMatchesClosedForms) {
  models::RimlessWheelParams p;
  auto sys = std::make_shared<const hybrid::HybridSystem>(models::make_rimless_wheel(p));
  studies::StabilityOptions o;
  o.poincare.simulator.rtol = 1e-12;
  o.poincare.simulator.atol = 1e-12;
  o.poincare.failure_guards = {"roll_back"};
  analysis::BasinOptions bo;
  bo.axes = {0};
  const double w_star = models::rimless_wheel_fixed_point(p);
  bo.lower = {0.2 * w_star};
  bo.upper = {2.0 * w_star};
  bo.resolution = {181};
  bo.max_steps = 100;
  bo.tolerance = 1e-6;
  bo.threads = 2;
  o.basin = bo;
  const double theta_minus = p.slope + p.half_angle();
  const auto r = studies::analyse_stability(sys, analysis::Section::event("stance", "impact"),
                                            hybrid::Vector{{theta_minus, 1.9}}, o);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_NEAR(r.orbit.state[1], w_star, 1e-9 * w_star);
  const double mult = models::rimless_wheel_multiplier(p);
  ASSERT_EQ(r.monodromy_variational.rows(), 1);
  EXPECT_NEAR(r.monodromy_variational(0, 0), mult, 1e-9);
  EXPECT_NEAR(r.monodromy_finite_differences(0, 0), mult, 1e-6);
  ASSERT_TRUE(r.basin.has_value()) << r.basin_error;
  ASSERT_TRUE(r.basin->extent.valid);
  // The closed-form lower end lies between the first converged grid sample and the one before.
  const double lo = models::rimless_wheel_basin_lower_speed(p);
  const double step = (bo.upper[0] - bo.lower[0]) / 180.0;
  EXPECT_LE(r.basin->extent.lo, lo + step);
  EXPECT_GE(r.basin->extent.lo, lo - 1e-12);
}

TEST(StabilityPipeline, NewtonFailureIsReportedNotThrown) {
  models::RimlessWheelParams p;
  auto sys = std::make_shared<const hybrid::HybridSystem>(models::make_rimless_wheel(p));
  studies::StabilityOptions o;
  o.poincare.failure_guards = {"roll_back"};
  // Too slow to get over the top: every map evaluation falls back.
  const auto r = studies::analyse_stability(sys, analysis::Section::event("stance", "impact"),
                                            hybrid::Vector{{p.slope + p.half_angle(), 0.3}}, o);
  EXPECT_FALSE(r.ok());
  EXPECT_FALSE(r.error.empty());
}

}  // namespace
