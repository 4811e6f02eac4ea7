// The two scalar solves of the HZD walkers, both Boost.Math TOMS 748: the trunk lean of the test
// gait for a target speed (design_test_gait) and the contact-based lower basin bound L1^min
// (Bauer2016 eqs. (64)-(65)). Each root is checked against its own equation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "stride/models/hzd/five_link_walker.hpp"
#include "stride/models/hzd/test_gait.hpp"

namespace stride::models::hzd {
namespace {

using multibody::FiveLinkBiped;
using multibody::FiveLinkBipedParams;

// The lean solve ends on the target speed to 1e-10 m/s (it closes λ_t to 50 bits), and the speed
// changes sign across the solved lean ± 1e-9 rad.
TEST(HzdRootSolves, LeanSolveMeetsTheTargetSpeed) {
  for (const RobotTestGait& robot : {bauer_test_gait(), rabbit_test_gait()}) {
    const TestGaitDesign d = design_test_gait(robot);
    ASSERT_TRUE(d.converged) << robot.name;
    EXPECT_GT(d.iterations, 0) << robot.name;
    EXPECT_LT(d.iterations, 200) << robot.name;
    EXPECT_NEAR(d.summary.speed, robot.target_speed, 1e-10) << robot.name;
    auto biped = std::make_shared<const FiveLinkBiped>(robot.params);
    auto speed_at = [&](double lean) {
      TestGaitSpec s = d.spec;
      s.trunk_lean = lean;
      return summarize_hzd(FiveLinkWalker(biped, make_test_gait(*biped, s))).speed - robot.target_speed;
    };
    const double below = speed_at(d.spec.trunk_lean - 1e-9), above = speed_at(d.spec.trunk_lean + 1e-9);
    EXPECT_LT(below * above, 0.0) << robot.name << ": " << below << ", " << above;
  }
}

class HzdLowerBound : public ::testing::TestWithParam<bool> {};

// The contact margin min over the step of F1y and μ0 F1y − |F1x| [N], as eqs. (64)-(65) state it.
double contact_margin(const FiveLinkWalker& walker, const control::ZeroDynamicsPotential& v0,
                      double l1_minus) {
  double worst = 1e300;
  for (Eigen::Index i = 0; i < v0.theta.size(); ++i) {
    const auto l1 = walker.l1_along_step(l1_minus, v0.v0(i));
    const Eigen::Vector2d f = walker.stance_force(walker.surface_state(v0.theta(i), *l1));
    worst = std::min({worst, f.y(), walker.options().limits.friction_coefficient * f.y() - std::abs(f.x())});
  }
  return worst;
}

// L1^min meets the contact conditions (margin ≥ 0, the bracket's feasible end) and the margin is
// negative 1e-11 |L1^min| beyond it, i.e. the default solve closes the bracket to far below that;
// a coarse tolerance gives a feasible bound within that tolerance of it.
TEST_P(HzdLowerBound, MeetsTheContactConditionsToTheBracketWidth) {
  auto biped = std::make_shared<const FiveLinkBiped>(GetParam() ? FiveLinkBipedParams::rabbit()
                                                                : FiveLinkBipedParams{});
  const FiveLinkWalker walker(biped, make_test_gait(*biped, TestGaitSpec{}));
  const control::ZeroDynamicsPotential v0 = walker.potential();
  const double l1_star = *control::analyze_hzd_closed_form(walker.delta0(), v0).l1_star;
  const auto l1_min = walker.l1_min(l1_star, v0, 5.0 * l1_star);
  ASSERT_TRUE(l1_min.has_value());
  ASSERT_LT(*l1_min, l1_star);
  ASSERT_GT(*l1_min, 5.0 * l1_star);
  EXPECT_GE(contact_margin(walker, v0, *l1_min), 0.0);
  EXPECT_LT(contact_margin(walker, v0, *l1_min - 1e-11 * std::abs(*l1_min)), 0.0);
  const auto coarse = walker.l1_min(l1_star, v0, 5.0 * l1_star, 1e-3);
  ASSERT_TRUE(coarse.has_value());
  EXPECT_GE(contact_margin(walker, v0, *coarse), 0.0);
  EXPECT_GE(*coarse, *l1_min - 1e-12 * std::abs(*l1_min));  // feasible side
  EXPECT_LE(*coarse - *l1_min, 1e-3);
  EXPECT_THROW((void)walker.l1_min(l1_star, v0, 5.0 * l1_star, -1.0), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(BauerAndRabbit, HzdLowerBound, ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? "rabbit" : "bauer"; });

}  // namespace
}  // namespace stride::models::hzd
