// Natural-parameter continuation (issue #3): the rimless wheel's gait family in slope against
// its closed form, and the three ways a multiplier leaves the unit circle on systems whose
// multipliers are known exactly.
#include "stride/analysis/continuation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>

#include "stride/models/classic/rimless_wheel.hpp"

namespace stride::testing {
namespace {

using analysis::Bifurcation;
using hybrid::Matrix;
using hybrid::VecOut;
using hybrid::VecRef;
using hybrid::Vector;

analysis::PoincareOptions tight() {
  analysis::PoincareOptions o;
  o.simulator.rtol = 1e-12;
  o.simulator.atol = 1e-13;
  return o;
}

TEST(Continuation, RimlessWheelGaitFamilyInSlope) {
  auto family = [](double slope) {
    models::RimlessWheelParams p;
    p.slope = slope;
    return std::make_shared<const hybrid::HybridSystem>(models::make_rimless_wheel(p));
  };
  analysis::ContinuationOptions c;
  // Below γ ≈ 0.075 the fixed point would need more speed than it has to vault over the
  // top after the impact (the gait does not exist); the family starts above that.
  c.start = 0.08;
  c.stop = 0.2;
  c.steps = 5;
  auto po = tight();
  po.failure_guards = {"roll_back"};
  models::RimlessWheelParams p0;
  p0.slope = c.start;
  const Vector guess{{p0.slope + p0.half_angle(), 1.7}};
  const auto r = analysis::continue_orbit(family, analysis::Section::event("stance", "impact"), po, guess, c);
  ASSERT_TRUE(r.completed) << r.reason;
  ASSERT_EQ(r.points.size(), 6u);
  for (const auto& pt : r.points) {
    models::RimlessWheelParams p;
    p.slope = pt.parameter;
    EXPECT_NEAR(pt.orbit.state[1], models::rimless_wheel_fixed_point(p), 1e-9) << pt.parameter;
    EXPECT_NEAR(pt.orbit.state[0], p.slope + p.half_angle(), 1e-12);
    EXPECT_NEAR(pt.orbit.floquet.multipliers[0].real(), models::rimless_wheel_multiplier(p), 1e-9);
    EXPECT_EQ(pt.bifurcation, Bifurcation::kNone);
  }
}

// A ball whose rebound is affine in the impact speed (fixed point s0, multiplier λ), carrying
// a decoupled oscillator (q, p) with damping ζ: chart multipliers {λ, exp((−ζω ± iω_d) T)}.
std::shared_ptr<const hybrid::HybridSystem> ball_with_oscillator(double lambda, double zeta) {
  constexpr double s0 = 2.0;
  constexpr double w = 3.0;
  hybrid::Mode m;
  m.name = "flight";
  m.dimension = 4;
  m.flow.rhs = [zeta](double, VecRef x, VecOut dx) {
    dx << x[1], -9.81, x[3], -w * w * x[2] - 2 * zeta * w * x[3];
  };
  hybrid::Guard g;
  g.name = "impact";
  g.direction = hybrid::Crossing::kFalling;
  g.function = [](double, VecRef x) { return x[0]; };
  g.reset = [lambda](double, VecRef x) {
    Vector y = x;
    y[1] = s0 + lambda * (-x[1] - s0);
    return y;
  };
  m.guards = {g};
  return std::make_shared<const hybrid::HybridSystem>(hybrid::HybridSystem({m}));
}

analysis::ContinuationResult run(double l0, double l1, double z0, double z1, bool vary_lambda) {
  auto family = [=](double p) {
    return vary_lambda ? ball_with_oscillator(p, z0) : ball_with_oscillator(l0, p);
  };
  analysis::ContinuationOptions c;
  c.start = vary_lambda ? l0 : z0;
  c.stop = vary_lambda ? l1 : z1;
  c.steps = 4;
  return analysis::continue_orbit(family, analysis::Section::event("flight", "impact"), tight(),
                                  Vector{{0.0, -2.2, 0.0, 0.0}}, c);
}

int first_flag(const analysis::ContinuationResult& r, Bifurcation b) {
  for (size_t i = 0; i < r.points.size(); ++i) {
    if (r.points[i].bifurcation == b) return static_cast<int>(i);
  }
  return -1;
}

TEST(Continuation, FlagsPeriodDoublingAtMinusOne) {
  const auto r = run(-0.7, -1.5, 0.5, 0.5, true);  // λ = −0.7, −0.9, −1.1, −1.3, −1.5
  ASSERT_TRUE(r.completed) << r.reason;
  const int i = first_flag(r, Bifurcation::kPeriodDoubling);
  ASSERT_EQ(i, 2);
  EXPECT_NEAR(r.points[1].parameter, -0.9, 1e-12);
  EXPECT_GT(r.points[static_cast<size_t>(i)].orbit.floquet.spectral_radius, 1.0);
  EXPECT_NEAR(r.points[0].orbit.floquet.spectral_radius, 0.7, 1e-6);
}

TEST(Continuation, FlagsFoldAtPlusOne) {
  const auto r2 = run(0.55, 1.35, 0.5, 0.5, true);  // λ = 0.55, 0.75, 0.95, 1.15, 1.35
  ASSERT_TRUE(r2.completed) << r2.reason;
  EXPECT_EQ(first_flag(r2, Bifurcation::kFold), 3);
}

TEST(Continuation, FlagsNeimarkSackerWhenDampingChangesSign) {
  const auto r = run(0.5, 0.5, 0.15, -0.05, false);  // ζ = 0.15, 0.1, 0.05, 0, −0.05
  ASSERT_TRUE(r.completed) << r.reason;
  // At ζ = 0 the pair sits on the circle (|λ| = 1, not outside); it leaves at ζ < 0.
  EXPECT_EQ(first_flag(r, Bifurcation::kNeimarkSacker), 4);
  // The pair's modulus is exp(−ζ ω T) with T = 2 · 2 s0 / g... per period of the ball.
  const double period = r.points[0].orbit.period;
  EXPECT_NEAR(period, 2 * 2.0 / 9.81, 1e-10);
  const auto& m = r.points[0].orbit.floquet.multipliers;
  EXPECT_NEAR(std::abs(m[0]), std::max(0.5, std::exp(-0.15 * 3.0 * period)), 1e-6);
}

}  // namespace
}  // namespace stride::testing
