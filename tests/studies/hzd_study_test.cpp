// The HZD cross-check study (studies/hzd_study.hpp) on the Bauer2016 robot's test gait: the
// full model's dominant Floquet multiplier against the closed form δ0² (Bauer2016 eq. (61)) and
// its fixed point against L1* (eq. (60)) — two independent methods — and the scenario's
// [solver] settings reaching every simulation of the study.
#include "stride/studies/hzd_study.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "stride/models/registry.hpp"
#include "stride/studies/study_options.hpp"

namespace {

using namespace stride;

studies::HzdStudyOptions small_options() {
  studies::HzdStudyOptions o;
  o.scenario = "test";
  o.robot = "bauer";
  o.model = models::hzd::make_walker_model("bauer", models::find_model("hzd.bauer").defaults);
  o.basin_points = 9;
  o.basin_steps = 60;  // the edge samples converge in 32 returns: fewer would move the edges
  o.gain_omegas = {20.0};
  o.threads = 2;
  o.orbit_tolerances.rtol = 1e-11;
  o.basin_tolerances.rtol = 1e-8;
  return o;
}

TEST(HzdStudy, FullModelMatchesClosedForm) {
  const studies::HzdStudyResult r = studies::run_hzd_study(small_options());
  ASSERT_TRUE(r.orbit.converged) << r.orbit.reason;
  ASSERT_TRUE(r.full_multiplier && r.full_l1 && r.fd_multiplier);
  // README / previous report: δ0² = 0.7730932680 (adaptive) vs 0.7730932687 (full, variational).
  EXPECT_NEAR(*r.full_multiplier, r.adaptive.closed_form.multiplier, 1e-6);
  EXPECT_NEAR(*r.fd_multiplier, r.adaptive.closed_form.multiplier, 1e-6);
  EXPECT_NEAR(*r.full_l1, r.l1_star, 1e-8 * std::abs(r.l1_star));
  // The trapezoid of Table 2 agrees with the adaptive rule to the quadrature error (3.9e-6 rel.).
  EXPECT_NEAR(*r.trapezoidal.closed_form.l1_star, r.l1_star, 1e-5 * std::abs(r.l1_star));
  ASSERT_EQ(r.claims.size(), 3u);
  EXPECT_EQ(r.claims[0].id, "hzd.bauer.delta0_sq");
  EXPECT_EQ(r.claims[0].verdict, studies::Verdict::kReproduced);
  EXPECT_EQ(r.claims[1].verdict, studies::Verdict::kReproduced);
  // s_B (eqs. (62)-(65)) vs the bisected full-model edges: within 2 · edge_tolerance (0.6998039
  // vs 0.6989990); the 9-point grid's converged run lies inside them, within one grid step.
  EXPECT_EQ(r.claims[2].id, "hzd.bauer.basin_rel");
  EXPECT_EQ(r.claims[2].verdict, studies::Verdict::kReproduced) << r.claims[2].note;
  ASSERT_TRUE(r.edge_lo && r.edge_hi && r.edge_rel && r.basin_lo && r.basin_hi);
  EXPECT_EQ(r.claims[2].stride, r.edge_rel);
  EXPECT_NEAR(r.claims[2].tolerance, 2e-3 / *r.adaptive.basin_rel, 1e-15);
  const double half = 0.5e-3 * std::abs(r.l1_star);
  EXPECT_GE(*r.basin_lo, *r.edge_lo - half);
  EXPECT_LE(*r.basin_lo, *r.edge_lo + r.grid_step + half);
  EXPECT_LE(*r.basin_hi, *r.edge_hi + half);
  EXPECT_GE(*r.basin_hi, *r.edge_hi - r.grid_step - half);
  EXPECT_TRUE(r.edge_note.empty()) << r.edge_note;
  EXPECT_EQ(r.lo_cause, std::string("fell: ") + models::hzd::kStanceFrictionGuard);
  // No contact violation along the orbit (Bauer2016 eqs. (21)-(24)).
  ASSERT_TRUE(r.orbit_violations.has_value());
  EXPECT_TRUE(r.orbit_violations->empty());
  // The basin line's centre converges; the ends below L1^min / above L1^max do not.
  ASSERT_EQ(r.basin.size(), 9u);
  EXPECT_TRUE(r.basin_lo && r.basin_hi);
  EXPECT_NE(r.basin.front().outcome, studies::HzdBasinOutcome::kConverged);
  EXPECT_NE(r.basin.back().outcome, studies::HzdBasinOutcome::kConverged);
  // Below L1^min the walker leaves the friction cone (a typed guard, not a parsed message).
  EXPECT_EQ(r.basin.front().outcome, studies::HzdBasinOutcome::kFell);
  EXPECT_EQ(r.basin.front().detail, models::hzd::kStanceFrictionGuard);
}

// A scenario's rtol reaches every simulation of the study when no deviation is named; with the
// named deviations, exactly those computations use them.
TEST(HzdStudy, ScenarioToleranceReachesEverySimulation) {
  studies::HzdStudyOptions o = small_options();
  o.orbit_tolerances = {};
  o.basin_tolerances = {};
  o.solver.rtol = 4e-12;  // another rtol than the named deviations (1e-11, 1e-8): it moves the orbit
  o.solver.atol = 4e-13;
  const studies::HzdStudyResult r = studies::run_hzd_study(o);
  ASSERT_TRUE(r.orbit.converged) << r.orbit.reason;
  ASSERT_EQ(r.solver_uses.size(), 5u);  // orbit, contact check, basin (edges), gain sweep, basin line
  for (const auto& u : r.solver_uses) {
    EXPECT_EQ(u.rtol, 4e-12) << u.purpose;
    EXPECT_EQ(u.atol, 4e-13) << u.purpose;
    EXPECT_FALSE(u.overridden) << u.purpose;
  }
  const studies::HzdStudyResult tight = studies::run_hzd_study(small_options());
  for (const auto& u : tight.solver_uses) {
    EXPECT_TRUE(u.overridden) << u.purpose;
    EXPECT_EQ(u.rtol, u.purpose.rfind("basin", 0) == 0 ? 1e-8 : 1e-11) << u.purpose;
  }
  // The looser tolerance really is used: the orbit's period moves (but stays close).
  ASSERT_TRUE(r.orbit.converged && tight.orbit.converged);
  EXPECT_NE(r.orbit.period, tight.orbit.period);
  EXPECT_NEAR(r.orbit.period, tight.orbit.period, 1e-6);
}

TEST(HzdStudy, OptionsAreCheckedAndDeclaredOnce) {
  const auto& schema = studies::hzd_study_schema();
  const studies::HzdStudyOptions defaults;
  EXPECT_EQ(schema.defaults().at("basin_points"), defaults.basin_points);
  EXPECT_EQ(schema.defaults().at("orbit_rtol"), 0.0);  // 0: the scenario's [solver]
  EXPECT_THROW((void)schema.read({{"basin_points", 2}}), std::invalid_argument);
  EXPECT_THROW((void)schema.read({{"no_such_option", 1}}), std::invalid_argument);
  studies::HzdStudyOptions o = schema.read({{"basin_lower", 0.4}, {"basin_upper", 0.45}});
  EXPECT_THROW(o.validate_settings(), std::invalid_argument);  // lower must exceed upper
  studies::HzdStudyOptions no_walker;
  no_walker.robot = "bauer";
  EXPECT_THROW(studies::run_hzd_study(no_walker), std::invalid_argument);
}

}  // namespace
