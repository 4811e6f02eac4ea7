// Bauer2016's swing-leg pendulum (Sec. 4.1, eq. (81)): the straight leg by hand, the
// parallel-axis theorem, the inertia about the hip against the 5-link tree's mass matrix, the
// averaging, and the paper's eigenfrequencies 0.672 Hz / 4.44 Hz bracketed by the leg's
// straight and flexed configurations.
#include "stride/models/bauer/swing_leg.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "stride/models/multibody/five_link_biped.hpp"

namespace stride::models::bauer {
namespace {

constexpr double kPi = std::numbers::pi;
using multibody::FiveLinkBipedParams;

TEST(BauerSwingLeg, StraightLegByHand) {
  const FiveLinkBipedParams p;  // Table 1
  const SwingLegPendulum leg = swing_leg_pendulum(p, 0.0);
  const double m = 11.3 + 4.56;
  const double r = (11.3 * 0.183 + 4.56 * (0.446 + 0.267)) / m;
  const double j = 0.244 + 0.126 + 11.3 * std::pow(0.183 - r, 2) + 4.56 * std::pow(0.446 + 0.267 - r, 2);
  EXPECT_DOUBLE_EQ(leg.mass, m);
  EXPECT_NEAR(leg.com_distance, r, 1e-15);
  EXPECT_NEAR(leg.inertia, j, 1e-14);
  EXPECT_NEAR(leg.com_distance, 0.33538, 1e-5);
  // Eq. (81) by hand, no hip spring and Table 3's k = 2250 N m/rad (ls_ls acting at the hip).
  const double jh = j + m * r * r;
  EXPECT_NEAR(swing_leg_eigenfrequency(leg, 9.81, 0.0), std::sqrt(m * 9.81 * r / jh) / (2 * kPi), 1e-14);
  EXPECT_NEAR(swing_leg_eigenfrequency(leg, 9.81, 2250.0),
              std::sqrt((m * 9.81 * r + 2250.0) / jh) / (2 * kPi), 1e-14);
}

// Parallel axis: J_l + m r_l² = J_lt + m_lt r_lt² + J_ls + m_ls |ℓ_lt e_t + r_ls e_s|² about the
// hip (law of cosines), and it equals the tree's M(3,3) (the swing-thigh coordinate rotates the
// swing thigh and shank about the hip) at any configuration with that swing knee angle.
TEST(BauerSwingLeg, InertiaAboutTheHipMatchesTheTreeMassMatrix) {
  const FiveLinkBipedParams p;
  const multibody::FiveLinkBiped biped(p);
  auto ws = biped.stance().make_workspace();
  Eigen::MatrixXd mm(5, 5);
  for (double knee : {0.0, -0.3, -0.9, -1.6, 0.1}) {
    const SwingLegPendulum leg = swing_leg_pendulum(p, knee);
    const double hip = leg.inertia + leg.mass * leg.com_distance * leg.com_distance;
    const double by_hand = p.thigh_inertia + p.thigh_mass * p.thigh_com * p.thigh_com + p.shank_inertia +
                           p.shank_mass * (p.thigh_length * p.thigh_length + p.shank_com * p.shank_com +
                                           2 * p.thigh_length * p.shank_com * std::cos(knee));
    EXPECT_NEAR(hip, by_hand, 1e-13) << knee;
    Eigen::Matrix<double, 5, 1> qb;
    qb << 0.15, -0.4, -0.2, knee, 0.05;
    biped.stance().mass_matrix(multibody::FiveLinkBiped::tree_from_bauer(qb), ws, mm);
    EXPECT_NEAR(mm(3, 3), hip, 1e-12) << knee;
    // The centre of mass lies inside the triangle hip-knee-foot: r_l ≤ r_l(straight).
    EXPECT_LE(leg.com_distance, swing_leg_pendulum(p, 0.0).com_distance + 1e-15);
  }
  // Symmetric in the knee angle (a mirror image of the leg).
  const auto a = swing_leg_pendulum(p, -0.7), b = swing_leg_pendulum(p, 0.7);
  EXPECT_NEAR(a.com_distance, b.com_distance, 1e-15);
  EXPECT_NEAR(a.inertia, b.inertia, 1e-14);
}

TEST(BauerSwingLeg, AveragesWithWeights) {
  const FiveLinkBipedParams p;
  Eigen::VectorXd knees(3), w(3);
  knees << 0.0, -0.5, -1.1;
  w << 1.0, 2.0, 0.0;
  const SwingLegPendulum mean = average_swing_leg(p, knees, w);
  const auto l0 = swing_leg_pendulum(p, 0.0), l1 = swing_leg_pendulum(p, -0.5);
  EXPECT_NEAR(mean.mass, 15.86, 1e-13);
  EXPECT_NEAR(mean.com_distance, (l0.com_distance + 2 * l1.com_distance) / 3, 1e-15);
  EXPECT_NEAR(mean.inertia, (l0.inertia + 2 * l1.inertia) / 3, 1e-15);
  EXPECT_THROW((void)average_swing_leg(p, knees, Eigen::VectorXd::Zero(3)), std::invalid_argument);
  EXPECT_THROW((void)average_swing_leg(p, knees, Eigen::VectorXd::Ones(2)), std::invalid_argument);
  w(1) = -1.0;
  EXPECT_THROW((void)average_swing_leg(p, knees, w), std::invalid_argument);
  EXPECT_THROW((void)swing_leg_pendulum(p, NAN), std::invalid_argument);
  EXPECT_THROW((void)swing_leg_eigenfrequency(l0, 9.81, -1.0), std::invalid_argument);
  EXPECT_THROW((void)swing_leg_eigenfrequency(SwingLegPendulum{}, 9.81, 0.0), std::invalid_argument);
}

// Bauer2016 Sec. 4.1: f_SM0 = 0.672 Hz without and 4.44 Hz with the ls_ls coupling
// (k_l,l = 2250 N m/rad) at 2.3 m/s, from the leg averaged over a step. Flexing the knee lowers
// J_l + m r² faster than m g r, so f rises with flexion; both published values lie between the
// straight leg and a knee flexed 1 rad (57°), and the straight leg is within 3 % below each.
TEST(BauerSwingLeg, PaperEigenfrequenciesAreBracketedByTheLegsRange) {
  const FiveLinkBipedParams p;
  const auto straight = swing_leg_pendulum(p, 0.0), flexed = swing_leg_pendulum(p, -1.0);
  const double f0 = swing_leg_eigenfrequency(straight, p.gravity, 0.0);
  const double f1 = swing_leg_eigenfrequency(flexed, p.gravity, 0.0);
  EXPECT_LT(f0, 0.672);
  EXPECT_GT(f1, 0.672);
  EXPECT_GT(f0, 0.97 * 0.672);
  const double k0 = swing_leg_eigenfrequency(straight, p.gravity, 2250.0);
  const double k1 = swing_leg_eigenfrequency(flexed, p.gravity, 2250.0);
  EXPECT_LT(k0, 4.44);
  EXPECT_GT(k1, 4.44);
  EXPECT_GT(k0, 0.97 * 4.44);
}

}  // namespace
}  // namespace stride::models::bauer
