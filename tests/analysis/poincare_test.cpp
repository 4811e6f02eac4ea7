// Issue #9, analysis: a failed Poincaré return names the guard that ended it (typed), on every
// back end. The rimless wheel (McGeer 1990; Coleman, Chatterjee & Ruina 1997) falls exactly
// when the pre-impact speed is below the closed-form bound of its basin; it then rolls back
// through θ = γ − α with the speed it left there, −cos(2α) ω⁻ (energy conservation).
#include "stride/analysis/poincare.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "../hybrid/test_support.hpp"
#include "stride/models/classic/rimless_wheel.hpp"

namespace stride::testing {
namespace {

using hybrid::Vector;

class PoincareGuard : public ::testing::TestWithParam<BackendCase> {};

TEST_P(PoincareGuard, FellReportsTheFailureGuard) {
  const models::RimlessWheelParams p;  // 8 spokes, γ = 0.08
  auto sys = std::make_shared<const hybrid::HybridSystem>(models::make_rimless_wheel(p));
  analysis::PoincareOptions o;
  o.simulator = options_for(GetParam(), 1e-10, 1e-12);
  o.failure_guards = {"roll_back"};
  o.max_time = 20.0;
  analysis::PoincareMap map(sys, analysis::Section::event("stance", "impact"), o);
  const double a = p.half_angle();
  // Basin bound ω⁻ > sqrt(2 (g/l)(1 − cos(γ − α))) / cos(2α); half of it falls.
  const double lo = std::sqrt(2.0 * p.gravity / p.length * (1.0 - std::cos(p.slope - a))) / std::cos(2.0 * a);
  const double w = 0.5 * lo;
  const auto r = map.evaluate(Vector{{p.slope + a, w}});
  ASSERT_EQ(r.failure, analysis::ReturnFailure::kFell) << r.message;
  const int stance = sys->mode_index("stance");
  ASSERT_TRUE(r.guard.has_value());
  EXPECT_EQ(*r.guard, sys->guard_index(stance, "roll_back"));
  EXPECT_EQ(*r.guard, 1);  // not the default 0: impact is guard 0
  EXPECT_EQ(r.guard_name, "roll_back");
  EXPECT_EQ(r.guard_mode, stance);
  EXPECT_EQ(r.message.rfind("guard 'roll_back' of mode 'stance' fired at t = ", 0), 0u) << r.message;
  EXPECT_NEAR(r.state[0], p.slope - a, 1e-9);
  EXPECT_NEAR(r.state[1], -std::cos(2.0 * a) * w, 1e-7);

  // Above the bound the wheel returns: no guard is reported.
  const auto ok = map.evaluate(Vector{{p.slope + a, 2.0 * lo}});
  EXPECT_TRUE(ok.ok()) << ok.message;
  EXPECT_FALSE(ok.guard.has_value());
  EXPECT_TRUE(ok.guard_name.empty());
  EXPECT_EQ(ok.guard_mode, -1);
}

INSTANTIATE_TEST_SUITE_P(Backends, PoincareGuard, ::testing::ValuesIn(all_backends()), BackendName());

}  // namespace
}  // namespace stride::testing
