// Closed-form HZD Poincaré map (Bauer2016 eqs. (55)-(63)) on a synthetic zero dynamics with a
// closed-form potential: f_L1/f_θ = K sin θ/(1 + cos θ/2), so
//   V0(θ) = −2K ln((1 + cos θ/2)/(1 + cos θ⁺/2)).
#include "stride/models/control/hzd_closed_form.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace stride::models::control {
namespace {

constexpr double kGain = 40.0;
constexpr double kThetaPlus = 0.2;  // θ decreases over the step (Bauer2016 footnote 4)
constexpr double kThetaMinus = -0.3;

double integrand(double th) { return kGain * std::sin(th) / (1.0 + 0.5 * std::cos(th)); }
double exact_v0(double th) {
  return -2.0 * kGain * std::log((1.0 + 0.5 * std::cos(th)) / (1.0 + 0.5 * std::cos(kThetaPlus)));
}

double max_error(const ZeroDynamicsPotential& p) {
  double e = 0;
  for (Eigen::Index i = 0; i < p.theta.size(); ++i) e = std::max(e, std::abs(p.v0(i) - exact_v0(p.theta(i))));
  return e;
}

TEST(HzdClosedForm, TrapezoidalPotentialConvergesAtSecondOrder) {
  const ZeroDynamicsPotential p = zero_dynamics_potential(integrand, kThetaPlus, kThetaMinus);  // 401 points
  ASSERT_EQ(p.theta.size(), 401);
  EXPECT_EQ(p.theta(0), kThetaPlus);
  EXPECT_EQ(p.theta(400), kThetaMinus);
  EXPECT_EQ(p.v0(0), 0.0);
  EXPECT_GT(p.end(), 0.0);
  EXPECT_LT(p.minimum(), 0.0);
  const double e401 = max_error(p);
  EXPECT_LT(e401, 1e-5 * std::abs(p.end()));
  PotentialOptions coarse;
  coarse.n_theta = 201;
  const double e201 = max_error(zero_dynamics_potential(integrand, kThetaPlus, kThetaMinus, coarse));
  EXPECT_NEAR(e201 / e401, 4.0, 0.05);  // h² convergence
  // The sampled form gives the same numbers.
  Eigen::VectorXd g(p.theta.size());
  for (Eigen::Index i = 0; i < g.size(); ++i) g(i) = integrand(p.theta(i));
  EXPECT_LT((zero_dynamics_potential(p.theta, g).v0 - p.v0).cwiseAbs().maxCoeff(), 1e-13);
  // f_L1 and f_θ given separately.
  const ZeroDynamicsPotential split =
      zero_dynamics_potential([](double th) { return kGain * std::sin(th); },
                              [](double th) { return 1.0 + 0.5 * std::cos(th); }, kThetaPlus, kThetaMinus);
  EXPECT_LT((split.v0 - p.v0).cwiseAbs().maxCoeff(), 1e-13);
}

TEST(HzdClosedForm, AdaptivePotentialMatchesTheClosedForm) {
  PotentialOptions o;
  o.rule = QuadratureRule::kAdaptive;
  for (int n : {2, 11, 401}) {
    o.n_theta = n;
    const ZeroDynamicsPotential p = zero_dynamics_potential(integrand, kThetaPlus, kThetaMinus, o);
    EXPECT_TRUE(p.converged);
    EXPECT_LT(max_error(p), 1e-12) << n;
    EXPECT_LT(p.error_estimate, 1e-10);
  }
  // A sharply peaked integrand forces bisection.
  const auto peak = [](double th) { return 1.0 / (1e-4 + th * th); };
  o.n_theta = 3;
  const ZeroDynamicsPotential p = zero_dynamics_potential(peak, 1.0, -1.0, o);
  EXPECT_TRUE(p.converged);
  EXPECT_NEAR(p.end(), -2.0 * std::atan(1.0 / 1e-2) / 1e-2, 1e-9);
}

TEST(HzdClosedForm, FixedPointMultiplierAndMap) {
  PotentialOptions o;
  o.rule = QuadratureRule::kAdaptive;
  const ZeroDynamicsPotential p = zero_dynamics_potential(integrand, kThetaPlus, kThetaMinus, o);
  const double delta0 = 0.9;
  const double v0m = exact_v0(kThetaMinus);
  const double expected = -std::sqrt(2 * v0m / (1 - delta0 * delta0));  // eq. (60) by hand
  const auto star = hzd_fixed_point(delta0, p.end());
  ASSERT_TRUE(star.has_value());
  EXPECT_NEAR(*star, expected, 1e-12 * std::abs(expected));
  // P(L1*) = L1* (eq. (59)), and iterating the map converges to it.
  EXPECT_NEAR(*hzd_poincare_map(*star, delta0, p), *star, 1e-12);
  double l1 = 1.3 * *star;
  for (int k = 0; k < 400; ++k) l1 = *hzd_poincare_map(l1, delta0, p);
  EXPECT_NEAR(l1, *star, 1e-10);
  // |dP/dL1| at L1* = δ0² (eq. (61)) by central differences.
  const double h = 1e-6 * std::abs(*star);
  const double slope =
      (*hzd_poincare_map(*star + h, delta0, p) - *hzd_poincare_map(*star - h, delta0, p)) / (2 * h);
  EXPECT_NEAR(std::abs(slope), hzd_multiplier(delta0), 1e-8);
  EXPECT_DOUBLE_EQ(hzd_multiplier(delta0), 0.81);
  // No periodic orbit without net energy gain or with δ0 ≥ 1.
  EXPECT_FALSE(hzd_fixed_point(delta0, -1.0).has_value());
  EXPECT_FALSE(hzd_fixed_point(1.1, v0m).has_value());
  EXPECT_FALSE(hzd_fixed_point(1.0, v0m).has_value());
}

TEST(HzdClosedForm, UpperBasinBoundIsWhereTheStepStalls) {
  PotentialOptions o;
  o.rule = QuadratureRule::kAdaptive;
  o.n_theta = 2001;
  const ZeroDynamicsPotential p = zero_dynamics_potential(integrand, kThetaPlus, kThetaMinus, o);
  const double delta0 = 0.9;
  // The minimum of V0 is at θ = 0, where the integrand changes sign (a grid point here).
  const double v0_min_exact = exact_v0(0.0);
  EXPECT_NEAR(p.minimum(), v0_min_exact, 1e-6 * std::abs(v0_min_exact));
  const double l1_max = hzd_l1_max(delta0, p.minimum());
  EXPECT_NEAR(l1_max, -std::sqrt(-2 * v0_min_exact) / delta0, 1e-6);  // eq. (63) by hand
  // L1⁻ slightly below L1^max completes the step, slightly above it stalls (L1(θ) of eq. (55) hits 0).
  EXPECT_TRUE(hzd_poincare_map(l1_max * (1 + 1e-9), delta0, p).has_value());
  EXPECT_FALSE(hzd_poincare_map(l1_max * (1 - 1e-9), delta0, p).has_value());
  EXPECT_FALSE(hzd_poincare_map(0.0, delta0, p).has_value());

  const HzdClosedForm c = analyze_hzd_closed_form(delta0, p);
  EXPECT_TRUE(c.feasible);
  EXPECT_DOUBLE_EQ(c.multiplier, 0.81);
  EXPECT_DOUBLE_EQ(c.l1_max, l1_max);
  ASSERT_TRUE(c.l1_star.has_value());
  EXPECT_LT(*c.l1_star, c.l1_max);
  // A lossy impact with little energy input puts the fixed point above L1^max: infeasible.
  EXPECT_FALSE(analyze_hzd_closed_form(0.2, p).feasible);
  EXPECT_FALSE(analyze_hzd_closed_form(1.2, p).feasible);
}

TEST(HzdClosedForm, RelativeBasinSize) {
  // eq. (62) with the sign of Bauer2016 Sec. 5 (positive for L1* < 0).
  EXPECT_DOUBLE_EQ(hzd_basin_relative_size(-1.0, -3.0, -2.0), 1.0);
  EXPECT_DOUBLE_EQ(hzd_basin_relative_size(-1.5, -3.2, -2.0), 0.85);
  EXPECT_THROW(hzd_basin_relative_size(-1.0, -3.0, 0.0), std::invalid_argument);
}

TEST(HzdClosedForm, Validation) {
  PotentialOptions o;
  o.n_theta = 1;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = {};
  o.absolute_tolerance = 0;
  o.relative_tolerance = 0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = {};
  o.max_depth = -1;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  EXPECT_THROW(zero_dynamics_potential(integrand, 0.1, 0.1), std::invalid_argument);
  EXPECT_THROW(zero_dynamics_potential(ScalarFunction{}, 0.1, 0.2), std::invalid_argument);
  EXPECT_THROW(zero_dynamics_potential(Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(2)),
               std::invalid_argument);
  EXPECT_THROW(zero_dynamics_potential(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1)),
               std::invalid_argument);
  EXPECT_THROW(hzd_l1_max(0.0, -1.0), std::invalid_argument);
  EXPECT_THROW(hzd_l1_max(0.9, 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace stride::models::control
