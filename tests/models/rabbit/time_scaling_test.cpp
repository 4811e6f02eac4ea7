// Farrell's time-scaling law (Sec. III, eqs. (13)-(17)) against eq. (1), eq. (4) and central
// differences, on the hand-built test gait of test_reference.hpp.
#include "stride/models/rabbit/time_scaling.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>

#include "test_reference.hpp"

namespace {

using namespace stride::models::rabbit;
using stride::models::control::FeedbackLaw;
using stride::models::control::FiniteTimeLaw;
using stride::models::control::PdLaw;

std::shared_ptr<const RabbitModel> spring_model(double k = 50.0, double q0 = 3.3) {
  RabbitParams p;
  p.stiffness = k;
  p.offset = q0;
  return std::make_shared<const RabbitModel>(p);
}

// A state off the reference: s = 0.3, ṡ = 2.3, y and ẏ of a few hundredths.
Eigen::VectorXd perturbed_state(const ReferenceMotion& r) {
  const double s = 0.3, sd = 2.3;
  Eigen::VectorXd x(12);
  const Vec5 dy = (Vec5() << 0.02, -0.015, 0.03, -0.01, 0.012).finished();
  const Vec5 dyd = (Vec5() << -0.2, 0.1, 0.25, -0.3, 0.05).finished();
  x << r.position(s) + Eigen::VectorXd(dy), r.derivative(s) * sd + Eigen::VectorXd(dyd), s, sd;
  return x;
}

std::shared_ptr<const FeedbackLaw> pd_law() {
  return std::make_shared<const PdLaw>(PdLaw::second_order(5, 20.0));
}

TEST(TimeScaling, TorquesOfEq17SatisfyEq1) {
  const auto model = spring_model();
  const ReferenceMotion ref = test_support::make_reference(*model, {});
  for (const auto& law : {default_time_scaling_law(), pd_law()}) {
    const TimeScalingController c(model, ref, law);
    const Eigen::VectorXd x = perturbed_state(ref);
    const TimeScalingEvaluation e = c.evaluate(x);
    ASSERT_TRUE(e.ok()) << e.message;
    const Eigen::VectorXd q = x.head(5), qd = x.segment(5, 5), qdd = e.qdd;
    // Eq. (1): D q̈ + h + h_k = [Γ; 0]; all five rows, the fifth the unactuated one.
    const Eigen::VectorXd lhs = model->mass_matrix(q) * qdd + model->bias(q, qd) + model->spring_force(q);
    const double scale = model->bias(q, qd).cwiseAbs().maxCoeff();
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(lhs[i], e.torques[i], 1e-12 * scale);
    EXPECT_NEAR(lhs[4], 0.0, 1e-12 * scale);
    EXPECT_NEAR(e.unactuated_residual, 0.0, 1e-12 * scale);
  }
}

TEST(TimeScaling, MomentumRateObeysEq4) {
  // σ̇_A = d5 q̈ + (ḋ5) q̇ with ḋ5 by central differences along q̇ must equal m g x_g − K (q_a − q0)
  // (eq. (4)): an independent check of s̈ (16).
  const auto model = spring_model();
  const ReferenceMotion ref = test_support::make_reference(*model, {});
  const TimeScalingController c(model, ref, default_time_scaling_law());
  const Eigen::VectorXd x = perturbed_state(ref);
  const TimeScalingEvaluation e = c.evaluate(x);
  const Eigen::VectorXd q = x.head(5), qd = x.segment(5, 5), qdd = e.qdd;
  const double h = 1e-6;
  const Eigen::VectorXd qp = q + h * qd, qm = q - h * qd;
  const double d5dot_qd = (model->momentum_row(qp) - model->momentum_row(qm)).dot(qd) / (2 * h);
  const double sigma_dot = model->momentum_row(q).dot(qdd) + d5dot_qd;
  const double expected =
      model->total_mass() * model->gravity() * model->com(q).x() - model->spring_torque(q);
  EXPECT_NEAR(sigma_dot, expected, 1e-6 * std::abs(expected));
}

TEST(TimeScaling, OutputErrorIsTheLawsDoubleIntegrator) {
  // ÿ = q̈ − q^d' s̈ − q^d'' ṡ² = ψ(y, ẏ) (eqs. (13)-(14)).
  const auto model = spring_model();
  const ReferenceMotion ref = test_support::make_reference(*model, {});
  for (const auto& law : {default_time_scaling_law(), pd_law()}) {
    const TimeScalingController c(model, ref, law);
    const Eigen::VectorXd x = perturbed_state(ref);
    const TimeScalingEvaluation e = c.evaluate(x);
    const double s = x[10], sd = x[11];
    const Eigen::VectorXd yddot =
        Eigen::VectorXd(e.qdd) - ref.derivative(s) * e.sdd - ref.second_derivative(s) * sd * sd;
    Eigen::VectorXd psi;
    law->evaluate(Eigen::VectorXd(e.y), Eigen::VectorXd(e.ydot), psi);
    for (int i = 0; i < 5; ++i) EXPECT_NEAR(yddot[i], psi[i], 1e-9 * (1 + psi.cwiseAbs().maxCoeff()));
  }
}

TEST(TimeScaling, AdFlowAgainstCentralDifferences) {
  const auto model = spring_model();
  const ReferenceMotion ref = test_support::make_reference(*model, {});
  for (const auto& law : {default_time_scaling_law(), pd_law()}) {
    const TimeScalingController c(model, ref, law);
    const Eigen::VectorXd x = perturbed_state(ref);
    Eigen::Matrix<stride::hybrid::AutoDiff, Eigen::Dynamic, 1> xa(12), fa;
    for (int i = 0; i < 12; ++i) xa[i] = stride::hybrid::AutoDiff(x[i], 12, i);
    ASSERT_EQ(c.accelerations(xa, fa), TimeScalingStatus::kOk);
    for (int j = 0; j < 12; ++j) {
      const double h = 1e-6 * std::max(1.0, std::abs(x[j]));
      Eigen::VectorXd xp = x, xm = x, fp, fm;
      xp[j] += h;
      xm[j] -= h;
      c.accelerations<double>(xp, fp);
      c.accelerations<double>(xm, fm);
      const Eigen::VectorXd fd = (fp - fm) / (2 * h);
      for (int i = 0; i < 12; ++i) {
        const double ad = fa[i].derivatives().size() == 12 ? fa[i].derivatives()[j] : 0.0;
        EXPECT_NEAR(ad, fd[i], 1e-5 * (1 + std::abs(fd[i]))) << law->name() << " d f" << i << "/d x" << j;
      }
    }
  }
}

TEST(TimeScaling, SingularReferenceGivesAStatus) {
  const auto model = spring_model();
  ReferenceMotion flat;  // q^d(s) ≡ q^d(0): dq^d/ds = 0 everywhere, so d5 q^d' = 0
  flat.a.setZero();
  flat.a.col(0) = test_support::make_reference(*model, {}).position(0.0);
  const TimeScalingController c(model, flat, default_time_scaling_law());
  Eigen::VectorXd x = Eigen::VectorXd::Zero(12);
  x.head(5) = flat.position(0.0);
  x[11] = 1.0;
  const TimeScalingEvaluation e = c.evaluate(x);
  EXPECT_EQ(e.status, TimeScalingStatus::kSingular);
  EXPECT_FALSE(e.message.empty());
  EXPECT_TRUE(std::isnan(e.sdd));
  Eigen::VectorXd xdot;
  EXPECT_EQ(c.accelerations<double>(x, xdot), TimeScalingStatus::kSingular);
  EXPECT_TRUE(std::isnan(xdot[11]));
  EXPECT_EQ(xdot[10], 1.0);  // ṡ itself stays defined
}

TEST(TimeScaling, Misuse) {
  const auto model = spring_model();
  const ReferenceMotion ref = test_support::make_reference(*model, {});
  EXPECT_THROW(TimeScalingController(nullptr, ref, default_time_scaling_law()), std::invalid_argument);
  EXPECT_THROW(TimeScalingController(model, ref, nullptr), std::invalid_argument);
  EXPECT_THROW(TimeScalingController(model, ref, std::make_shared<const FiniteTimeLaw>(4, 0.05, 0.7)),
               std::invalid_argument);
  TimeScalingOptions bad;
  bad.singular_tolerance = -1.0;
  EXPECT_THROW(TimeScalingController(model, ref, default_time_scaling_law(), bad), std::invalid_argument);
  const TimeScalingController c(model, ref, default_time_scaling_law());
  EXPECT_THROW((void)c.evaluate(Eigen::VectorXd::Zero(10)), std::invalid_argument);
}

}  // namespace
