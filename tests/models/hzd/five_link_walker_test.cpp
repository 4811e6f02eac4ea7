// The 5-link walker under input-output linearizing control (Bauer2016 eqs. (44)-(47)) and its
// hybrid zero dynamics computed two ways: the closed form (eqs. (53)-(63)) against the full
// 10-state closed loop (Poincaré map at impact, both monodromy methods), for both robots.
#include "stride/models/hzd/five_link_walker.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <memory>

#include "stride/analysis/periodic_orbit.hpp"
#include "stride/analysis/poincare.hpp"
#include "stride/hybrid/simulator.hpp"
#include "stride/models/hzd/test_gait.hpp"

namespace stride::models::hzd {
namespace {

using multibody::FiveLinkBiped;
using multibody::FiveLinkBipedParams;

std::shared_ptr<const FiveLinkBiped> make_biped(bool rabbit) {
  return std::make_shared<const FiveLinkBiped>(rabbit ? FiveLinkBipedParams::rabbit()
                                                      : FiveLinkBipedParams{});
}

control::PotentialOptions adaptive() {
  control::PotentialOptions po;
  po.rule = control::QuadratureRule::kAdaptive;
  return po;
}

analysis::PoincareOptions map_options() {
  analysis::PoincareOptions options;
  options.simulator.rtol = 1e-11;
  options.simulator.atol = 1e-12;
  options.max_time = 3.0;
  options.failure_guards = {"hip_low", "scuff", "stance_unilateral", "stance_friction", "reverse"};
  return options;
}

// In Bauer2016 coordinates the leg swap is exactly the permutation R of eq. (17).
TEST(HzdWalker, LegSwapIsAPermutationInBauerCoordinates) {
  Eigen::Matrix<double, 5, 5> r = Eigen::Matrix<double, 5, 5>::Zero();
  r(0, 1) = r(1, 0) = r(2, 3) = r(3, 2) = r(4, 4) = 1.0;
  EXPECT_LT((bauer_relabel_matrix() - r).norm(), 1e-14);
}

// The PD error dynamics of eq. (47) hold exactly along the full closed loop: from a start off
// the zero-dynamics manifold, every output follows the critically damped solution
// y(t) = (y0 + (ẏ0 + ω y0) t) e^{−ωt} (ω = 20 rad/s, ζ = 1) until the impact.
TEST(HzdWalker, OutputsFollowTheDesignedLinearErrorDynamics) {
  auto biped = make_biped(false);
  const FiveLinkWalker walker(biped, make_test_gait(*biped, TestGaitSpec{}));
  Eigen::VectorXd x0 = walker.surface_state(0.15, -80.0);
  x0(1) += 0.03;  // stance knee
  x0(3) -= 0.05;  // swing thigh
  x0(6) += 0.4;   // a joint velocity
  x0(9) -= 0.3;
  Eigen::VectorXd y0(4), yd0(4), y(4), yd(4);
  walker.outputs(x0, y0, yd0);
  ASSERT_GT(y0.norm(), 1e-2);
  hybrid::SimulatorOptions so;
  so.rtol = 1e-11;
  so.atol = 1e-12;
  hybrid::Simulator sim(walker.system(), so);
  const auto run = sim.run("stance", 0.0, x0, 0.15);
  ASSERT_EQ(run.trajectory.events.size(), 0u) << "the test window must end before the impact";
  const double omega = 20.0;
  for (double t : {0.02, 0.05, 0.1, 0.15}) {
    walker.outputs(run.trajectory.sample(t), y, yd);
    const Eigen::VectorXd expected = (y0 + (yd0 + omega * y0) * t) * std::exp(-omega * t);
    EXPECT_LT((y - expected).cwiseAbs().maxCoeff(), 1e-8) << "t = " << t;
  }
}

// Controller misuse: wrong sizes and degenerate phases are rejected with messages.
TEST(HzdWalker, RejectsInvalidInput) {
  auto biped = make_biped(false);
  HzdGait bad = make_test_gait(*biped, TestGaitSpec{});
  bad.alpha = bad.alpha.topRows(3);
  EXPECT_THROW(FiveLinkWalker(biped, bad), std::invalid_argument);
  EXPECT_THROW(FiveLinkWalker(nullptr, make_test_gait(*biped, TestGaitSpec{})), std::invalid_argument);
  const FiveLinkWalker walker(biped, make_test_gait(*biped, TestGaitSpec{}));
  Eigen::VectorXd dx(10), u(4);
  EXPECT_THROW(walker.flow(Eigen::VectorXd::Zero(9), dx, u), std::invalid_argument);
  TestGaitSpec spec;
  spec.degree = 2;
  EXPECT_THROW(make_test_gait(*biped, spec), std::invalid_argument);
  EXPECT_THROW(control::PdGains::second_order(4, -1.0), std::invalid_argument);
}

// The touchdown is the impact only with the swing foot ahead of the hip; behind it (mid-swing
// scuffing) the "scuff" failure guard takes it. Checked on the guard values at the two ends of
// a step, where the foot is on the ground: behind the hip at θ⁺, ahead at θ⁻.
TEST(HzdWalker, ImpactNeedsTheFootAheadOfTheHip) {
  auto biped = make_biped(false);
  const FiveLinkWalker walker(biped, make_test_gait(*biped, TestGaitSpec{}));
  const auto& mode = walker.system()->mode(0);
  const auto& impact = mode.guards[static_cast<std::size_t>(walker.system()->guard_index(0, kImpactGuard))];
  const auto& scuff = mode.guards[static_cast<std::size_t>(walker.system()->guard_index(0, "scuff"))];
  auto ws = biped->stance().make_workspace();
  const Eigen::VectorXd start = walker.surface_state(walker.gait().theta_plus, -50.0);
  const Eigen::VectorXd end = walker.surface_state(walker.gait().theta_minus, -50.0);
  const double behind = biped->hip(start.head(5), ws).x() - biped->swing_foot(start.head(5), ws).x();
  ASSERT_GT(behind, 0.1);
  EXPECT_NEAR(impact.function(0.0, start), behind, 1e-9);  // r2y = 0 there
  EXPECT_NEAR(scuff.function(0.0, start), 0.0, 1e-9);
  const double ahead = biped->swing_foot(end.head(5), ws).x() - biped->hip(end.head(5), ws).x();
  ASSERT_GT(ahead, 0.1);
  EXPECT_NEAR(impact.function(0.0, end), 0.0, 1e-9);
  EXPECT_NEAR(scuff.function(0.0, end), ahead, 1e-9);
}

class HzdRobots : public ::testing::TestWithParam<bool> {};

// Impact invariance (Bauer2016 eqs. (41)-(42)): a state on the manifold at θ⁻ lands on it at θ⁺
// (y = ẏ = 0 after the impact), and L1⁺ = δ0 L1⁻ (eq. (58)) for any L1⁻.
TEST_P(HzdRobots, ImpactMapsTheManifoldIntoItself) {
  auto biped = make_biped(GetParam());
  const FiveLinkWalker walker(biped, make_test_gait(*biped, TestGaitSpec{}));
  const double delta0 = walker.delta0();
  EXPECT_GT(delta0, 0.0);
  EXPECT_LT(delta0, 1.0);
  const auto& impact = walker.system()->mode(0).guards.front();
  for (double l1 : {-20.0, -60.0}) {
    const Eigen::VectorXd xm = walker.surface_state(walker.gait().theta_minus, l1);
    EXPECT_NEAR(impact.function(0.0, xm), 0.0, 1e-12) << "both feet on the ground at θ⁻ (eq. (21))";
    const Eigen::VectorXd xp = impact.reset(0.0, xm);
    Eigen::VectorXd y(4), yd(4);
    walker.outputs(xp, y, yd);
    EXPECT_LT(y.cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT(yd.cwiseAbs().maxCoeff(), 1e-10 * std::abs(l1));
    EXPECT_NEAR(walker.theta(xp), walker.gait().theta_plus, 1e-12);
    EXPECT_NEAR(walker.angular_momentum(xp), delta0 * l1, 1e-10 * std::abs(l1));
  }
}

// One step of the full model started on the manifold stays on it, and L1 at the next impact is
// the closed form L1(θ⁻) = −√(L1⁺² + 2 V0(θ⁻)) (eqs. (55)-(56), adaptive quadrature).
TEST_P(HzdRobots, FullModelStepMatchesTheZeroDynamicsQuadrature) {
  auto biped = make_biped(GetParam());
  const FiveLinkWalker walker(biped, make_test_gait(*biped, TestGaitSpec{}));
  const control::ZeroDynamicsPotential v0 = walker.potential(adaptive());
  ASSERT_TRUE(v0.converged);
  const double l1_plus = GetParam() ? -25.0 : -70.0;
  analysis::PoincareMap map(walker.system(), analysis::Section::event("stance", "impact"), map_options());
  // Start just before an impact whose post-impact momentum is l1_plus.
  const Eigen::VectorXd xm = walker.surface_state(walker.gait().theta_minus, l1_plus / walker.delta0());
  const auto r = map.evaluate(xm);
  ASSERT_TRUE(r.ok()) << r.message;
  const double expected = -std::sqrt(l1_plus * l1_plus + 2.0 * v0.end());
  EXPECT_NEAR(walker.angular_momentum(r.state), expected, 1e-8 * std::abs(expected));
  EXPECT_NEAR(walker.theta(r.state), walker.gait().theta_minus, 1e-9);
  Eigen::VectorXd y(4), yd(4);
  walker.outputs(r.state, y, yd);
  EXPECT_LT(y.cwiseAbs().maxCoeff(), 1e-8);
}

// The two-way HZD check of the issue: the full model's fixed point has L1 = L1* (eq. (60)) to
// 1e-8 relative, one Floquet multiplier equals δ0² (eq. (61)) to 1e-6 by both monodromy methods,
// and the eight transverse multipliers are small (the PD loop at ω = 20 rad/s decays them
// within the step).
TEST_P(HzdRobots, FullModelOrbitAndMultiplierMatchTheClosedForm) {
  auto biped = make_biped(GetParam());
  const FiveLinkWalker walker(biped, make_test_gait(*biped, TestGaitSpec{}));
  const HzdSummary hzd = summarize_hzd(walker, adaptive());
  ASSERT_TRUE(hzd.closed_form.feasible);
  const double l1_star = *hzd.closed_form.l1_star;
  analysis::PoincareMap map(walker.system(), analysis::Section::event("stance", "impact"), map_options());
  analysis::OrbitOptions oo;
  oo.both_methods = true;
  oo.tolerance = 1e-10;
  // Start off the orbit: the momentum 5 % too large.
  const auto orbit =
      analysis::find_periodic_orbit(map, walker.surface_state(walker.gait().theta_minus, 1.05 * l1_star), oo);
  ASSERT_TRUE(orbit.converged) << orbit.reason;
  EXPECT_NEAR(walker.angular_momentum(orbit.state), l1_star, 1e-8 * std::abs(l1_star));
  const Eigen::VectorXcd& mult = orbit.floquet.multipliers;
  ASSERT_EQ(mult.size(), 9);
  EXPECT_NEAR(mult(0).real(), hzd.closed_form.multiplier, 1e-6);
  EXPECT_NEAR(mult(0).imag(), 0.0, 1e-12);
  EXPECT_LT(std::abs(mult(1)), 1e-2);
  Eigen::EigenSolver<Eigen::MatrixXd> fd(orbit.monodromy_other);
  double fd_max = 0.0;
  for (int i = 0; i < 9; ++i) fd_max = std::max(fd_max, std::abs(fd.eigenvalues()(i)));
  EXPECT_NEAR(fd_max, hzd.closed_form.multiplier, 1e-6);
}

// The paper's phase surface θ = θ⁻ (eq. (20)) as the section gives the same orbit.
TEST_P(HzdRobots, PhaseGuardGivesTheSameOrbit) {
  auto biped = make_biped(GetParam());
  WalkerOptions options;
  options.phase_guard = true;
  const FiveLinkWalker walker(biped, make_test_gait(*biped, TestGaitSpec{}), options);
  const double l1_star = *summarize_hzd(walker, adaptive()).closed_form.l1_star;
  analysis::PoincareMap map(walker.system(), analysis::Section::event("stance", kPhaseGuard), map_options());
  const Eigen::VectorXd x = walker.surface_state(walker.gait().theta_minus, l1_star);
  const auto r = map.evaluate(x);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_LT((r.state - x).cwiseAbs().maxCoeff(), 1e-7);
}

// Below L1^max (eq. (63)) the robot does not get over mid-stance: the full model stops with the
// "reverse" failure guard; just above it, it completes the step.
TEST_P(HzdRobots, UpperBasinBoundSeparatesFallingBackFromWalking) {
  auto biped = make_biped(GetParam());
  const FiveLinkWalker walker(biped, make_test_gait(*biped, TestGaitSpec{}));
  const HzdSummary hzd = summarize_hzd(walker, adaptive());
  const double l1_max = hzd.closed_form.l1_max;
  analysis::PoincareMap map(walker.system(), analysis::Section::event("stance", "impact"), map_options());
  const auto walks = map.evaluate(walker.surface_state(walker.gait().theta_minus, 1.02 * l1_max));
  EXPECT_TRUE(walks.ok()) << walks.message;
  const auto falls = map.evaluate(walker.surface_state(walker.gait().theta_minus, 0.98 * l1_max));
  EXPECT_EQ(falls.failure, analysis::ReturnFailure::kFell);
}

// L1^min (Bauer2016 eqs. (64)-(65)) is the contact boundary: just inside it the friction and
// unilateral conditions hold on every sample of the next step, just outside the friction cone is
// left (for these gaits at the start of the step, right after the impact).
TEST_P(HzdRobots, LowerBasinBoundIsTheContactBoundary) {
  auto biped = make_biped(GetParam());
  const FiveLinkWalker walker(biped, make_test_gait(*biped, TestGaitSpec{}));
  const control::ZeroDynamicsPotential v0 = walker.potential();
  const double l1_star = *control::analyze_hzd_closed_form(walker.delta0(), v0).l1_star;
  const auto l1_min = walker.l1_min(l1_star, v0, 5.0 * l1_star, 1e-9);
  ASSERT_TRUE(l1_min.has_value());
  EXPECT_LT(*l1_min, l1_star);
  auto worst_margin = [&](double l1_minus) {
    double worst = 1e300;
    for (Eigen::Index i = 0; i < v0.theta.size(); ++i) {
      const auto l1 = walker.l1_along_step(l1_minus, v0.v0(i));
      const Eigen::Vector2d f = walker.stance_force(walker.surface_state(v0.theta(i), *l1));
      worst =
          std::min({worst, f.y(), walker.options().limits.friction_coefficient * f.y() - std::abs(f.x())});
    }
    return worst;
  };
  const double eps = 1e-4 * std::abs(*l1_min);
  EXPECT_GE(worst_margin(*l1_min + eps), 0.0);
  EXPECT_LT(worst_margin(*l1_min - eps), 0.0);
  // A friction coefficient below the orbit's own |F1x|/F1y leaves no basin at all.
  WalkerOptions slippery;
  slippery.limits.friction_coefficient = 0.05;
  const FiveLinkWalker ice(biped, make_test_gait(*biped, TestGaitSpec{}), slippery);
  EXPECT_FALSE(ice.l1_min(l1_star, v0, 5.0 * l1_star).has_value());
  const GaitChecks checks = check_gait(ice);
  EXPECT_FALSE(checks.feasible());
  EXPECT_NE(std::find(checks.violations.begin(), checks.violations.end(), "stance_friction"),
            checks.violations.end());
}

INSTANTIATE_TEST_SUITE_P(BauerAndRabbit, HzdRobots, ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? "rabbit" : "bauer"; });

// The shipped test gaits: the lean solve hits the target speed and the gait passes every
// contact, clearance and posture check (Bauer2016 eqs. (21)-(24)) at its fixed point.
TEST(HzdTestGait, ShippedGaitsAreFeasibleAtTheirTargetSpeed) {
  for (const RobotTestGait& robot : {bauer_test_gait(), rabbit_test_gait()}) {
    const TestGaitDesign d = design_test_gait(robot);
    EXPECT_TRUE(d.converged) << robot.name;
    EXPECT_NEAR(d.summary.speed, robot.target_speed, 1e-8) << robot.name;
    EXPECT_TRUE(d.checks.feasible()) << robot.name << ": "
                                     << (d.checks.violations.empty() ? "" : d.checks.violations[0]);
    EXPECT_GT(d.checks.min_swing_clearance, 0.0);
    EXPECT_LT(d.checks.max_friction_ratio, 0.6);
    EXPECT_TRUE(d.checks.liftoff);
    ASSERT_TRUE(d.summary.basin_rel.has_value());
    EXPECT_GT(*d.summary.basin_rel, 0.0);
    // Consistency of the bounds: L1^min < L1* < L1^max < 0.
    EXPECT_LT(*d.summary.l1_min, *d.summary.closed_form.l1_star);
    EXPECT_LT(*d.summary.closed_form.l1_star, d.summary.closed_form.l1_max);
  }
}

}  // namespace
}  // namespace stride::models::hzd
