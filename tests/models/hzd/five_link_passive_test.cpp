// A passive elastic coupling on the 5-link walker (WalkerOptions::passive, Bauer2016 Sec. 2.1.3 and
// eq. (25)): a linear spring on the inter-leg angle (tree coordinate q3, swing thigh relative to
// the stance thigh, i.e. between the two hips). The IO-linearizing controller (Bauer2016 eq. (5))
// cancels it: with τ_p = B w the controller's equations M q̈ + c + G = B u + τ_p hold with the same
// q̈ and u − w, so the closed-loop motion is that of the walker without the spring (on the manifold
// and off it) and B (u_spring − u_plain) = −τ_p. The zero dynamics (eqs. (53)-(61)) do not change.
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <cmath>
#include <memory>

#include "stride/models/control/generalized_force.hpp"
#include "stride/models/hzd/five_link_walker.hpp"
#include "stride/models/hzd/test_gait.hpp"

namespace stride::models::hzd {
namespace {

constexpr double kStiffness = 150.0;   // [N m/rad], of the order of Bauer2016 Fig. 20's couplings
constexpr double kRest = -M_PI + 0.2;  // inter-leg rest angle [rad] (legs 0.2 rad apart)

std::shared_ptr<const control::LinearSpring> hip_spring() {
  Eigen::RowVectorXd w = Eigen::RowVectorXd::Zero(5);
  w(3) = 1.0;  // q3: swing thigh relative to the stance thigh
  return std::make_shared<const control::LinearSpring>(w, kStiffness, kRest);
}

struct Pair {
  std::shared_ptr<const multibody::FiveLinkBiped> biped =
      std::make_shared<const multibody::FiveLinkBiped>(multibody::FiveLinkBipedParams{});
  HzdGait gait = make_test_gait(*biped, TestGaitSpec{});
  FiveLinkWalker plain{biped, gait};
  FiveLinkWalker sprung{biped, gait, [] {
                          WalkerOptions o;
                          o.passive = hip_spring();
                          return o;
                        }()};
};

// Compares ẋ and u of the two walkers at x; returns the spring's torque there.
void expect_cancelled(const Pair& p, const Eigen::VectorXd& x) {
  Eigen::VectorXd dx0(10), dx1(10), u0(4), u1(4), tau(5);
  p.plain.flow(x, dx0, u0);
  p.sprung.flow(x, dx1, u1);
  // The same motion to round-off of the two linear solves.
  EXPECT_LT((dx1 - dx0).cwiseAbs().maxCoeff(), 1e-10 * std::max(1.0, dx0.cwiseAbs().maxCoeff()));
  hip_spring()->evaluate(x.head(5), x.tail(5), tau);
  ASSERT_GT(tau.norm(), 1.0) << "the spring must be loaded at the test state";
  // B (u_spring − u_plain) = −τ_p with B the walker's input map (tree coordinates).
  const Eigen::MatrixXd& b = p.sprung.controller().input_map();
  ASSERT_EQ(b.rows(), 5);
  ASSERT_EQ(b.cols(), 4);
  EXPECT_LT((b * (u1 - u0) + tau).cwiseAbs().maxCoeff(), 1e-9 * tau.norm());
  // u_spring − u_plain = −w for the unique w with B w = τ_p (B has full column rank).
  const Eigen::VectorXd w = b.colPivHouseholderQr().solve(tau);
  EXPECT_LT((b * w - tau).norm(), 1e-12 * tau.norm()) << "τ_p must lie in the range of B";
  EXPECT_LT((u1 - u0 + w).cwiseAbs().maxCoeff(), 1e-9 * tau.norm());
  EXPECT_GT((u1 - u0).norm(), 0.5 * tau.norm() / std::max(1.0, b.norm()));
}

TEST(HzdPassiveWalker, HipSpringIsCancelledOnTheManifold) {
  const Pair p;
  ASSERT_NE(p.sprung.options().passive, nullptr);
  ASSERT_NE(p.sprung.controller().passive(), nullptr);
  ASSERT_EQ(p.plain.controller().passive(), nullptr);
  for (const double theta : {p.gait.theta_plus, 0.1, 0.0, -0.15, p.gait.theta_minus})
    for (const double l1 : {-40.0, -80.0}) {
      SCOPED_TRACE("theta = " + std::to_string(theta) + ", L1 = " + std::to_string(l1));
      expect_cancelled(p, p.sprung.surface_state(theta, l1));
    }
}

TEST(HzdPassiveWalker, HipSpringIsCancelledOffTheManifold) {
  const Pair p;
  Eigen::VectorXd x = p.sprung.surface_state(0.05, -70.0);
  x(1) += 0.04;  // stance knee
  x(3) -= 0.06;  // inter-leg angle
  x(7) += 0.5;   // a joint velocity
  expect_cancelled(p, x);
}

// The zero dynamics are those of the plain walker: f_θ, f_L1 (q3 is internal: no torque about the
// stance foot), δ0 and the closed-form fixed point (eqs. (53), (58), (60)).
TEST(HzdPassiveWalker, HipSpringLeavesTheZeroDynamics) {
  const Pair p;
  for (const double theta : {0.2, 0.0, -0.2}) {
    EXPECT_NEAR(p.sprung.f_l1(theta), p.plain.f_l1(theta), 1e-12 * std::abs(p.plain.f_l1(theta)) + 1e-12);
    EXPECT_NEAR(p.sprung.f_theta(theta), p.plain.f_theta(theta), 1e-14);
  }
  EXPECT_NEAR(p.sprung.delta0(), p.plain.delta0(), 1e-14);
  const HzdSummary a = summarize_hzd(p.plain), b = summarize_hzd(p.sprung);
  ASSERT_TRUE(a.closed_form.l1_star && b.closed_form.l1_star);
  EXPECT_NEAR(*b.closed_form.l1_star, *a.closed_form.l1_star, 1e-10 * std::abs(*a.closed_form.l1_star));
}

TEST(HzdPassiveWalker, PassiveForceOnWrongCoordinatesThrows) {
  const Pair p;
  WalkerOptions o;
  o.passive = std::make_shared<const control::LinearSpring>(Eigen::RowVectorXd::Ones(4), 1.0, 0.0);
  EXPECT_THROW(FiveLinkWalker(p.biped, p.gait, o), std::invalid_argument);
}

}  // namespace
}  // namespace stride::models::hzd
