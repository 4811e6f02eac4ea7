// Impact invariance of Bézier virtual constraints (Bauer2016 eqs. (40)-(42)): with α_0, α_1, θ⁺
// from the end of the step, a synthetic linear impact map sends every pre-impact state on the
// constraint surface to a post-impact state on it, with a consistent velocity direction.
#include "stride/models/control/impact_invariance.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <stdexcept>

#include "stride/models/control/bezier_curve.hpp"
#include "stride/models/control/phase_variable.hpp"

namespace stride::models::control {
namespace {

struct Synthetic {
  Eigen::Matrix3d h;        // [H_0; c_θ]
  Eigen::Matrix3d delta_q;  // position map (relabelling with a sign)
  Eigen::MatrixXd delta_qdot(const Eigen::VectorXd& q) const {
    Eigen::Matrix3d d;
    d << 0.8, 0.1 * std::cos(q(0)), 0.0,  //
        0.2, 0.6, 0.1 * q(1),             //
        0.05, -0.1, 0.9;
    return d;
  }
  Synthetic() {
    h << 1.0, 0.2, 0.0,  //
        0.0, 1.0, -0.3,  //
        0.5, -0.5, 1.0;
    delta_q << 0.0, 1.0, 0.0,  //
        1.0, 0.0, 0.0,         //
        0.0, 0.0, -1.0;
  }
};

TEST(HzdImpactInvariance, PostImpactStateLiesOnTheConstraintSurface) {
  const Synthetic sys;
  const VelocityImpactMap map = [&](const Eigen::VectorXd& q) { return sys.delta_qdot(q); };
  for (int degree : {3, 4, 6}) {
    Eigen::MatrixXd free(2, degree - 1);  // α_2..α_M
    for (int j = 0; j < degree - 1; ++j) free.col(j) << 0.3 - 0.1 * j, -0.2 + 0.15 * j * j / degree;
    const double theta_minus = -0.25;
    ImpactInvariantStart start;
    const Eigen::MatrixXd alpha =
        impact_invariant_coefficients(sys.h, sys.delta_q, map, free, theta_minus, &start);
    ASSERT_EQ(alpha.cols(), degree + 1);
    ASSERT_GT(start.theta_dot_ratio, 0.0);
    const BezierCurve curve(alpha);
    const PhaseVariable phase(sys.h.row(2), start.theta_plus, theta_minus);
    const Eigen::MatrixXd h0 = sys.h.topRows(2);

    // Pre-impact state on the surface (eq. (40)), phase decreasing through θ⁻.
    const Eigen::VectorXd q_minus = pre_impact_configuration(sys.h, alpha.col(degree), theta_minus);
    EXPECT_NEAR(phase.s(q_minus), 1.0, 1e-14);
    EXPECT_LT((h0 * q_minus - curve.value(1.0)).norm(), 1e-14);
    const double theta_dot_minus = -0.7;
    const Eigen::Vector3d y_dot(curve.derivative(1.0)(0) * phase.ds_dtheta(),
                                curve.derivative(1.0)(1) * phase.ds_dtheta(), 1.0);
    const Eigen::VectorXd qdot_minus = sys.h.lu().solve(y_dot) * theta_dot_minus;

    // Synthetic impact.
    const Eigen::VectorXd q_plus = sys.delta_q * q_minus;
    const Eigen::VectorXd qdot_plus = sys.delta_qdot(q_minus) * qdot_minus;

    // On the constraint surface at the start of the step: s = 0, q_J = h_r(θ).
    EXPECT_NEAR(phase.theta(q_plus), start.theta_plus, 1e-14);
    EXPECT_NEAR(phase.s(q_plus), 0.0, 1e-13);
    EXPECT_LT((h0 * q_plus - curve.value(phase.s(q_plus))).norm(), 1e-13);
    EXPECT_LT((h0 * q_plus - start.alpha0).norm(), 1e-14);
    // Tangent to it: q̇_J = ∂h_r/∂θ θ̇, so the output derivative ẏ = q̇_J − ∂h_r/∂θ θ̇ vanishes.
    const double theta_dot_plus = phase.theta_dot(qdot_plus);
    const Eigen::VectorXd y_dot_plus =
        h0 * qdot_plus - curve.derivative(0.0) * phase.ds_dtheta() * theta_dot_plus;
    EXPECT_LT(y_dot_plus.norm(), 1e-13) << "degree " << degree;
    // Velocity direction: the phase keeps decreasing, at the reported rate.
    EXPECT_LT(theta_dot_plus, 0.0);
    EXPECT_NEAR(theta_dot_plus / theta_dot_minus, start.theta_dot_ratio, 1e-13);

    // A perturbed α_1 breaks the tangency (the test has teeth).
    Eigen::MatrixXd wrong = alpha;
    wrong(0, 1) += 1e-3;
    const BezierCurve wrong_curve(wrong);
    EXPECT_GT((h0 * qdot_plus - wrong_curve.derivative(0.0) * phase.ds_dtheta() * theta_dot_plus).norm(),
              1e-4);
  }
}

TEST(HzdImpactInvariance, IdentityImpactIsRejected) {
  // An identity impact map cannot move the phase, so θ⁺ = θ⁻ and the curve is undefined: rejected.
  const Synthetic sys;
  const Eigen::Matrix3d id = Eigen::Matrix3d::Identity();
  EXPECT_THROW(
      impact_invariant_start(sys.h, id, id, Eigen::Vector2d(0.1, 0.2), Eigen::Vector2d(0.0, 0.1), -0.3, 4),
      std::invalid_argument);
}

TEST(HzdImpactInvariance, Validation) {
  const Synthetic sys;
  const Eigen::Vector2d a(0.1, 0.2);
  const Eigen::MatrixXd dq = sys.delta_qdot(Eigen::Vector3d::Zero());
  EXPECT_NO_THROW(impact_invariant_start(sys.h, sys.delta_q, dq, a, a * 0.5, -0.3, 3));
  EXPECT_THROW(impact_invariant_start(sys.h, sys.delta_q, dq, a, a, -0.3, 2), std::invalid_argument);
  EXPECT_THROW(impact_invariant_start(Eigen::Matrix3d::Zero(), sys.delta_q, dq, a, a, -0.3, 4),
               std::invalid_argument);
  EXPECT_THROW(impact_invariant_start(sys.h, Eigen::Matrix2d::Identity(), dq, a, a, -0.3, 4),
               std::invalid_argument);
  EXPECT_THROW(impact_invariant_start(sys.h, sys.delta_q, dq, Eigen::Vector3d::Zero(), a, -0.3, 4),
               std::invalid_argument);
  // A velocity map that stops the phase.
  Eigen::Matrix3d stop = Eigen::Matrix3d::Zero();
  EXPECT_THROW(impact_invariant_start(sys.h, sys.delta_q, stop, a, a, -0.3, 4), std::invalid_argument);
  EXPECT_THROW(impact_invariant_coefficients(sys.h, sys.delta_q, VelocityImpactMap{},
                                             Eigen::MatrixXd::Zero(2, 3), -0.3),
               std::invalid_argument);
  EXPECT_THROW(impact_invariant_coefficients(
                   sys.h, sys.delta_q, [&](const Eigen::VectorXd& q) { return sys.delta_qdot(q); },
                   Eigen::MatrixXd::Zero(2, 1), -0.3),
               std::invalid_argument);
}

}  // namespace
}  // namespace stride::models::control
