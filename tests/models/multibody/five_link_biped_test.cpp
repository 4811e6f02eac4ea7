// FiveLinkBiped (issue #5): Bauer2016 Table 1 geometry and the plastic impact with leg swap,
// Bauer2016 eqs. (13)-(18).

#include "stride/models/multibody/five_link_biped.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "stride/hybrid/simulator.hpp"

namespace mb = stride::models::multibody;
using mb::Matrix;
using mb::Vector;
using Vec2 = Eigen::Vector2d;

namespace {

constexpr double kPi = std::numbers::pi;

// Both feet on the ground: straight legs at ±0.25 rad from the vertical, trunk leaning
// forward 0.1 rad; the swing foot at x = 2 ℓ sin 0.25, y = 0 (ℓ = 0.892 m, leg length).
Vector double_support_configuration() {
  Vector q(5);
  q << kPi / 2 - 0.25, 0.0, 0.35, -kPi + 0.5, 0.0;
  return q;
}

// A pre-impact velocity with the body rotating forward about the stance foot (φ̇ < 0) and the
// swing foot moving down.
Vector pre_impact_velocity() {
  Vector qd(5);
  qd << -1.1, 0.3, 0.4, 1.2, -0.5;
  return qd;
}

}  // namespace

// Bauer2016 Table 1: m = 80.0 kg total (48.2 + 2·11.3 + 2·4.56 = 79.92 kg, as rounded in the
// table); standing on a straight leg, the centre-of-mass heights are the Table 1 distances
// (hip at ℓ_ls + ℓ_lt = 0.892 m).

/// The unactuated stance dynamics q̈ = M⁻¹(−c − g), state (q, q̇).
stride::hybrid::RhsFunction passive_stance_flow(std::shared_ptr<const mb::FiveLinkBiped> biped) {
  return [biped](double, stride::hybrid::VecRef x, stride::hybrid::VecOut dx) {
    thread_local auto ws = biped->stance().make_workspace();
    Eigen::Matrix<double, 5, 5> m;
    Eigen::Matrix<double, 5, 1> c, g;
    biped->stance().mass_matrix(x.head(5), ws, m);
    biped->stance().coriolis(x.head(5), x.tail(5), ws, c);
    biped->stance().gravity(x.head(5), ws, g);
    dx.head(5) = x.tail(5);
    dx.tail(5) = m.ldlt().solve(-(c + g));
  };
}

TEST(PlanarFiveLinkBiped, TableOneGeometry) {
  mb::FiveLinkBiped biped;
  auto ws = biped.stance().make_workspace();
  EXPECT_NEAR(biped.stance().total_mass(), 79.92, 1e-12);
  Vector q(5);
  q << kPi / 2, 0, 0, -kPi, 0;
  EXPECT_LT((biped.hip(q, ws) - Vec2(0, 0.892)).norm(), 1e-12);
  EXPECT_LT((biped.swing_foot(q, ws) - Vec2(0, 0)).norm(), 1e-12);
  const double y_com = (4.56 * (0.446 - 0.267) + 11.3 * (0.892 - 0.183) + 48.2 * (0.892 + 0.289) +
                        11.3 * (0.892 - 0.183) + 4.56 * (0.892 - 0.446 - 0.267)) /
                       79.92;
  EXPECT_NEAR(biped.stance().com_position(q, ws).y(), y_com, 1e-12);
  EXPECT_NEAR(biped.stance().com_position(q, ws).x(), 0.0, 1e-12);
  const Vec2 foot = biped.swing_foot(double_support_configuration(), ws);
  EXPECT_NEAR(foot.x(), 2 * 0.892 * std::sin(0.25), 1e-12);
  EXPECT_NEAR(foot.y(), 0.0, 1e-12);

  mb::FiveLinkBipedParams bad;
  bad.thigh_mass = -1;
  EXPECT_THROW(mb::FiveLinkBiped{bad}, std::invalid_argument);
  bad = {};
  bad.shank_com = 0.5;
  EXPECT_THROW(mb::FiveLinkBiped{bad}, std::invalid_argument);
}

// The leg swap is an involution: R² = I and R o + o ≡ 0 (mod 2π).
TEST(PlanarFiveLinkBiped, RelabelIsInvolution) {
  const auto r = mb::FiveLinkBiped::relabel_matrix();
  const auto o = mb::FiveLinkBiped::relabel_offset();
  EXPECT_LT((r * r - Eigen::Matrix<double, 5, 5>::Identity()).norm(), 1e-15);
  const Eigen::Matrix<double, 5, 1> twice = r * o + o;
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(std::remainder(twice(i), 2 * kPi), 0.0, 1e-14);
}

// Bauer2016 eqs. (14)-(18): after the impact the impacting foot is at rest, the angular momentum
// about it is unchanged (eq. 18), kinetic energy is lost (not gained), the impulse pushes up,
// and the relabeled state describes the same motion in the new stance model.
class PlanarFiveLinkBipedRobots : public ::testing::TestWithParam<bool> {};

TEST_P(PlanarFiveLinkBipedRobots, ImpactMapIdentities) {
  const mb::FiveLinkBipedParams params =
      GetParam() ? mb::FiveLinkBipedParams::rabbit() : mb::FiveLinkBipedParams{};
  mb::FiveLinkBiped biped(params);
  auto iws = biped.make_impact_workspace();
  auto result = mb::FiveLinkBiped::make_impact_result();
  auto ws = biped.augmented().make_workspace();
  auto wp = biped.stance().make_workspace();
  const Vector q = double_support_configuration();
  const Vector qd = pre_impact_velocity();
  const Vec2 foot_local(params.shank_length, 0);
  ASSERT_LT(biped.stance().point_velocity(q, qd, mb::kSwingShank, foot_local, wp).y(), 0.0);
  biped.impact(q, qd, iws, result);

  Vector qa(7), qa_minus(7);
  qa << 0, 0, q;
  qa_minus << 0, 0, qd;
  const Vec2 r2 = biped.augmented().point_position(qa, mb::kSwingShank, foot_local, ws);
  // Post-impact swing-foot velocity zero.
  EXPECT_LT(biped.augmented().point_velocity(qa, result.qa_dot_plus, mb::kSwingShank, foot_local, ws).norm(),
            1e-12);
  // Eq. (18): L2⁺ = L2⁻.
  const double l2_minus = biped.augmented().angular_momentum(qa, qa_minus, r2, ws);
  const double l2_plus = biped.augmented().angular_momentum(qa, result.qa_dot_plus, r2, ws);
  EXPECT_NEAR(l2_plus, l2_minus, 1e-12 * std::abs(l2_minus));
  // Same momentum in the relabeled stance model about its pin (the new stance foot).
  EXPECT_NEAR(biped.stance().angular_momentum(result.q_plus, result.qd_plus, Vec2::Zero(), wp), l2_minus,
              1e-12 * std::abs(l2_minus));
  // Energy: T⁻ equals the pinned model's, the loss is non-negative, and the relabeled state
  // carries exactly the post-impact kinetic energy.
  EXPECT_NEAR(result.kinetic_energy_before, biped.stance().kinetic_energy(q, qd, wp), 1e-12);
  EXPECT_GE(result.kinetic_energy_before - result.kinetic_energy_after, 0.0);
  EXPECT_GT(result.kinetic_energy_before - result.kinetic_energy_after, 1e-3);  // a real loss
  EXPECT_NEAR(biped.stance().kinetic_energy(result.q_plus, result.qd_plus, wp), result.kinetic_energy_after,
              1e-10);
  // Impulse on the landing foot points up (the foot was moving down).
  EXPECT_GT(result.impulse.y(), 0.0);
  // Impulse balance of linear momentum: m Δv_com = F̂2 (foot 1 carries no impulse, F1 = 0).
  Matrix jc(2, 7);
  biped.augmented().com_jacobian(qa, ws, jc);
  const Vec2 dp = biped.augmented().total_mass() * jc * (result.qa_dot_plus - qa_minus);
  EXPECT_LT((dp - result.impulse).norm(), 1e-10 * result.impulse.norm());

  // Relabeled geometry: seen from the new stance foot (old r2), the new swing foot is the old
  // stance foot, the hip and the trunk's CoM are where they were.
  EXPECT_LT((biped.swing_foot(result.q_plus, wp) - (-r2)).norm(), 1e-12);
  EXPECT_LT((biped.hip(result.q_plus, wp) - (biped.hip(q, wp) - r2)).norm(), 1e-12);
  const Vec2 trunk_com(params.trunk_com, 0);
  EXPECT_LT((biped.stance().point_position(result.q_plus, mb::kTrunk, trunk_com, wp) -
             (biped.stance().point_position(q, mb::kTrunk, trunk_com, wp) - r2))
                .norm(),
            1e-12);
  // Velocities after relabeling: every point moves as in the augmented model after impact.
  const Vec2 v_trunk_aug =
      biped.augmented().point_velocity(qa, result.qa_dot_plus, mb::kTrunk, trunk_com, ws);
  const Vec2 v_trunk_new =
      biped.stance().point_velocity(result.q_plus, result.qd_plus, mb::kTrunk, trunk_com, wp);
  EXPECT_LT((v_trunk_aug - v_trunk_new).norm(), 1e-12);
  const Vec2 v_old_stance_foot = result.qa_dot_plus.head(2);
  EXPECT_LT((biped.stance().point_velocity(result.q_plus, result.qd_plus, mb::kSwingShank, foot_local, wp) -
             v_old_stance_foot)
                .norm(),
            1e-12);

  Vector wrong(4);
  EXPECT_THROW(biped.impact(wrong, qd, iws, result), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(PlanarBipeds, PlanarFiveLinkBipedRobots, ::testing::Values(false, true),
                         [](const auto& info) {
                           return info.param ? std::string("rabbit") : std::string("bauer");
                         });

// RABBIT's tree from the same engine: total mass 17.1 + 2·6.8 + 2·3.2 = 37.1 kg (Farrell
// Table I), hip at 0.8 m standing, M(q) symmetric positive definite.
TEST(PlanarFiveLinkBiped, RabbitGeometry) {
  mb::FiveLinkBiped rabbit(mb::FiveLinkBipedParams::rabbit());
  auto ws = rabbit.stance().make_workspace();
  EXPECT_NEAR(rabbit.stance().total_mass(), 37.1, 1e-12);
  Vector q(5);
  q << kPi / 2, 0, 0, -kPi, 0;
  EXPECT_LT((rabbit.hip(q, ws) - Vec2(0, 0.8)).norm(), 1e-12);
  // Torso CoM 0.24 m above the hip.
  EXPECT_LT((rabbit.stance().point_position(q, mb::kTrunk, Vec2(0.24, 0), ws) - Vec2(0, 1.04)).norm(), 1e-12);
}

// Stance-foot reaction: at rest F1 = (0, m g); along a motion F1 = m (r̈_com − g) with r̈_com by
// central second differences of the CoM along q(t) = q0 + v t + ½ a t².
TEST(PlanarFiveLinkBiped, StanceForceMatchesNewton) {
  mb::FiveLinkBiped biped;
  auto wa = biped.augmented().make_workspace();
  auto wp = biped.stance().make_workspace();
  const double m = biped.stance().total_mass();
  Vector q(5), zero = Vector::Zero(5);
  q << kPi / 2, 0, 0, -kPi, 0;
  EXPECT_LT((biped.stance_force(q, zero, zero, wa) - Vec2(0, m * 9.81)).norm(), 1e-10);

  const Vector q0 = double_support_configuration();
  const Vector v = pre_impact_velocity();
  Vector a(5);
  a << 0.7, -2.0, 1.5, 3.0, -4.0;
  const double h = 1e-4;
  auto q_at = [&](double t) -> Vector { return q0 + v * t + 0.5 * a * t * t; };
  const Vec2 acc = (biped.stance().com_position(q_at(h), wp) - 2 * biped.stance().com_position(q_at(0), wp) +
                    biped.stance().com_position(q_at(-h), wp)) /
                   (h * h);
  const Vec2 expected = m * (acc - Vec2(0, -9.81));
  EXPECT_LT((biped.stance_force(q0, v, a, wa) - expected).norm(), 1e-5 * expected.norm());
}

TEST(PlanarFiveLinkBiped, ContactChecksNameViolations) {
  mb::FiveLinkBiped biped;
  auto wa = biped.augmented().make_workspace();
  auto wp = biped.stance().make_workspace();
  const mb::ContactLimits limits;
  std::vector<mb::ContactViolation> out;
  Vector q(5), zero = Vector::Zero(5);
  q << kPi / 2, 0.2, -0.2, -kPi + 0.1, -0.3;  // flexed knees, swing foot above ground
  biped.check_stance(0.5, q, zero, zero, limits, wa, out);
  EXPECT_TRUE(out.empty());
  // Leaning forward 0.5 rad and rotating down faster than gravity can pull it: the CoM's
  // downward acceleration exceeds g, so the foot would have to pull (F1y < 0).
  Vector lean = q;
  lean(0) = kPi / 2 - 0.5;
  Vector qdd = Vector::Zero(5);
  qdd(0) = -60.0;
  biped.check_stance(0.7, lean, zero, qdd, limits, wa, out);
  bool unilateral = false;
  for (const auto& v : out) unilateral = unilateral || (v.name == "stance_unilateral" && v.time == 0.7);
  EXPECT_TRUE(unilateral);
  out.clear();
  Vector hyper = q;
  hyper(1) = -0.05;
  hyper(4) = 0.05;
  biped.check_stance(1.0, hyper, zero, zero, limits, wa, out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].name, "stance_knee_hyperextension");
  EXPECT_EQ(out[1].name, "swing_knee_hyperextension");
  EXPECT_NEAR(out[0].value, -0.05, 1e-15);

  // Impact from the double-support state: foot on the ground; an impact computed with the swing
  // foot in the air is flagged (eq. 21).
  auto iws = biped.make_impact_workspace();
  auto result = mb::FiveLinkBiped::make_impact_result();
  out.clear();
  biped.impact(double_support_configuration(), pre_impact_velocity(), iws, result);
  biped.check_impact(2.0, double_support_configuration(), result, limits, wp, out);
  // This state satisfies all of eqs. (21)-(24): F̂2 = (−9.34, 28.79) N s, |F̂2x|/F̂2y = 0.32 < μ0,
  // and the old stance foot rises at 0.30 m/s.
  EXPECT_TRUE(out.empty()) << out.front().name;
  EXPECT_NEAR(result.impulse.x(), -9.3443, 1e-3);
  EXPECT_NEAR(result.impulse.y(), 28.7902, 1e-3);
  out.clear();
  biped.impact(q, pre_impact_velocity(), iws, result);
  biped.check_impact(3.0, q, result, limits, wp, out);
  bool off_ground = false;
  for (const auto& v : out) off_ground = off_ground || v.name == "impact_foot_off_ground";
  EXPECT_TRUE(off_ground);
}

// Bauer2016 eq. (2): L̇1 = −r_CoM,x m g about the stance foot when no torque acts at the foot.
// Checked along the passive motion (q̈ = −M⁻¹(c + G) at q0) by central differences of L1.
TEST_P(PlanarFiveLinkBipedRobots, AngularMomentumRateAboutStanceFoot) {
  const mb::FiveLinkBipedParams params =
      GetParam() ? mb::FiveLinkBipedParams::rabbit() : mb::FiveLinkBipedParams{};
  mb::FiveLinkBiped biped(params);
  const auto& tree = biped.stance();
  auto ws = tree.make_workspace();
  const Vector q0 = double_support_configuration();
  const Vector v = pre_impact_velocity();
  // Passive accelerations at q0: q̈ = −M⁻¹(c + G), so τ = 0.
  Matrix m(5, 5);
  Vector c(5), g(5);
  tree.mass_matrix(q0, ws, m);
  tree.coriolis(q0, v, ws, c);
  tree.gravity(q0, ws, g);
  const Vector a = m.ldlt().solve(-(c + g));
  const double h = 1e-5;
  auto l1 = [&](double t) {
    const Vector q = q0 + v * t + 0.5 * a * t * t;
    const Vector qd = v + a * t;
    return tree.angular_momentum(q, qd, Vec2::Zero(), ws);
  };
  const double l1_dot = (l1(h) - l1(-h)) / (2 * h);
  const double expected = -tree.com_position(q0, ws).x() * tree.total_mass() * params.gravity;
  EXPECT_NEAR(l1_dot, expected, 1e-6 * std::abs(expected));
  // Bauer2016 eq. (11): L1 is the momentum conjugate to the absolute angle (here q0, since
  // rotating the whole robot about the pin is a change of q0 alone): L1 = (M q̇)_0.
  EXPECT_NEAR(tree.angular_momentum(q0, v, Vec2::Zero(), ws), (m * v)(0), 1e-10 * std::abs((m * v)(0)));
}

// Bauer2016's coordinates: the map is invertible; the leg swap of eq. (17) is a pure swap of
// the legs' angles there (q1↔q2, q3↔q4) and equals our relabel map modulo 2π; M_B = Hᵀ M H does
// not depend on q_A = q5 (stated before eq. (3)); θ of eq. (8) is the hip→foot-1 line's angle
// from the downward vertical (equal thigh and shank, Table 1); L1 of eq. (11) from M̃ of eqs.
// (9)-(10) equals the angular momentum about foot 1.
TEST(PlanarFiveLinkBiped, BauerCoordinates) {
  mb::FiveLinkBiped biped;
  const auto& tree = biped.stance();
  auto ws = tree.make_workspace();
  const auto h = mb::FiveLinkBiped::bauer_to_tree_matrix();
  Vector qb(5), qbd(5);
  qb << 0.3, -0.4, -0.2, -0.6, 0.1;
  qbd << 0.5, -1.0, 0.7, 0.2, -0.8;
  const Vector qt = mb::FiveLinkBiped::tree_from_bauer(qb);
  EXPECT_LT((mb::FiveLinkBiped::bauer_from_tree(qt) - qb).norm(), 1e-14);

  Vector swapped(5);
  swapped << qb(1), qb(0), qb(3), qb(2), qb(4);
  const Vector via_bauer = mb::FiveLinkBiped::tree_from_bauer(swapped);
  const Vector via_tree = mb::FiveLinkBiped::relabel_matrix() * qt + mb::FiveLinkBiped::relabel_offset();
  // Exactly, not only modulo 2π: a controller on Bauer2016's joint angles sees no jump.
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(via_bauer(i) - via_tree(i), 0.0, 1e-13);

  auto mass_b = [&](const Vector& q) {
    Matrix m(5, 5);
    tree.mass_matrix(mb::FiveLinkBiped::tree_from_bauer(q), ws, m);
    return Matrix(h.transpose() * m * h);
  };
  Vector qb_shift = qb;
  qb_shift(4) += 0.9;
  EXPECT_LT((mass_b(qb) - mass_b(qb_shift)).norm(), 1e-12);

  // θ: the hip → stance-foot direction is −π/2 + θ (angle from +x).
  const double theta = mb::FiveLinkBiped::bauer_theta_row() * qb;
  const Vec2 foot_from_hip = -biped.hip(qt, ws);
  EXPECT_NEAR(std::atan2(foot_from_hip.y(), foot_from_hip.x()), -kPi / 2 + theta, 1e-12);

  // Eqs. (9)-(11): q̃ = H_B q_B with H_B = [I 0; c_θ], M̃ = H_B⁻ᵀ M_B H_B⁻¹, L1 = M̃[4,:] q̃̇.
  Matrix hb = Matrix::Identity(5, 5);
  hb.row(4) = mb::FiveLinkBiped::bauer_theta_row();
  const Matrix hb_inv = hb.inverse();
  const Matrix m_tilde = hb_inv.transpose() * mass_b(qb) * hb_inv;
  const Vector qtilde_dot = hb * qbd;
  const double l1 = m_tilde.row(4) * qtilde_dot;
  EXPECT_NEAR(tree.angular_momentum(qt, h * qbd, Vec2::Zero(), ws), l1, 1e-10 * std::abs(l1));
}

// The exact reset Jacobian ∂x⁺/∂x⁻ of the impact against central differences of the map.
TEST_P(PlanarFiveLinkBipedRobots, ImpactJacobianMatchesFiniteDifferences) {
  const mb::FiveLinkBipedParams params =
      GetParam() ? mb::FiveLinkBipedParams::rabbit() : mb::FiveLinkBipedParams{};
  mb::FiveLinkBiped biped(params);
  auto iws = biped.make_impact_workspace();
  auto result = mb::FiveLinkBiped::make_impact_result();
  Vector x(10);
  x << double_support_configuration(), pre_impact_velocity();
  Matrix jac(10, 10);
  biped.impact_jacobian(x.head(5), x.tail(5), iws, result, jac);
  auto reset = [&](const Vector& xx) {
    biped.impact(xx.head(5), xx.tail(5), iws, result);
    Vector out(10);
    out << result.q_plus, result.qd_plus;
    return out;
  };
  Matrix fd(10, 10);
  for (int j = 0; j < 10; ++j) {
    Vector e = Vector::Zero(10);
    e(j) = 1e-6;
    fd.col(j) = (reset(x + e) - reset(x - e)) / 2e-6;
  }
  EXPECT_LT((jac - fd).norm(), 1e-6 * fd.norm());
}

// The impact guard in a Stride HybridSystem: a passive biped (no torques) whose swing foot falls
// onto the ground fires "impact" (terminal here) at r2y = 0; the reset equals
// FiveLinkBiped::impact at the event state. The gradient matches finite differences of g.
TEST(PlanarFiveLinkBiped, ImpactGuardInHybridSystem) {
  auto biped = std::make_shared<const mb::FiveLinkBiped>();
  mb::Vector x0(10);
  // Swing foot slightly above the ground ahead of the hip, everything falling forward.
  x0 << kPi / 2 - 0.25, 0.0, 0.35, -kPi + 0.55, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0;
  auto guard = mb::make_impact_guard(biped, "stance");
  ASSERT_GT(guard.function(0.0, x0), 0.0);
  mb::Vector grad(10);
  guard.gradient(0.0, x0, grad);
  for (int j = 0; j < 10; ++j) {
    mb::Vector e = mb::Vector::Zero(10);
    e(j) = 1e-6;
    EXPECT_NEAR(grad(j), (guard.function(0.0, x0 + e) - guard.function(0.0, x0 - e)) / 2e-6, 1e-8);
  }
  guard.terminal = true;
  stride::hybrid::Mode mode;
  mode.name = "stance";
  mode.dimension = 10;
  mode.flow.rhs = passive_stance_flow(biped);
  mode.guards.push_back(guard);
  stride::hybrid::SimulatorOptions options;
  options.rtol = 1e-10;
  options.atol = 1e-12;
  stride::hybrid::Simulator sim(stride::hybrid::HybridSystem({mode}), options);
  const auto run = sim.run(0, 0.0, x0, 2.0);
  ASSERT_EQ(run.status.reason, stride::hybrid::StopReason::kTerminalEvent) << run.status.message;
  ASSERT_FALSE(run.trajectory.events.empty());
  const auto& ev = run.trajectory.events.front();
  auto iws = biped->make_impact_workspace();
  auto result = mb::FiveLinkBiped::make_impact_result();
  biped->impact(ev.state_before.head(5), ev.state_before.tail(5), iws, result);
  EXPECT_LT((run.final_state.head(5) - result.q_plus).norm(), 1e-12);
  EXPECT_LT((run.final_state.tail(5) - result.qd_plus).norm(), 1e-12);
  auto ws = biped->stance().make_workspace();
  EXPECT_NEAR(biped->swing_foot(ev.state_before.head(5), ws).y(), 0.0, 1e-8);
}

// Energy identity for both robots: the passive pinned biped (no torques, no ground) conserves
// T + V over 1 s of free motion, to 1e-9 relative (CVODE Adams, tolerances 1e-13).
TEST_P(PlanarFiveLinkBipedRobots, PassiveBipedConservesEnergy) {
  auto biped = std::make_shared<const mb::FiveLinkBiped>(GetParam() ? mb::FiveLinkBipedParams::rabbit()
                                                                    : mb::FiveLinkBipedParams{});
  stride::hybrid::Mode mode;
  mode.name = "free";
  mode.dimension = 10;
  mode.flow.rhs = passive_stance_flow(biped);
  stride::hybrid::SimulatorOptions options;
  options.cvode_method = stride::hybrid::CvodeMethod::kAdams;
  options.rtol = 1e-13;
  options.atol = 1e-13;
  options.record_dense_output = false;
  stride::hybrid::Simulator sim(stride::hybrid::HybridSystem({mode}), options);
  mb::Vector x0(10);
  x0 << double_support_configuration(), pre_impact_velocity();
  auto ws = biped->stance().make_workspace();
  auto energy = [&](const mb::Vector& x) {
    return biped->stance().kinetic_energy(x.head(5), x.tail(5), ws) +
           biped->stance().potential_energy(x.head(5), ws);
  };
  const auto run = sim.run(0, 0.0, x0, 1.0);
  ASSERT_TRUE(run.status.ok()) << run.status.message;
  EXPECT_NEAR(energy(run.final_state), energy(x0), 1e-9 * std::abs(energy(x0)));
}
