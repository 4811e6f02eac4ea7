// The adaptive rule of zero_dynamics_potential (Bauer2016 eq. (56)): Boost.Math's Gauss-Kronrod
// 7-15 panel under our bisection driver, against integrals known in closed form; the tolerance and
// max_depth semantics of PotentialOptions (absolute target per panel halved per level, relative
// target per panel, `converged` false when max_depth ends the bisection).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "stride/models/control/hzd_closed_form.hpp"

namespace stride::models::control {
namespace {

PotentialOptions adaptive(double abs_tol, double rel_tol, int max_depth, int n_theta) {
  PotentialOptions o;
  o.rule = QuadratureRule::kAdaptive;
  o.absolute_tolerance = abs_tol;
  o.relative_tolerance = rel_tol;
  o.max_depth = max_depth;
  o.n_theta = n_theta;
  return o;
}

// ∫_{θ⁺}^{θ} cos = sin θ − sin θ⁺ on every sample, to the requested 1e-13, with θ decreasing.
TEST(HzdAdaptiveQuadrature, SmoothIntegrandToItsTolerance) {
  const double theta_plus = 0.7, theta_minus = -1.1;
  const ZeroDynamicsPotential p = zero_dynamics_potential([](double th) { return std::cos(th); }, theta_plus,
                                                          theta_minus, adaptive(1e-13, 1e-13, 30, 7));
  EXPECT_TRUE(p.converged);
  for (Eigen::Index i = 0; i < p.theta.size(); ++i)
    EXPECT_NEAR(p.v0(i), std::sin(p.theta(i)) - std::sin(theta_plus), 1e-13) << i;
  EXPECT_LE(p.error_estimate, 1e-13);
}

// K15 integrates θ²⁰ exactly, G7 does not (degree ≤ 13): with max_depth 0 the single panel is not
// accepted, `converged` says so, and the value is still the Kronrod one (exact to rounding).
TEST(HzdAdaptiveQuadrature, MaxDepthZeroIsOnePanelAndReportsIt) {
  const auto f = [](double th) { return std::pow(th, 20); };
  const ZeroDynamicsPotential once = zero_dynamics_potential(f, 1.0, 0.0, adaptive(1e-14, 1e-14, 0, 2));
  EXPECT_FALSE(once.converged);
  EXPECT_GT(once.error_estimate, 1e-10);
  EXPECT_NEAR(once.end(), -1.0 / 21.0, 1e-15);
  const ZeroDynamicsPotential deep = zero_dynamics_potential(f, 1.0, 0.0, adaptive(1e-14, 1e-14, 30, 2));
  EXPECT_TRUE(deep.converged);
  EXPECT_NEAR(deep.end(), -1.0 / 21.0, 1e-15);
}

// A Lorentzian peak of width 1e-3 forces deep bisection: ∫_{-1}^{1} dθ/(w² + θ²) = 2 atan(1/w)/w.
// The absolute target is met (the error estimate bounds the true error) at 1e-6 and at 1e-11.
TEST(HzdAdaptiveQuadrature, PeakedIntegrandMeetsTheAbsoluteTarget) {
  constexpr double w = 1e-3;
  const auto f = [](double th) { return 1.0 / (w * w + th * th); };
  const double exact = 2.0 * std::atan(1.0 / w) / w;  // ≈ 3.14e3
  for (double tol : {1e-6, 1e-11}) {
    const ZeroDynamicsPotential p = zero_dynamics_potential(f, -1.0, 1.0, adaptive(tol, 0.0, 40, 2));
    EXPECT_TRUE(p.converged) << tol;
    EXPECT_NEAR(p.end(), exact, tol) << tol;
    EXPECT_LE(p.error_estimate, tol) << tol;
  }
  // A relative target alone: 1e-12 of the integral.
  const ZeroDynamicsPotential r = zero_dynamics_potential(f, -1.0, 1.0, adaptive(0.0, 1e-12, 40, 2));
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.end(), exact, 1e-12 * exact);
  // Too shallow a bisection is reported, not hidden.
  EXPECT_FALSE(zero_dynamics_potential(f, -1.0, 1.0, adaptive(1e-11, 0.0, 4, 2)).converged);
}

}  // namespace
}  // namespace stride::models::control
