// The two scalar solves of the passive SLIP gait search, both Boost.Math TOMS 748: the mid-stance
// height y of a symmetric gait (a root of the shooting function F(y) = p2 at mid double support)
// and the energy E of the main-family gait with a given average speed. Each root is checked
// against its own equation.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "stride/models/slip/passive_slip.hpp"

namespace slip = stride::models::slip;

namespace {

// F(y*) vanishes to what the 1e-13 m bracket allows: |F(y*)| ≤ |F'| · 1e-13 m + 1e-11 kg m/s
// (the integration's own noise), |F'| from F(y* ± 1e-6 m).
TEST(SlipRootSolves, MidstanceHeightIsARootOfTheShootingFunction) {
  const slip::SlipParams p;
  const slip::GaitSearchOptions options;
  const std::vector<slip::PassiveGait> gaits = slip::passive_gaits_at_energy(p, 152.0, options);
  ASSERT_FALSE(gaits.empty());
  for (const slip::PassiveGait& g : gaits) {
    const double y = g.midstance_height;
    ASSERT_TRUE(g.found) << y;
    EXPECT_EQ(g.message, "symmetric gait");
    const double h = 1e-6;
    const slip::PassiveGait up = slip::passive_step_from_midstance(p, y + h, 152.0, options);
    const slip::PassiveGait down = slip::passive_step_from_midstance(p, y - h, 152.0, options);
    ASSERT_TRUE(up.found && down.found) << y;
    const double slope = 0.5 * (up.shooting_residual + down.shooting_residual) / h;  // |F'|, F ≈ F'(y − y*)
    EXPECT_GT(slope, 0.0) << y;
    EXPECT_LE(g.shooting_residual, slope * options.height_tolerance + 1e-11) << y << ", |F'| " << slope;
  }
}

// The speed solve on E closes its bracket to 50 bits: the gait walks at the target speed to
// 1e-11 m/s, inside the bracket, whichever order the bracket is given in.
TEST(SlipRootSolves, SpeedSolveMeetsTheTargetSpeed) {
  const slip::SlipParams p;
  const slip::PassiveGait g = slip::find_passive_gait_at_speed(p, 1.18, 150.0, 154.0);
  ASSERT_TRUE(g.found) << g.message;
  EXPECT_NEAR(g.speed, 1.18, 1e-11);
  EXPECT_GT(g.energy, 150.0);
  EXPECT_LT(g.energy, 154.0);
  const slip::PassiveGait r = slip::find_passive_gait_at_speed(p, 1.18, 154.0, 150.0);
  ASSERT_TRUE(r.found) << r.message;
  EXPECT_NEAR(r.energy, g.energy, 1e-9);
}

// Ends that hold gaits but do not bracket the speed: not found, and the message says why.
TEST(SlipRootSolves, SpeedOutsideTheBracketIsReported) {
  const slip::PassiveGait g = slip::find_passive_gait_at_speed(slip::SlipParams{}, 1.18, 152.5, 154.0);
  EXPECT_FALSE(g.found);
  EXPECT_NE(g.message.find("not bracketed"), std::string::npos) << g.message;
}

}  // namespace
