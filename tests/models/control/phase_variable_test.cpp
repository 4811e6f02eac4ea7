// Phase variable θ = c·q and its normalization s = (θ − θ⁺)/(θ⁻ − θ⁺) (Bauer2016 eq. (37)).
#include "stride/models/control/phase_variable.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace stride::models::control {
namespace {

TEST(PhaseVariable, ThetaAndNormalization) {
  // A decreasing phase as in Bauer2016 (θ⁺ > θ⁻).
  const PhaseVariable p(Eigen::RowVector3d(0.0, -1.0, -0.5), 0.3, -0.2);
  EXPECT_EQ(p.dimension(), 3);
  const Eigen::Vector3d q(2.0, 0.1, 0.4);  // θ = −0.1 − 0.2 = −0.3
  EXPECT_NEAR(p.theta(q), -0.3, 1e-15);
  EXPECT_NEAR(p.s(q), (-0.3 - 0.3) / (-0.2 - 0.3), 1e-15);  // 1.2: s outside [0, 1] is allowed
  EXPECT_NEAR(p.s_of_theta(0.3), 0.0, 1e-15);
  EXPECT_NEAR(p.s_of_theta(-0.2), 1.0, 1e-15);
  EXPECT_NEAR(p.theta_of_s(p.s_of_theta(0.123)), 0.123, 1e-15);
  EXPECT_NEAR(p.ds_dtheta(), -2.0, 1e-15);
}

TEST(PhaseVariable, GradientMatchesFiniteDifferences) {
  const PhaseVariable p(Eigen::RowVector4d(1.0, -0.5, 0.25, 2.0), 0.1, 0.9);
  const Eigen::Vector4d q(0.3, -0.2, 0.5, 0.05);
  const Eigen::RowVectorXd g = p.ds_dq();
  const double h = 1e-6;
  for (int i = 0; i < 4; ++i) {
    Eigen::Vector4d qp = q, qm = q;
    qp(i) += h;
    qm(i) -= h;
    EXPECT_NEAR(g(i), (p.s(qp) - p.s(qm)) / (2 * h), 1e-9);
  }
  const Eigen::Vector4d qdot(1.0, 2.0, -1.0, 0.5);
  EXPECT_NEAR(p.s_dot(qdot), g.dot(qdot), 1e-15);
  EXPECT_NEAR(p.theta_dot(qdot), p.c().dot(qdot), 1e-15);
}

TEST(PhaseVariable, Validation) {
  EXPECT_THROW(PhaseVariable(Eigen::RowVector2d(1.0, 0.0), 0.2, 0.2), std::invalid_argument);
  EXPECT_THROW(PhaseVariable(Eigen::RowVector2d(0.0, 0.0), 0.2, 0.1), std::invalid_argument);
  EXPECT_THROW(PhaseVariable(Eigen::RowVectorXd(0), 0.2, 0.1), std::invalid_argument);
  EXPECT_THROW(PhaseVariable(Eigen::RowVector2d(1.0, 0.0), std::nan(""), 0.1), std::invalid_argument);
  const PhaseVariable p(Eigen::RowVector2d(1.0, 0.0), 0.2, 0.1);
  EXPECT_THROW(p.theta(Eigen::Vector3d::Zero()), std::invalid_argument);
  EXPECT_THROW(p.s_dot(Eigen::Vector3d::Zero()), std::invalid_argument);
}

}  // namespace
}  // namespace stride::models::control
