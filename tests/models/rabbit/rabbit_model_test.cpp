// RABBIT with massless feet and ankle springs (Farrell Sec. II): geometry of the coordinates,
// eqs. (3)-(4), (6), (8), (11) and (32) against hand calculations and independent identities.
#include "stride/models/rabbit/rabbit_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace {

using std::numbers::pi;
using stride::models::rabbit::Mat5;
using stride::models::rabbit::RabbitModel;
using stride::models::rabbit::RabbitParams;
using stride::models::rabbit::Vec5;

RabbitModel spring_model(double k = 50.0, double q0 = 3.3) {
  RabbitParams p;
  p.stiffness = k;
  p.offset = q0;
  return RabbitModel(p);
}

// A walking-like posture: stance leg behind the hip, swing leg ahead, knees flexed, torso leaning.
Vec5 posture() { return (Vec5() << 2.95, 0.35, 3.45, 0.25, 0.1).finished(); }

TEST(RabbitModel, UprightStandingGeometry) {
  const RabbitModel m;
  const Eigen::VectorXd q = (Vec5() << pi, 0.0, pi, 0.0, 0.0).finished();
  EXPECT_NEAR(m.hip(q).x(), 0.0, 1e-14);
  EXPECT_NEAR(m.hip(q).y(), 0.8, 1e-14);  // tibia + femur, Farrell Table I
  EXPECT_NEAR(m.head(q).y(), 0.8 + 0.63, 1e-14);
  EXPECT_NEAR(m.swing_ankle(q).norm(), 0.0, 1e-14);
  EXPECT_NEAR(RabbitModel::tibia_angle(Eigen::VectorXd(q)), pi, 0.0);
  EXPECT_NEAR(m.total_mass(), 17.1 + 2 * 6.8 + 2 * 3.2, 1e-12);
}

TEST(RabbitModel, ClockwiseAnglesWalkingTowardsPlusX) {
  const RabbitModel m;
  // Stance tibia leaning back (q_a > π, ankle behind the knee) puts the knee ahead of A.
  const Eigen::VectorXd q = (Vec5() << pi, 0.2, pi, 0.0, 0.0).finished();
  EXPECT_NEAR(m.stance_knee(q).x(), 0.4 * std::sin(0.2), 1e-14);
  // Knee flexion (q2 > 0) with a vertical femur: the knee is ahead of the hip-ankle line.
  const Eigen::VectorXd q2 = (Vec5() << pi - 0.2, 0.4, pi, 0.0, 0.0).finished();
  EXPECT_GT(m.stance_knee(q2).x(), m.hip(q2).x());
}

TEST(RabbitModel, MomentumRowIsClockwiseAngularMomentumAboutA) {
  const RabbitModel m = spring_model();
  const Eigen::VectorXd q = posture();
  const Eigen::VectorXd qd = (Vec5() << 0.3, -1.1, 0.7, 2.0, -0.4).finished();
  auto ws = m.tree().make_workspace();
  const double ccw = m.tree().angular_momentum(q, qd, Eigen::Vector2d::Zero(), ws);
  EXPECT_NEAR(m.momentum_row(q).dot(qd), -ccw, 1e-12);
}

// Eq. (4): along any motion of eq. (1) (any torques Γ), σ̇_A = m g (x_g − x_A) − K (q_a − q0);
// σ̇_A by central differences in time of σ_A = d5(q) q̇.
TEST(RabbitModel, Equation4HoldsForAnyTorques) {
  const RabbitModel m = spring_model(40.0, 3.25);
  const Eigen::VectorXd q = posture();
  const Eigen::VectorXd qd = (Vec5() << 0.3, -1.1, 0.7, 2.0, -0.4).finished();
  Eigen::VectorXd u = Eigen::VectorXd::Zero(5);
  u.head(4) << 12.0, -30.0, 5.0, 20.0;
  const Eigen::MatrixXd d = m.mass_matrix(q);
  const Eigen::VectorXd qdd = d.partialPivLu().solve(u - m.bias(q, qd) - m.spring_force(q));
  const double h = 1e-5;
  auto sigma = [&](double t) {
    const Eigen::VectorXd qt = q + qd * t + qdd * (0.5 * t * t);
    const Eigen::VectorXd qdt = qd + qdd * t;
    return m.momentum_row(qt).dot(qdt);
  };
  const double sigma_dot = (sigma(h) - sigma(-h)) / (2 * h);
  const double expected = m.total_mass() * m.gravity() * m.com(q).x() - m.spring_torque(q);
  EXPECT_NEAR(sigma_dot, expected, 1e-6 * std::abs(expected) + 1e-7);
  // L of eq. (15): d5 q̈ + L = 0.
  EXPECT_NEAR(m.momentum_row(q).dot(qdd) + m.unactuated_bias(q, qd), 0.0, 1e-9);
}

// Static hand calculation: at rest (q̇ = q̈ = 0) the reaction is (0, m g), and when the spring
// balances gravity about A (m g x_g = K (q_a − q0), σ̇_A = 0) the FRI of eq. (6) is under the
// centre of mass: l = x_g.
TEST(RabbitModel, FootRotationIndicatorAtStaticBalanceIsUnderTheCentreOfMass) {
  const Eigen::VectorXd q = posture();
  const RabbitModel probe;
  const double k = 60.0;
  const double mg = probe.total_mass() * probe.gravity();
  const double q0 = RabbitModel::tibia_angle(q) - mg * probe.com(q).x() / k;
  const RabbitModel m = spring_model(k, q0);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(5);
  const Eigen::Vector2d r = m.ground_reaction(q, zero, zero);
  EXPECT_NEAR(r.x(), 0.0, 1e-12);
  EXPECT_NEAR(r.y(), mg, 1e-10);
  EXPECT_NEAR(m.foot_rotation_indicator(q, r.y()), m.com(q).x(), 1e-12);
}

// Eq. (8) against the centre of mass's second time derivative by differences.
TEST(RabbitModel, GroundReactionIsMassTimesCentreOfMassAcceleration) {
  const RabbitModel m;
  const Eigen::VectorXd q = posture();
  const Eigen::VectorXd qd = (Vec5() << 0.3, -1.1, 0.7, 2.0, -0.4).finished();
  const Eigen::VectorXd qdd = (Vec5() << 1.0, 2.0, -3.0, 0.5, 0.2).finished();
  const double h = 1e-4;
  auto com = [&](double t) -> Eigen::Vector2d {
    return m.com(Eigen::VectorXd(q + qd * t + qdd * (0.5 * t * t)));
  };
  const Eigen::Vector2d acc = (com(h) - 2 * com(0.0) + com(-h)) / (h * h);
  const Eigen::Vector2d expected = m.total_mass() * (acc + Eigen::Vector2d(0.0, m.gravity()));
  EXPECT_NEAR((m.ground_reaction(q, qd, qdd) - expected).norm(), 0.0, 1e-4);
}

// A double-support configuration: both ankles on the ground, swing leg ahead.
Vec5 double_support() {
  // Straight legs at ±0.3 rad from the vertical, torso upright: q_a = π + 0.3 (stance behind).
  return (Vec5() << pi + 0.3, 0.0, pi - 0.3, 0.0, 0.0).finished();
}

TEST(RabbitModel, ImpactConservesMomentumAboutTheNewContact) {
  const RabbitModel m = spring_model();
  const Vec5 q = double_support();
  EXPECT_NEAR(m.swing_ankle(Eigen::VectorXd(q)).y(), 0.0, 1e-14);
  const Vec5 qd = (Vec5() << 0.4, 0.1, -1.5, 0.8, 0.9).finished();
  const auto r = m.impact(q, qd);
  // Eq. (11): σ_A⁺ = σ_A⁻ + m (x_P − x_A) ż_g⁻.
  const Eigen::VectorXd qv = q;
  const double x_p = m.swing_ankle(qv).x();
  const double zg_dot = (m.com_jacobian(qv) * Eigen::VectorXd(qd))(1);
  EXPECT_NEAR(r.momentum_minus, m.momentum_row(qv).dot(Eigen::VectorXd(qd)), 1e-12);
  EXPECT_NEAR(r.momentum_plus, r.momentum_minus + m.total_mass() * x_p * zg_dot, 1e-10);
  // After the swap, σ_A⁺ is d5(q⁺) q̇⁺ about the new stance ankle.
  EXPECT_NEAR(m.momentum_row(Eigen::VectorXd(r.q_plus)).dot(Eigen::VectorXd(r.qd_plus)), r.momentum_plus,
              1e-10);
  // The new stance foot is at rest: in the new labels its ankle is the origin of a pinned tree,
  // so the old stance ankle's velocity is the new swing ankle's.
  const Eigen::Vector2d v_swing =
      m.swing_ankle_jacobian(Eigen::VectorXd(r.q_plus)) * Eigen::VectorXd(r.qd_plus);
  EXPECT_NEAR(v_swing.y(), r.liftoff_velocity, 1e-10);
  // The templated map gives the same velocities.
  const Eigen::MatrixXd map = m.impact_velocity_map(Eigen::VectorXd(q));
  EXPECT_NEAR((map * qd - r.qd_plus).norm(), 0.0, 1e-12);
  EXPECT_EQ(r.q_plus, RabbitModel::swap_matrix() * q);
}

// Eq. (32) against the moment balance about A (hand calculation): with no horizontal swing-foot
// force, F_sw x_P = m g x_g − K (q_a − q0), and the torques balance gravity and the spring.
TEST(RabbitModel, StandingTorquesBalanceMomentsAboutTheStanceAnkle) {
  const RabbitModel m = spring_model(50.0, 3.3);
  const Vec5 q = (Vec5() << pi + 0.25, 0.1, pi - 0.35, 0.15, 0.05).finished();
  // Put the swing ankle on the ground by adjusting nothing: use its actual height as a check.
  const Eigen::VectorXd qv = q;
  const auto s = m.standing_torques(q);
  const double mg = m.total_mass() * m.gravity();
  const double x_p = m.swing_ankle(qv).x();
  EXPECT_NEAR(s.swing_force, (mg * m.com(qv).x() - m.spring_torque(qv)) / x_p, 1e-9);
  // Virtual work: Γ_s·δq_J = δV + δP_k − F_sw δz_P for every joint variation δq_J.
  const Eigen::VectorXd g = m.tree().gravity(qv) + m.spring_force(qv);
  const Eigen::MatrixXd j = m.swing_ankle_jacobian(qv);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(s.torques[i], g[i] - j(1, i) * s.swing_force, 1e-10);
}

TEST(RabbitModel, RejectsBadParameters) {
  RabbitParams p;
  p.stiffness = -1.0;
  EXPECT_THROW(RabbitModel{p}, std::invalid_argument);
  p.stiffness = 10.0;
  p.offset = std::nan("");
  EXPECT_THROW(RabbitModel{p}, std::invalid_argument);
  const RabbitModel m;
  Vec5 bad = double_support();
  bad[2] = std::nan("");
  EXPECT_THROW((void)m.impact(bad, Vec5::Zero()), std::invalid_argument);
}

}  // namespace
