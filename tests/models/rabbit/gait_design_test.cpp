// Farrell Sec. V-A: the reference motion from the 15 parameters (eqs. (12), (29), (30)), checked
// against its defining conditions, the model's forward kinematics and central differences.
#include "stride/models/rabbit/gait_design.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace {

using namespace stride::models::rabbit;
namespace gi = stride::models::rabbit::gait_index;

// A parameter vector away from the seed's symmetric choices (all entries different).
Eigen::VectorXd parameters() {
  const RabbitModel model;
  Eigen::VectorXd p = seed_parameters(model, 1.25);
  p[gi::kHipX] = 0.21;
  p[gi::kHipZ] = 0.7;
  p[gi::kTorso] = 0.13;
  p.segment(gi::kFinalVelocity, 5) << 0.8, -0.2, 0.3, -1.2, 0.05;
  p[gi::kAlpha] = 0.9;
  return p;
}

TEST(RabbitGaitDesign, FinalConfigurationPutsHipAndAnklesWhereAsked) {
  const RabbitModel model;
  const Eigen::VectorXd q = final_configuration<double>(model, 0.47, 0.22, 0.71, 0.12);
  EXPECT_NEAR(model.hip<double>(q).x(), 0.22, 1e-14);
  EXPECT_NEAR(model.hip<double>(q).y(), 0.71, 1e-14);
  EXPECT_NEAR(model.swing_ankle<double>(q).x(), 0.47, 1e-14);
  EXPECT_NEAR(model.swing_ankle<double>(q).y(), 0.0, 1e-14);
  EXPECT_NEAR(q[4], 0.12, 0.0);
  // Knees flexed (q2, q4 > 0: legs shorter than 0.8 m) and FORWARD of the hip-ankle lines
  // (cross product of hip → ankle and hip → knee is clockwise, i.e. the knee is ahead).
  EXPECT_GT(q[1], 0.0);
  EXPECT_GT(q[3], 0.0);
  const Eigen::Vector2d hip = model.hip<double>(q);
  auto ahead = [&](const Eigen::Vector2d& ankle, const Eigen::Vector2d& knee) {
    const Eigen::Vector2d a = ankle - hip, k = knee - hip;
    return a.x() * k.y() - a.y() * k.x();  // > 0: knee on the +x side of a downward line
  };
  EXPECT_GT(ahead(Eigen::Vector2d::Zero(), model.stance_knee<double>(q)), 0.0);
  EXPECT_GT(ahead(model.swing_ankle<double>(q), model.swing_knee<double>(q)), 0.0);
  EXPECT_NEAR((model.stance_knee<double>(q) - hip).norm(), 0.4, 1e-14);  // femur, Table I
}

TEST(RabbitGaitDesign, UnreachableAnkleThrows) {
  const RabbitModel model;
  EXPECT_THROW(final_configuration<double>(model, 0.5, 0.0, 0.79, 0.0),
               std::invalid_argument);  // |P − H| > 0.8
  EXPECT_NO_THROW(final_configuration<double>(model, 0.5, 0.0, 0.79, 0.0, true));
}

TEST(RabbitGaitDesign, ConfigurationFromPointsPlacesTheSwingAnkle) {
  const RabbitModel model;
  const Vec5 q = configuration_from_points(model, 0.03, 0.76, -0.05, 0.08, 0.1);
  EXPECT_NEAR(model.hip<double>(Eigen::VectorXd(q)).x(), 0.03, 1e-14);
  EXPECT_NEAR(model.swing_ankle<double>(Eigen::VectorXd(q)).x(), -0.05, 1e-14);
  EXPECT_NEAR(model.swing_ankle<double>(Eigen::VectorXd(q)).y(), 0.08, 1e-14);
}

TEST(RabbitGaitDesign, ReferenceMeetsItsFiveConditionsAndEquation12) {
  const RabbitModel model;
  const Eigen::VectorXd p = parameters();
  const ReferenceMotion ref = reference_from_parameters<double>(model, p);
  const Eigen::VectorXd q0 = ref.position(0.0), q1 = ref.position(1.0);
  EXPECT_NEAR((q0 - RabbitModel::swap_matrix() * q1).norm(), 0.0, 1e-13);                    // eq. (30)
  EXPECT_NEAR((ref.position(0.5) - p.segment(gi::kIntermediate, 5)).norm(), 0.0, 1e-13);     // q_int
  EXPECT_NEAR((ref.derivative(1.0) - p.segment(gi::kFinalVelocity, 5)).norm(), 0.0, 1e-12);  // dq_f/ds
  // eq. (12): the post-impact velocity of the model's impact with q̇⁻ = dq_f/ds ṡ⁻ is dq_i/ds ṡ⁺,
  // ṡ⁺ = ṡ⁻/α.
  const double sdot_minus = 1.7;
  const RabbitImpact imp = model.impact(q1, ref.derivative(1.0) * sdot_minus);
  EXPECT_NEAR((imp.qd_plus - ref.derivative(0.0) * (sdot_minus / p[gi::kAlpha])).norm(), 0.0, 1e-11);
  // Both ankles on the ground at s = 0 and 1; hip at (x_hf, z_hf) at s = 1.
  for (const Eigen::VectorXd& q : {q0, q1}) EXPECT_NEAR(model.swing_ankle<double>(q).y(), 0.0, 1e-13);
  EXPECT_NEAR(model.swing_ankle<double>(q1).x(), p[gi::kStepLength], 1e-13);
  EXPECT_NEAR(model.swing_ankle<double>(q0).x(), -p[gi::kStepLength], 1e-13);
  EXPECT_NEAR(model.hip<double>(q1).x(), p[gi::kHipX], 1e-13);
  EXPECT_NEAR(model.hip<double>(q1).y(), p[gi::kHipZ], 1e-13);
  EXPECT_NEAR(model.hip<double>(q0).x(), p[gi::kHipX] - p[gi::kStepLength], 1e-13);
}

// Forward AD (GaitAutoDiff) through atan2/acos and the impact map against central differences.
TEST(RabbitGaitDesign, AdCoefficientsMatchCentralDifferences) {
  const RabbitModel model;
  const Eigen::VectorXd p = parameters();
  VectorS<GaitAutoDiff> pa(15);
  for (int i = 0; i < 15; ++i) pa[i] = GaitAutoDiff(p[i], kMaxGaitParameters, i);
  const PolynomialReference<GaitAutoDiff> ra = reference_from_parameters<GaitAutoDiff>(model, pa);
  const ReferenceMotion r0 = reference_from_parameters<double>(model, p);
  for (int i = 0; i < 15; ++i) {
    const double h = 1e-6;
    Eigen::VectorXd pp = p, pm = p;
    pp[i] += h;
    pm[i] -= h;
    const Eigen::Matrix<double, 5, 5> fd =
        (reference_from_parameters<double>(model, pp).a - reference_from_parameters<double>(model, pm).a) /
        (2 * h);
    for (int j = 0; j < 5; ++j)
      for (int k = 0; k < 5; ++k) {
        EXPECT_NEAR(ra.a(j, k).value(), r0.a(j, k), 1e-14);
        EXPECT_NEAR(ra.a(j, k).derivatives()[i], fd(j, k), 1e-6 * (1.0 + std::abs(fd(j, k))))
            << "parameter " << i << " coefficient " << j << "," << k;
      }
  }
}

TEST(RabbitGaitDesign, RejectsShortParameterVectors) {
  const RabbitModel model;
  EXPECT_THROW(reference_from_parameters<double>(model, Eigen::VectorXd::Zero(14)), std::invalid_argument);
  EXPECT_THROW(seed_parameters(model, -1.0), std::invalid_argument);
  GaitSeedSpec bad;
  bad.hip_height = 0.78;  // + mid_rise 0.04 ≥ 0.8 m: the mid-step stance leg cannot reach
  EXPECT_THROW(seed_parameters(model, bad), std::invalid_argument);
}

// The seeds are what their spec says: impact at (step, step/2, z_hf, torso), the mid-step swing
// ankle under the hip at the clearance, and eq. (12) (with the fitted α) by construction.
TEST(RabbitGaitDesign, SeedFamilyFollowsItsSpecs) {
  const RabbitModel model;
  const std::vector<Eigen::VectorXd> seeds = seed_family(model);
  ASSERT_EQ(seeds.size(), 12u);
  for (const Eigen::VectorXd& p : seeds) {
    EXPECT_NEAR(p[gi::kHipX], 0.5 * p[gi::kStepLength], 1e-15);
    const ReferenceMotion ref = reference_from_parameters<double>(model, p);
    const Eigen::VectorXd mid = ref.position(0.5);
    EXPECT_NEAR(model.hip<double>(mid).x(), 0.0, 1e-13);
    EXPECT_NEAR(model.hip<double>(mid).y(), p[gi::kHipZ] + 0.04, 1e-13);
    EXPECT_NEAR(model.swing_ankle<double>(mid).x(), 0.0, 1e-13);
    EXPECT_NEAR(model.swing_ankle<double>(mid).y(), 0.06, 1e-13);
    EXPECT_GE(p[gi::kAlpha], 0.5);
    EXPECT_LE(p[gi::kAlpha], 2.0);
  }
}

}  // namespace
