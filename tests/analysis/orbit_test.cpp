// Poincaré maps, monodromy (finite differences vs variational equations with saltation
// matrices), Floquet multipliers and periodic orbits (issue #3), against closed-form answers:
// the rimless wheel's step-to-step map, a linear hybrid system's monodromy (matrix
// exponential), the bouncing ball's impact map, and an affine-reset ball with a known
// stable or unstable fixed point.
#include <gtest/gtest.h>

#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>

#include "stride/analysis/periodic_orbit.hpp"
#include "stride/models/classic/bouncing_ball.hpp"
#include "stride/models/classic/rimless_wheel.hpp"

namespace stride::testing {
namespace {

using analysis::JacobianMethod;
using hybrid::Matrix;
using hybrid::VecOut;
using hybrid::VecRef;
using hybrid::Vector;

analysis::PoincareOptions tight_options() {
  analysis::PoincareOptions o;
  o.simulator.rtol = 1e-12;
  o.simulator.atol = 1e-13;
  o.max_time = 50.0;
  return o;
}

// --- Rimless wheel: ω⁻_{k+1}² = cos²(2α) ω⁻_k² + 4 (g/l) sin α sin γ -----------------------
class RimlessWheel : public ::testing::TestWithParam<JacobianMethod> {};

TEST_P(RimlessWheel, MapFixedPointAndMultiplierMatchClosedForm) {
  models::RimlessWheelParams p;
  auto sys = std::make_shared<const hybrid::HybridSystem>(models::make_rimless_wheel(p));
  auto options = tight_options();
  options.failure_guards = {"roll_back"};
  analysis::PoincareMap map(sys, analysis::Section::event("stance", "impact"), options);
  const double theta_minus = p.slope + p.half_angle();
  // One map evaluation against the closed-form step.
  const auto r = map.evaluate(Vector{{theta_minus, 1.7}});
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_NEAR(r.state[1], models::rimless_wheel_step(p, 1.7), 1e-10);
  EXPECT_NEAR(r.state[0], theta_minus, 1e-12);

  analysis::OrbitOptions oo;
  oo.jacobian = GetParam();
  oo.both_methods = true;
  const auto orbit = analysis::find_periodic_orbit(map, Vector{{theta_minus, 1.9}}, oo);
  ASSERT_TRUE(orbit.converged) << orbit.reason;
  const double w_star = models::rimless_wheel_fixed_point(p);
  EXPECT_NEAR(orbit.state[1], w_star, 1e-9 * w_star);
  ASSERT_EQ(orbit.monodromy.rows(), 1);
  const double mult = models::rimless_wheel_multiplier(p);  // cos²(π/4) = 0.5 for 8 spokes
  const double tol = GetParam() == JacobianMethod::kVariational ? 1e-9 : 1e-6;
  EXPECT_NEAR(orbit.monodromy(0, 0), mult, tol);
  EXPECT_NEAR(orbit.monodromy_other(0, 0), orbit.monodromy(0, 0), 1e-6 * mult);  // (a) vs (b)
  EXPECT_TRUE(orbit.floquet.stable);
  EXPECT_NEAR(orbit.floquet.spectral_radius, mult, tol);
  // Full-state monodromy: the trivial multiplier (the projected-out flow direction) is 0.
  ASSERT_EQ(orbit.floquet.full_multipliers.size(), 2);
  EXPECT_NEAR(std::abs(orbit.floquet.full_multipliers[orbit.floquet.trivial_index]), 0.0, 1e-8);
}

TEST(RimlessWheelOrbit, FarGuessReportsNoConvergenceWithReason) {
  models::RimlessWheelParams p;
  auto sys = std::make_shared<const hybrid::HybridSystem>(models::make_rimless_wheel(p));
  auto options = tight_options();
  options.failure_guards = {"roll_back"};
  analysis::PoincareMap map(sys, analysis::Section::event("stance", "impact"), options);
  // Too slow: after the impact the wheel cannot get over the top and rolls back.
  const auto orbit = analysis::find_periodic_orbit(map, Vector{{p.slope + p.half_angle(), 0.3}});
  EXPECT_FALSE(orbit.converged);
  EXPECT_NE(orbit.reason.find("fell"), std::string::npos) << orbit.reason;
  EXPECT_NE(orbit.reason.find("roll_back"), std::string::npos) << orbit.reason;
}

INSTANTIATE_TEST_SUITE_P(Methods, RimlessWheel,
                         ::testing::Values(JacobianMethod::kVariational, JacobianMethod::kFiniteDifferences));

// --- A linear hybrid system with a closed-form monodromy ------------------------------------
// Two damped oscillators x = (q1, p1, q2, p2); the guard q1 ↓ 0 applies the linear reset
// p1⁺ = c p1, p2⁺ = p2 + b p1. From the section q1 = 0 the next crossing is one damped period
// T = 2π/ω_d later, so the full-state monodromy is M = Π · exp(A T) · S0 with the projection
// Π = I − f⁻ e1ᵀ / f⁻_1 at the return, the saltation S0 = R + (f⁺ − R f⁻) e1ᵀ / f⁻_1 of the
// initial reset, and the chart (dropping q1) monodromy M[1:, 1:].
struct LinearSystem {
  double z1 = 0.05, z2 = 0.1, w2 = 1.7, c = 0.9, b = 0.4;
  Matrix a() const {
    Matrix m = Matrix::Zero(4, 4);
    m(0, 1) = 1.0;
    m(1, 0) = -1.0;
    m(1, 1) = -2.0 * z1;
    m(2, 3) = 1.0;
    m(3, 2) = -w2 * w2;
    m(3, 3) = -2.0 * z2 * w2;
    return m;
  }
  Matrix reset() const {
    Matrix r = Matrix::Identity(4, 4);
    r(1, 1) = c;
    r(3, 1) = b;
    return r;
  }
  double period() const { return 2.0 * std::numbers::pi / std::sqrt(1.0 - z1 * z1); }
  hybrid::HybridSystem system() const {
    const Matrix am = a();
    const Matrix rm = reset();
    hybrid::Mode m;
    m.name = "flow";
    m.dimension = 4;
    m.flow.rhs = [am](double, VecRef x, VecOut dx) { dx = am * x; };
    m.flow.jacobian = [am](double, VecRef, hybrid::MatOut j) { j = am; };
    hybrid::Guard g;
    g.name = "kick";
    g.direction = hybrid::Crossing::kFalling;
    g.function = [](double, VecRef x) { return x[0]; };
    g.gradient = [](double, VecRef, VecOut grad) { grad << 1, 0, 0, 0; };
    g.reset = [rm](double, VecRef x) { return Vector(rm * x); };
    g.reset_jacobian = [rm](double, VecRef, hybrid::MatOut j) { j = rm; };
    m.guards = {g};
    return hybrid::HybridSystem({m});
  }
  Matrix full_monodromy(const Vector& x) const {
    const Matrix flow = (a() * period()).exp();
    const Vector f_minus = a() * x;
    const Vector f_plus = a() * reset() * x;
    Matrix s0 = reset();
    s0.col(0) += (f_plus - reset() * f_minus) / f_minus[0];
    const Vector f = a() * (flow * reset() * x);
    Matrix proj = Matrix::Identity(4, 4);
    proj.col(0) -= f / f[0];
    return proj * flow * s0;
  }
};

TEST(LinearHybridSystem, MonodromyMatchesMatrixExponentialBothWays) {
  LinearSystem ls;
  auto sys = std::make_shared<const hybrid::HybridSystem>(ls.system());
  analysis::PoincareMap map(sys, analysis::Section::event("flow", "kick"), tight_options());
  const Vector x{{0.0, -1.0, 0.3, -0.2}};
  map.set_reference(x);
  EXPECT_EQ(map.dropped_coordinate(x), 0);
  const Matrix exact_full = ls.full_monodromy(x);
  const Matrix exact = exact_full.bottomRightCorner(3, 3);
  const auto b = analysis::jacobian_variational(map, x);
  ASSERT_TRUE(b.ok()) << b.message;
  EXPECT_NEAR(b.return_time, ls.period(), 1e-10);
  EXPECT_LT((b.chart - exact).lpNorm<Eigen::Infinity>(), 1e-9) << b.chart << "\n\n" << exact;
  EXPECT_LT((b.full - exact_full).lpNorm<Eigen::Infinity>(), 1e-9) << b.full << "\n\n" << exact_full;
  const auto fd = analysis::jacobian_finite_differences(map, x);
  ASSERT_TRUE(fd.ok()) << fd.message;
  EXPECT_EQ(fd.map_evaluations, 2 * 3 + 1);
  EXPECT_LT((fd.chart - exact).lpNorm<Eigen::Infinity>(), 1e-6);
  EXPECT_LT((fd.chart - b.chart).lpNorm<Eigen::Infinity>(), 1e-6 * exact.lpNorm<Eigen::Infinity>());
}

// A hypersurface section without reset: q = 0 crossed upwards on a damped oscillator returns
// after T = 2π/ω_d with p scaled by exp(−ζ T).
TEST(HypersurfaceSection, DampedOscillatorReturnMap) {
  const double zeta = 0.05;
  hybrid::Mode m;
  m.name = "osc";
  m.dimension = 2;
  m.flow.rhs = [zeta](double, VecRef x, VecOut dx) { dx << x[1], -x[0] - 2 * zeta * x[1]; };
  auto sys = std::make_shared<const hybrid::HybridSystem>(hybrid::HybridSystem({m}));
  analysis::Section s;
  s.mode = "osc";
  s.surface = [](double, VecRef x) { return x[0]; };
  s.direction = hybrid::Crossing::kRising;
  analysis::PoincareMap map(sys, s, tight_options());
  const Vector x{{0.0, 0.8}};
  map.set_reference(x);
  const double period = 2 * std::numbers::pi / std::sqrt(1 - zeta * zeta);
  const double mult = std::exp(-zeta * period);
  const auto b = analysis::jacobian_variational(map, x);
  ASSERT_TRUE(b.ok()) << b.message;
  EXPECT_NEAR(b.return_time, period, 1e-9);
  EXPECT_NEAR(b.image[1], 0.8 * mult, 1e-9);
  EXPECT_NEAR(b.chart(0, 0), mult, 1e-8);  // flow Jacobian by central differences here
  const auto a = analysis::jacobian_finite_differences(map, x);
  EXPECT_NEAR(a.chart(0, 0), b.chart(0, 0), 1e-6 * mult);
}

// --- The bouncing ball's impact map: v⁻ → e v⁻, energy × e² --------------------------------
TEST(BouncingBallMap, ImpactMapContractsByRestitution) {
  models::BouncingBallParams p;
  auto sys = std::make_shared<const hybrid::HybridSystem>(models::make_bouncing_ball(p));
  analysis::PoincareMap map(sys, analysis::Section::event("flight", "impact"), tight_options());
  const Vector x{{0.0, -3.0}};
  map.set_reference(x);
  const auto b = analysis::jacobian_variational(map, x);
  ASSERT_TRUE(b.ok()) << b.message;
  EXPECT_NEAR(b.image[1], -3.0 * p.restitution, 1e-10);
  EXPECT_NEAR(b.return_time, 2 * 3.0 * p.restitution / p.gravity, 1e-12);
  EXPECT_NEAR(b.chart(0, 0), p.restitution, 1e-10);
  const double energy_ratio = (b.image[1] * b.image[1]) / 9.0;
  EXPECT_NEAR(energy_ratio, p.restitution * p.restitution, 1e-10);
  const auto a = analysis::jacobian_finite_differences(map, x);
  EXPECT_NEAR(a.chart(0, 0), p.restitution, 1e-7);
}

// --- An affine-reset ball with a fixed point of known stability ------------------------------
// Rebound speed v⁺ = s0 + λ (s − s0) from impact speed s = −v⁻: the impact-to-impact map is
// s ↦ s0 + λ (s − s0), fixed point s0, multiplier λ; the 2-step map has multiplier λ².
std::shared_ptr<const hybrid::HybridSystem> affine_ball(double s0, double lambda) {
  hybrid::Mode m;
  m.name = "flight";
  m.dimension = 2;
  m.flow.rhs = [](double, VecRef x, VecOut dx) { dx << x[1], -9.81; };
  hybrid::Guard g;
  g.name = "impact";
  g.direction = hybrid::Crossing::kFalling;
  g.function = [](double, VecRef x) { return x[0]; };
  g.reset = [s0, lambda](double, VecRef x) { return Vector{{x[0], s0 + lambda * (-x[1] - s0)}}; };
  m.guards = {g};
  return std::make_shared<const hybrid::HybridSystem>(hybrid::HybridSystem({m}));
}

TEST(AffineBall, UnstableOrbitIsReportedUnstable) {
  analysis::PoincareMap map(affine_ball(2.0, 1.5), analysis::Section::event("flight", "impact"),
                            tight_options());
  const auto orbit = analysis::find_periodic_orbit(map, Vector{{0.0, -2.3}});
  ASSERT_TRUE(orbit.converged) << orbit.reason;
  EXPECT_NEAR(orbit.state[1], -2.0, 1e-10);
  EXPECT_NEAR(orbit.floquet.multipliers[0].real(), 1.5, 1e-8);  // derivatives by differences here
  EXPECT_FALSE(orbit.floquet.stable);
  EXPECT_GT(orbit.floquet.spectral_radius, 1.0);
}

TEST(AffineBall, PeriodTwoMapOfAFlipOrbit) {
  auto options = tight_options();
  options.crossings = 2;
  analysis::PoincareMap map(affine_ball(2.0, -0.6), analysis::Section::event("flight", "impact"), options);
  analysis::OrbitOptions oo;
  oo.both_methods = true;
  const auto orbit = analysis::find_periodic_orbit(map, Vector{{0.0, -2.5}}, oo);
  ASSERT_TRUE(orbit.converged) << orbit.reason;
  EXPECT_NEAR(orbit.monodromy(0, 0), 0.36, 1e-8);
  EXPECT_NEAR(orbit.monodromy_other(0, 0), 0.36, 1e-6);
  EXPECT_NEAR(orbit.period, 2 * 2 * 2.0 / 9.81, 1e-10);
  EXPECT_TRUE(orbit.floquet.stable);
}

TEST(PoincareMap, RejectsMisuse) {
  models::BouncingBallParams p;
  auto sys = std::make_shared<const hybrid::HybridSystem>(models::make_bouncing_ball(p));
  EXPECT_THROW(analysis::PoincareMap(sys, analysis::Section::event("flight", "nope")), std::invalid_argument);
  EXPECT_THROW(analysis::PoincareMap(sys, analysis::Section::event("nope", "impact")), std::invalid_argument);
  EXPECT_THROW(analysis::PoincareMap(sys, analysis::Section::event("flight", "")), std::invalid_argument);
  analysis::PoincareOptions o;
  o.failure_guards = {"missing"};
  EXPECT_THROW(analysis::PoincareMap(sys, analysis::Section::event("flight", "impact"), o),
               std::invalid_argument);
  analysis::PoincareMap map(sys, analysis::Section::event("flight", "impact"));
  EXPECT_THROW((void)map.evaluate(Vector::Zero(3)), std::invalid_argument);
  EXPECT_THROW((void)map.to_chart(Vector::Zero(2)), std::invalid_argument);  // no reference yet
}

}  // namespace
}  // namespace stride::testing

namespace stride::testing {
namespace {

// The same rimless-wheel gait through SUNDIALS KINSOL instead of Stride's own Newton.
TEST(RimlessWheelOrbit, KinsolFindsTheClosedFormFixedPoint) {
  models::RimlessWheelParams p;
  auto sys = std::make_shared<const hybrid::HybridSystem>(models::make_rimless_wheel(p));
  auto options = tight_options();
  options.failure_guards = {"roll_back"};
  analysis::PoincareMap map(sys, analysis::Section::event("stance", "impact"), options);
  analysis::OrbitOptions oo;
  oo.solver = analysis::NewtonSolver::kKinsol;
  const auto orbit = analysis::find_periodic_orbit(map, Vector{{p.slope + p.half_angle(), 1.9}}, oo);
  ASSERT_TRUE(orbit.converged) << orbit.reason;
  EXPECT_NEAR(orbit.state[1], models::rimless_wheel_fixed_point(p), 1e-9);
  EXPECT_NEAR(orbit.monodromy(0, 0), models::rimless_wheel_multiplier(p), 1e-9);
  EXPECT_GT(orbit.iterations, 0);
  // From too far away KINSOL fails with a reason too.
  const auto far = analysis::find_periodic_orbit(map, Vector{{p.slope + p.half_angle(), 0.3}}, oo);
  EXPECT_FALSE(far.converged);
  EXPECT_FALSE(far.reason.empty());
}

}  // namespace
}  // namespace stride::testing

namespace stride::testing {
namespace {

// Saltation across a change of dimension: a ball whose impact opens a 3-state mode
// (h, v, w) with w = v⁻ remembered and decaying, and whose apex closes it again (3 → 2) with a
// kick 0.2·w. Variational monodromy (2 → 3 → 2 saltation matrices) against central
// differences of the map, an independent method.
TEST(DimensionChange, VariationalMatchesFiniteDifferencesAcrossModes) {
  const double g = 9.81;
  hybrid::Mode fall;
  fall.name = "fall";
  fall.dimension = 2;
  fall.flow.rhs = [g](double, VecRef x, VecOut dx) { dx << x[1], -g; };
  hybrid::Guard impact;
  impact.name = "impact";
  impact.direction = hybrid::Crossing::kFalling;
  impact.function = [](double, VecRef x) { return x[0]; };
  impact.target_mode = "rise";
  impact.reset = [](double, VecRef x) { return Vector{{x[0], -0.7 * x[1], x[1]}}; };
  fall.guards = {impact};
  hybrid::Mode rise;
  rise.name = "rise";
  rise.dimension = 3;
  rise.flow.rhs = [g](double, VecRef x, VecOut dx) {
    dx << x[1], -g - 0.3 * x[1] * std::abs(x[1]), -2.0 * x[2];
  };
  hybrid::Guard apex;
  apex.name = "apex";
  apex.direction = hybrid::Crossing::kFalling;
  apex.function = [](double, VecRef x) { return x[1]; };
  apex.target_mode = "fall";
  apex.reset = [](double, VecRef x) { return Vector{{x[0], -0.2 * x[2]}}; };
  rise.guards = {apex};
  auto sys = std::make_shared<const hybrid::HybridSystem>(hybrid::HybridSystem({fall, rise}));
  analysis::PoincareMap map(sys, analysis::Section::event("fall", "impact"), tight_options());
  const Vector x{{0.0, -4.0}};
  map.set_reference(x);
  const auto b = analysis::jacobian_variational(map, x);
  ASSERT_TRUE(b.ok()) << b.message;
  const auto a = analysis::jacobian_finite_differences(map, x);
  ASSERT_TRUE(a.ok()) << a.message;
  ASSERT_EQ(b.chart.rows(), 1);
  EXPECT_GT(std::abs(b.chart(0, 0)), 0.05);  // a non-trivial derivative
  EXPECT_NEAR(a.chart(0, 0), b.chart(0, 0), 1e-6 * std::abs(b.chart(0, 0)));
  EXPECT_NEAR(b.image[1], map.evaluate(x).state[1], 1e-9);
}

}  // namespace
}  // namespace stride::testing
