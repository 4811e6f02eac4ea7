// RABBIT under time-scaling control as a hybrid system: exact flow/guard/reset derivatives
// against central differences, the impact on the reference (eq. (12)), finite-time vs exponential
// convergence of y, the ζ map against the closed form (eq. (25)) and the energy balance.
#include "stride/models/rabbit/rabbit_walker.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>

#include "test_reference.hpp"

namespace {

using namespace stride::models::rabbit;
using stride::models::control::FeedbackLaw;
using stride::models::control::PdLaw;

std::shared_ptr<const RabbitModel> spring_model(double k, double q0 = 3.3) {
  RabbitParams p;
  p.stiffness = k;
  p.offset = q0;
  return std::make_shared<const RabbitModel>(p);
}

std::shared_ptr<const FeedbackLaw> pd_law() {
  return std::make_shared<const PdLaw>(PdLaw::second_order(5, 20.0));
}

stride::hybrid::SimulatorOptions tight() {
  stride::hybrid::SimulatorOptions o;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  return o;
}

Eigen::VectorXd off_reference(const RabbitWalker& w, double s, double sd) {
  const auto& r = w.reference();
  Eigen::VectorXd x(12);
  const Vec5 dy = (Vec5() << 0.02, -0.015, 0.03, -0.01, 0.012).finished();
  const Vec5 dyd = (Vec5() << -0.2, 0.1, 0.25, -0.3, 0.05).finished();
  x << r.position(s) + Eigen::VectorXd(dy), r.derivative(s) * sd + Eigen::VectorXd(dyd), s, sd;
  return x;
}

TEST(RabbitWalker, FlowGuardAndResetJacobiansAgainstCentralDifferences) {
  const auto model = spring_model(50.0);
  const RabbitWalker w(model, test_support::make_reference(*model, {}), pd_law());
  const Eigen::VectorXd x = off_reference(w, 0.4, 2.2);
  const Eigen::VectorXd xm = off_reference(w, 0.98, 2.0);  // near the touchdown
  Eigen::MatrixXd jf(12, 12), jr;
  w.flow_jacobian(x, jf);
  (void)w.reset(xm, &jr);
  const Eigen::VectorXd gg = w.swing_height_gradient(xm);
  for (int j = 0; j < 12; ++j) {
    const double h = 1e-6;
    Eigen::VectorXd a = x, b = x, fa(12), fb(12);
    a[j] += h;
    b[j] -= h;
    w.flow(a, fa);
    w.flow(b, fb);
    const Eigen::VectorXd fd = (fa - fb) / (2 * h);
    for (int i = 0; i < 12; ++i) EXPECT_NEAR(jf(i, j), fd[i], 1e-5 * (1 + std::abs(fd[i]))) << i << "," << j;
    Eigen::VectorXd c = xm, d = xm;
    c[j] += h;
    d[j] -= h;
    const Eigen::VectorXd rd = (w.reset(c) - w.reset(d)) / (2 * h);
    for (int i = 0; i < 12; ++i) EXPECT_NEAR(jr(i, j), rd[i], 1e-6 * (1 + std::abs(rd[i]))) << i << "," << j;
    EXPECT_NEAR(gg[j], (w.swing_height(c) - w.swing_height(d)) / (2 * h), 1e-8);
  }
  for (int j = 5; j < 12; ++j) EXPECT_EQ(gg[j], 0.0);  // through q only
}

TEST(RabbitWalker, ImpactOnTheReferenceFollowsEq12) {
  // x⁻ = (q^d(1), q^d'(1) ṡ⁻, 1, ṡ⁻) ↦ x⁺ = (q^d(0), q^d'(0) ṡ⁻/α, 0, ṡ⁻/α) (eqs. (9), (12)).
  for (double alpha : {1.0, 0.9}) {
    test_support::TestGaitSpec g;
    g.alpha = alpha;
    const auto model = spring_model(0.0);
    const RabbitWalker w(model, test_support::make_reference(*model, g), pd_law());
    const double sd = 2.1;
    Eigen::VectorXd xm(12);
    xm << w.reference().position(1.0), w.reference().derivative(1.0) * sd, 1.0, sd;
    const Eigen::VectorXd xp = w.reset(xm);
    const Eigen::VectorXd expected = w.state_on_reference(sd / alpha);
    for (int i = 0; i < 12; ++i) EXPECT_NEAR(xp[i], expected[i], 1e-11 * (1 + std::abs(expected[i]))) << i;
    // δ of eq. (23) equals I(0)/(α I(1)) when eq. (12) holds (both from the test's closed form).
    const auto cf = test_support::closed_form(*model, w.reference(), alpha, 2000);
    EXPECT_NEAR(cf.delta, cf.delta_ratio, 1e-10);
    const RabbitImpactCheck c = w.impact_check(xm);
    EXPECT_TRUE(c.violations.empty()) << c.violations.front().name;
    EXPECT_GT(c.impact.liftoff_velocity, 0.0);
  }
}

TEST(RabbitWalker, FiniteTimeLawReachesTheReferenceWithinTheStepPdOnlyExponentially) {
  const auto model = spring_model(0.0);
  const test_support::TestGaitSpec g;
  const ReferenceMotion ref = test_support::make_reference(*model, g);
  const auto cf = test_support::closed_form(*model, ref, g.alpha);
  const RabbitWalker ft(model, ref, default_time_scaling_law());
  const RabbitWalker pd(model, ref, pd_law());
  Eigen::VectorXd x0 = ft.state_on_reference(cf.sdot_star);
  x0.head(5) += (Vec5() << 0.03, -0.02, 0.04, -0.03, 0.02).finished();
  const auto t_ft = ft.convergence_time(x0, 1e-9, tight());
  ASSERT_TRUE(t_ft.has_value());
  const RabbitStep step = ft.sample_step(x0, tight());
  ASSERT_TRUE(step.completed);
  EXPECT_GT(*t_ft, 0.0);
  EXPECT_LT(*t_ft, 0.5 * step.step_time);
  EXPECT_LT(Eigen::VectorXd(step.samples.back().y).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT(Eigen::VectorXd(step.samples.back().ydot).cwiseAbs().maxCoeff(), 1e-8);
  // PD (ω = 20 rad/s, critically damped): |y| decays like (1 + ωt) e^{−ωt}, never exactly 0.
  EXPECT_FALSE(pd.convergence_time(x0, 1e-9, tight()).has_value());
  const RabbitStep p = pd.sample_step(x0, tight());
  ASSERT_TRUE(p.completed);
  const double y_end = Eigen::VectorXd(p.samples.back().y).cwiseAbs().maxCoeff();
  EXPECT_GT(y_end, 1e-9);
  EXPECT_LT(y_end, 0.04 * 10 * (1 + 20 * p.step_time) * std::exp(-20 * p.step_time));
  std::printf("finite-time convergence %.4f s of a %.4f s step; PD |y|(T) = %.3e\n", *t_ft, step.step_time,
              y_end);
}

TEST(RabbitWalker, ZetaAfterOneStepIsPhiOfEq25) {
  for (double k : {0.0, 50.0}) {
    const auto model = spring_model(k);
    const test_support::TestGaitSpec g;
    const ReferenceMotion ref = test_support::make_reference(*model, g);
    const auto cf = test_support::closed_form(*model, ref, g.alpha);
    const RabbitWalker w(model, ref, default_time_scaling_law());
    for (double zeta0 : {0.9 * cf.zeta_star, cf.zeta_star, 1.2 * cf.zeta_star}) {
      const Eigen::VectorXd x0 = w.state_on_reference(w.sdot_for_zeta(zeta0));
      EXPECT_NEAR(w.zeta(x0), zeta0, 1e-9 * zeta0);
      const RabbitStep step = w.sample_step(x0, tight());
      ASSERT_TRUE(step.completed) << step.status.message;
      EXPECT_NEAR(w.zeta(step.post_impact), cf.phi(zeta0), 1e-6 * zeta0) << "K = " << k;
      EXPECT_NEAR(step.pre_impact[10], 1.0, 1e-8);  // the touchdown at s = 1 on the reference
      std::printf(
          "K %g zeta0 %g: minRz %.2f max|Rx/Rz| %.3f fri [%.4f, %.4f] clearance %.4f T %.4f v %.4f Cw %.2f\n",
          k, zeta0, step.min_normal_force, step.max_friction_ratio, step.fri_min, step.fri_max,
          step.min_clearance, step.step_time, step.speed, step.cost_of_walking);
      // The only violation this gait shows is friction at the end of the fastest step (|R_x/R_z| up to 0.72 >
      // 2/3 for K = 50, 1.2 ζ*): reported, and consistent with the sampled ratio.
      for (const auto& v : step.violations) {
        EXPECT_EQ(v.name, "stance_friction");
        EXPECT_GT(step.max_friction_ratio, w.options().friction_coefficient);
        EXPECT_NEAR(v.value, step.max_friction_ratio, 1e-12);
      }
      if (zeta0 <= cf.zeta_star) {
        EXPECT_TRUE(step.violations.empty());
      }
    }
  }
}

TEST(RabbitWalker, SpringWorkAndEnergyBalanceOverAStep) {
  const auto model = spring_model(50.0);
  const test_support::TestGaitSpec g;
  const ReferenceMotion ref = test_support::make_reference(*model, g);
  const auto cf = test_support::closed_form(*model, ref, g.alpha);
  RabbitWalkerOptions fine;
  fine.samples = 4001;
  const RabbitWalker w(model, ref, default_time_scaling_law(), fine);
  Eigen::VectorXd x0 = w.state_on_reference(cf.sdot_star);
  x0.head(5) += (Vec5() << 0.01, -0.01, 0.02, -0.01, 0.01).finished();
  const RabbitStep step = w.sample_step(x0, tight());
  ASSERT_TRUE(step.completed);
  const Eigen::VectorXd qa = step.samples.front().q, qb = step.samples.back().q;
  const double pk_drop = model->spring_energy(qa) - model->spring_energy(qb);
  // Trapezoid on 4001 samples: 3.5e-6 J off for the spring (0.714 J), 1.4e-4 J for the actuators
  // (1.84 J, most of it in the first 0.1 s, where the finite-time law acts).
  EXPECT_NEAR(step.spring_work, pk_drop, 1e-5 * std::max(1.0, std::abs(pk_drop)));
  // d/dt (kinetic + gravity + spring energy) = Γᵀ q̇_{1:4}: the torques (17) are the ones the flow applies.
  const double de = step.samples.back().energy - step.samples.front().energy;
  EXPECT_NEAR(step.actuator_work, de, 3e-4 * (1 + std::abs(de)));
  EXPECT_GT(step.cost_of_walking, 0.0);
}

TEST(RabbitWalker, SingularReferenceEndsWithTheSingularGuard) {
  // q^d(s) = c + w (s − 0.5)²: d5 q^d' = 2 (s − 0.5) d5 w changes sign at s = 0.5.
  const auto model = spring_model(0.0);
  const ReferenceMotion base = test_support::make_reference(*model, {});
  const Eigen::VectorXd c = base.position(0.5);
  Eigen::VectorXd wv = Eigen::VectorXd::Zero(5);
  wv[4] = 0.2;
  if (model->momentum_row(c).dot(wv) > 0) wv = -wv;  // d5 q^d' > 0 for s < 0.5
  ReferenceMotion r;
  r.a.setZero();
  r.a.col(0) = c + 0.25 * wv;
  r.a.col(1) = -wv;
  r.a.col(2) = wv;
  const RabbitWalker w(model, r, default_time_scaling_law());
  const RabbitStep step = w.sample_step(w.state_on_reference(1.0), tight());
  EXPECT_FALSE(step.completed);
  EXPECT_EQ(step.status.reason, stride::hybrid::StopReason::kTerminalEvent);
  EXPECT_EQ(step.status.guard_name, kRabbitSingularGuard);
  EXPECT_LT(step.samples.back().s, 0.5);
}

TEST(RabbitWalker, Misuse) {
  const auto model = spring_model(0.0);
  const ReferenceMotion ref = test_support::make_reference(*model, {});
  RabbitWalkerOptions o;
  o.max_phase = 0.9;
  EXPECT_THROW(RabbitWalker(model, ref, pd_law(), o), std::invalid_argument);
  const RabbitWalker w(model, ref, pd_law());
  EXPECT_THROW((void)w.reset(Eigen::VectorXd::Zero(10)), std::invalid_argument);
  EXPECT_THROW((void)w.sdot_for_zeta(-1.0), std::invalid_argument);
  EXPECT_THROW((void)w.zeta(Eigen::VectorXd::Zero(3)), std::invalid_argument);
}

}  // namespace
