// Farrell Sec. IV closed form on a reference from the 15 parameters: the identities of eqs.
// (23)-(27), V(s) against an independent quadrature (Boost.Math Gauss-Kronrod), the work-energy
// balance of the whole step with perfect tracking, and eq. (16) against ṡ dṡ/ds.
#include "stride/models/rabbit/zero_dynamics.hpp"

#include <gtest/gtest.h>

#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <cmath>
#include <stdexcept>

namespace {

using namespace stride::models::rabbit;
namespace gi = stride::models::rabbit::gait_index;

RabbitModel spring_model() {
  RabbitParams p;
  // K = 50 N m/rad of Farrell Table II; q0 = 3.6 rad (inside the seed's q_a range 3.12-3.78 rad)
  // so that the seed, built without spring, still has a gait (with q0 = 3.3 it stalls).
  p.stiffness = 50.0;
  p.offset = 3.6;
  return RabbitModel(p);
}

// The V(s) of eq. (20) by adaptive Gauss-Kronrod (21 points) on the exact integrand.
double potential_gk(const RabbitModel& m, const ReferenceMotion& r, double s) {
  return boost::math::quadrature::gauss_kronrod<double, 21>::integrate(
      [&](double x) { return zero_dynamics_integrand(m, r, x); }, 0.0, s, 10, 1e-13);
}

TEST(RabbitZeroDynamics, QuadratureRuleIsExactForCubicsAndFourthOrder) {
  const int n = 11;
  const double h = 0.1;
  Eigen::VectorXd cubic(n), e(n);
  for (int i = 0; i < n; ++i) {
    const double s = i * h;
    cubic[i] = 2 * s * s * s - s + 0.5;
    e[i] = std::exp(s);
  }
  const Eigen::VectorXd c = cumulative_integral<double>(cubic, h);
  const Eigen::VectorXd ce = cumulative_integral<double>(e, h);
  for (int i = 0; i < n; ++i) {
    const double s = i * h;
    EXPECT_NEAR(c[i], 0.5 * s * s * s * s - 0.5 * s * s + 0.5 * s, 1e-15);
    // Local error of a panel ≤ (19/720) h⁵ max|f⁗| (end panels; 11/720 inside), f⁗ = eˢ ≤ e.
    EXPECT_NEAR(ce[i], std::exp(s) - 1.0, 19.0 / 720.0 * h * h * h * h * h * std::exp(1.0) * i);
  }
  EXPECT_THROW(cumulative_integral<double>(Eigen::VectorXd::Zero(3), h), std::invalid_argument);
}

TEST(RabbitZeroDynamics, ImpactFactorFixedPointAndPotential) {
  for (const RabbitModel& model : {RabbitModel(), spring_model()}) {
    const Eigen::VectorXd p = seed_parameters(model, 1.25);
    const ReferenceMotion ref = reference_from_parameters<double>(model, p);
    const GaitProfile<double> g = evaluate_gait<double>(model, ref, p[gi::kAlpha]);
    ASSERT_TRUE(g.exists()) << g.message;
    // eq. (23) literally vs I(0)/(α I(1)) (eq. (12) holds by construction).
    EXPECT_NEAR(g.delta, g.delta_alpha, 1e-12);
    // ζ* is the fixed point of eq. (25).
    EXPECT_NEAR(g.delta * g.delta * (g.zeta_star - g.potential_end), g.zeta_star, 1e-10 * g.zeta_star);
    // eq. (27) is ṡ at s = 0 on the orbit: ζ*(0) = ½ I(0)² ṡ*(0)².
    EXPECT_NEAR(g.s_dot_star, g.s_dot[0], 1e-12 * g.s_dot_star);
    // ṡ⁺ = ṡ⁻/α across the impact: ṡ(0) = ṡ(1)/α.
    EXPECT_NEAR(g.s_dot[0], g.s_dot[g.s.size() - 1] / p[gi::kAlpha], 1e-10 * g.s_dot[0]);
    // V(s) against Gauss-Kronrod on the same integrand (the rule is fourth order, h = 0.01).
    GaitOptions fine;
    fine.n_samples = 201;
    const GaitProfile<double> g2 = evaluate_gait<double>(model, ref, p[gi::kAlpha], fine);
    for (int i : {25, 50, 77, 100}) {
      const double v = potential_gk(model, ref, g.s[i]);
      const double err = std::abs(g.potential[i] - v), err2 = std::abs(g2.potential[2 * i] - v);
      EXPECT_LT(err, 1e-6 * std::abs(g.potential_end)) << "s = " << g.s[i];
      EXPECT_LT(err2, err / 10.0 + 1e-9) << "fourth order: halving h divides the error by ~16";
    }
    EXPECT_NEAR(g.inertia[37], momentum_factor(model, ref, g.s[37]), 1e-12);
  }
}

// Work-energy balance over the step with perfect tracking: ∫ Γᵀ q̇_{1:4} dt = Δ(KE + P_g + P_k), with
// KE = ½ ṡ² q'ᵀ D q', P_g = m g z_g and P_k = ½ K (q_a − q0)²; the power integral uses the
// profile's rule (smooth integrand). And the spring's own balance −∫ K (q_a − q0) dq_a = P_k(0) − P_k(1).
TEST(RabbitZeroDynamics, WorkEnergyBalanceOverTheStep) {
  const RabbitModel model = spring_model();
  const Eigen::VectorXd p = seed_parameters(model, 1.25);
  const ReferenceMotion ref = reference_from_parameters<double>(model, p);
  // The power's fourth derivative is large, so the balance is checked with fine grids and for
  // convergence (the identity is exact; only the quadrature errs).
  double gap[2] = {0, 0}, change = 0;
  for (int pass = 0; pass < 2; ++pass) {
    GaitOptions opt;
    opt.n_samples = pass == 0 ? 401 : 801;
    const GaitProfile<double> g = evaluate_gait<double>(model, ref, p[gi::kAlpha], opt);
    ASSERT_TRUE(g.exists()) << g.message;
    const int n = opt.n_samples;
    const double h = 1.0 / (n - 1);
    auto energy = [&](int i) {
      const Eigen::VectorXd q = g.q.col(i), dq = g.dq.col(i);
      const double ke = 0.5 * g.s_dot[i] * g.s_dot[i] * dq.dot(model.mass_matrix<double>(q) * dq);
      return ke + model.total_mass() * model.gravity() * model.com<double>(q).y() +
             model.spring_energy<double>(q);
    };
    change = energy(n - 1) - energy(0);
    // Periodic step: gravity potential equal at both ends, so Δ = impact loss − spring jump.
    EXPECT_NEAR(change, g.impact_loss - g.spring_energy_jump, 1e-10 * std::abs(g.impact_loss));
    EXPECT_GT(g.impact_loss, 0.0);
    gap[pass] = cumulative_integral<double>(g.power, h)[n - 1] - change;
    if (pass == 1) {
      Eigen::VectorXd spring_power(n);
      for (int i = 0; i < n; ++i) {
        const double dqa = g.dq(0, i) + g.dq(1, i) + g.dq(4, i);
        spring_power[i] = -model.spring_torque<double>(Eigen::VectorXd(g.q.col(i))) * dqa;
      }
      const double spring_work = cumulative_integral<double>(spring_power, h)[n - 1];
      const double pk0 = model.spring_energy<double>(Eigen::VectorXd(g.q.col(0)));
      const double pk1 = model.spring_energy<double>(Eigen::VectorXd(g.q.col(n - 1)));
      EXPECT_NEAR(spring_work, pk0 - pk1, 1e-9 * std::abs(pk0) + 1e-9);
    }
  }
  EXPECT_LT(std::abs(gap[1]), 1e-6 * std::abs(change));
  EXPECT_GT(std::abs(gap[0]), 6.0 * std::abs(gap[1]));  // ≥ third-order convergence to the identity
}

// eq. (16) with perfect tracking is s̈ = ṡ dṡ/ds, ṡ(s) = sqrt(2 (ζ*(0) − V(s)))/I(s) (V by
// Gauss-Kronrod, dṡ/ds by central differences).
TEST(RabbitZeroDynamics, PhaseAccelerationIsTheDerivativeOfThePhaseRate) {
  const RabbitModel model = spring_model();
  const Eigen::VectorXd p = seed_parameters(model, 1.25);
  const ReferenceMotion ref = reference_from_parameters<double>(model, p);
  const GaitProfile<double> g = evaluate_gait<double>(model, ref, p[gi::kAlpha]);
  auto rate = [&](double s) {
    return std::sqrt(2.0 * (g.zeta_star - potential_gk(model, ref, s))) / momentum_factor(model, ref, s);
  };
  for (int i : {10, 40, 90}) {
    const double s = g.s[i], hs = 1e-4;
    const double drate = (rate(s + hs) - rate(s - hs)) / (2 * hs);
    EXPECT_NEAR(g.s_ddot[i], g.s_dot[i] * drate, 1e-6 * std::abs(g.s_ddot[i]) + 1e-6) << "s = " << s;
  }
}

// The profile's affine-in-ṡ² assembly against the model's own eqs. (1), (8), (15) at the sample's
// full state (q, q̇ = q' ṡ, q̈ = q' s̈ + q'' ṡ²).
TEST(RabbitZeroDynamics, ProfileMatchesTheModelAtSamples) {
  const RabbitModel model = spring_model();
  const Eigen::VectorXd p = seed_parameters(model, 1.25);
  const ReferenceMotion ref = reference_from_parameters<double>(model, p);
  const GaitProfile<double> g = evaluate_gait<double>(model, ref, p[gi::kAlpha]);
  for (int i : {0, 33, 100}) {
    const double s = g.s[i], sd = g.s_dot[i], sdd = g.s_ddot[i];
    const Eigen::VectorXd q = ref.position(s);
    const Eigen::VectorXd qd = ref.derivative(s) * sd;
    const Eigen::VectorXd qdd = ref.derivative(s) * sdd + ref.second_derivative(s) * (sd * sd);
    EXPECT_NEAR(model.momentum_row<double>(q).dot(qdd) + model.unactuated_bias<double>(q, qd), 0.0,
                1e-9);  // (15)-(16)
    const Eigen::VectorXd gen =
        model.mass_matrix<double>(q) * qdd + model.bias<double>(q, qd) + model.spring_force<double>(q);
    EXPECT_NEAR((gen.head(4) - g.torque.col(i)).norm(), 0.0, 1e-9);  // (17)
    EXPECT_NEAR(gen[4], 0.0, 1e-9);
    const Eigen::Vector2d r = model.ground_reaction<double>(q, qd, qdd);  // (8)
    EXPECT_NEAR((r - g.reaction.col(i)).norm(), 0.0, 1e-9);
    EXPECT_NEAR(g.fri[i], model.foot_rotation_indicator<double>(q, r.y()), 1e-12);  // (6)
    EXPECT_NEAR(g.power[i], g.torque.col(i).dot(ref.derivative(s).head(4)), 1e-12);
  }
}

// A reference run backwards (q(1 − s)) has I(s) < 0: no forward gait, a status and finite values.
TEST(RabbitZeroDynamics, BackwardReferenceReportsTheMomentumSign) {
  const RabbitModel model;
  const Eigen::VectorXd p = seed_parameters(model, 1.25);
  const ReferenceMotion r = reference_from_parameters<double>(model, p);
  const ReferenceMotion back = interpolate_reference<double>(
      r.position(1.0), r.position(0.5), r.position(0.0), -r.derivative(1.0), -r.derivative(0.0));
  const GaitProfile<double> g = evaluate_gait<double>(model, back, 1.0);
  EXPECT_EQ(g.status, GaitStatus::kMomentumSign);
  EXPECT_FALSE(g.exists());
  EXPECT_FALSE(g.message.empty());
  EXPECT_TRUE(g.s_dot.allFinite());
  EXPECT_TRUE(g.torque.allFinite());
  GaitOptions bad;
  bad.n_samples = 4;
  EXPECT_THROW(evaluate_gait<double>(model, r, 1.0, bad), std::invalid_argument);
}

}  // namespace
