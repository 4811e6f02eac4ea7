// Full-model verification of an HZD gait (studies/hzd_verification.hpp) on the shipped test
// gaits: the full model's dominant Floquet multiplier against δ0² (Bauer2016 eq. (61)) and its
// fixed point against L1* (eq. (60)); the bisected basin edges against fresh full-model samples
// (bracketed to the tolerance), against the 81-point grid of the HZD study (within a grid step)
// and against the closed-form bounds L1^max, L1^min (eqs. (63)-(65)) — independent methods.
#include "stride/studies/hzd_verification.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "stride/models/control/generalized_force.hpp"
#include "stride/models/hzd/walker_model.hpp"
#include "stride/models/registry.hpp"

namespace {

using namespace stride;
using studies::HzdBasinOutcome;

const models::hzd::WalkerModel& model(const std::string& robot) {
  static const models::hzd::WalkerModel bauer =
      models::hzd::make_walker_model("bauer", models::find_model("hzd.bauer").defaults);
  static const models::hzd::WalkerModel rabbit =
      models::hzd::make_walker_model("rabbit", models::find_model("hzd.rabbit").defaults);
  return robot == "bauer" ? bauer : rabbit;
}

// The scenarios' settings (scenarios/hzd_*.toml): orbit rtol 1e-11, basin rtol 1e-8.
studies::HzdVerificationOptions options(bool basin) {
  studies::HzdVerificationOptions o;
  o.solver.rtol = 1e-10;
  o.solver.atol = 1e-11;
  o.orbit_tolerances.rtol = 1e-11;
  o.basin_tolerances.rtol = 1e-8;
  o.basin = basin;
  o.threads = 2;
  return o;
}

// A fresh classification of one sample, with its own map (independent of the verification's).
studies::HzdBasinSample sample(const models::hzd::FiveLinkWalker& walker,
                               const studies::HzdVerificationOptions& o, double l1, double l1_star) {
  hybrid::SimulatorOptions so = o.solver;
  so.rtol = o.basin_tolerances.rtol;
  so.atol = o.basin_tolerances.rtol / 10;
  analysis::PoincareMap map(walker.system(), studies::hzd_impact_section(),
                            studies::hzd_map_options(so, o.max_return_time));
  return studies::classify_hzd_sample(walker, map, l1, l1_star, o.basin_steps, o.basin_tolerance);
}

bool converged(const studies::HzdBasinSample& s) { return s.outcome == HzdBasinOutcome::kConverged; }

TEST(HzdVerification, FullModelMatchesTheClosedForm) {
  const auto& walker = *model("bauer").walker;
  const studies::HzdVerification v = studies::verify_hzd_gait(walker, options(false));
  ASSERT_TRUE(v.l1_star.has_value());
  ASSERT_TRUE(v.orbit.converged) << v.orbit.reason;
  ASSERT_TRUE(v.full_multiplier && v.fd_multiplier && v.full_l1);
  // δ0² = 0.7730932680 (adaptive) vs 0.7730932681 (variational), 0.7730932611 (differences).
  EXPECT_NEAR(*v.full_multiplier, v.adaptive.closed_form.multiplier, 1e-6);
  EXPECT_NEAR(*v.fd_multiplier, v.adaptive.closed_form.multiplier, 1e-6);
  EXPECT_NEAR(*v.full_l1, *v.l1_star, 1e-8 * std::abs(*v.l1_star));
  EXPECT_EQ(*v.l1_star, *v.adaptive.closed_form.l1_star);
  ASSERT_TRUE(v.orbit_violations.has_value());  // Bauer2016 eqs. (21)-(24) hold along the orbit
  EXPECT_TRUE(v.orbit_violations->empty());
  EXPECT_FALSE(v.basin_lo || v.basin_hi || v.basin_rel);
  EXPECT_EQ(v.basin_evaluations, 0);
  EXPECT_FALSE(v.basin_note.empty());
  ASSERT_EQ(v.solver_uses.size(), 2u);  // orbit, contact check
  for (const auto& u : v.solver_uses) EXPECT_EQ(u.rtol, 1e-11) << u.purpose;
}

class HzdVerificationRobots : public ::testing::TestWithParam<const char*> {};

// Each bisected edge is bracketed by a converged and a non-converged sample at most
// edge_tolerance·|L1*| apart; fresh samples half a tolerance beyond the bracket agree; the
// 81-point grid of the HZD study (line [1.5, 0.45]·L1*) has its last converged points within one
// grid step inside the edges; and the closed form's L1^min, L1^max lie within one tolerance.
TEST_P(HzdVerificationRobots, BasinEdgesAreBracketedToTheTolerance) {
  const auto& walker = *model(GetParam()).walker;
  const studies::HzdVerificationOptions o = options(true);
  const studies::HzdVerification v = studies::verify_hzd_gait(walker, o);
  ASSERT_TRUE(v.l1_star && v.basin_lo && v.basin_hi && v.basin_rel) << v.basin_note;
  ASSERT_TRUE(v.lo_bracket && v.hi_bracket) << v.basin_note;
  EXPECT_TRUE(v.basin_note.empty()) << v.basin_note;  // both edges inside, interval scans
  const double l1s = *v.l1_star, width = o.edge_tolerance * std::abs(l1s);
  EXPECT_EQ(v.basin_evaluations, static_cast<int>(v.basin_samples.size()));
  EXPECT_LE(v.basin_evaluations, 1 + 2 * o.basin_scan_points + 16);  // 7 halvings per side at most
  EXPECT_TRUE(std::is_sorted(v.basin_samples.begin(), v.basin_samples.end(),
                             [](const auto& a, const auto& b) { return a.l1 < b.l1; }));
  auto outcome_at = [&](double l1) {
    const auto it = std::find_if(v.basin_samples.begin(), v.basin_samples.end(),
                                 [l1](const auto& s) { return s.l1 == l1; });
    EXPECT_NE(it, v.basin_samples.end()) << "no sample at " << l1;
    return it == v.basin_samples.end() ? HzdBasinOutcome::kFailed : it->outcome;
  };
  for (const auto& [bracket, edge] :
       {std::pair{*v.lo_bracket, *v.basin_lo}, std::pair{*v.hi_bracket, *v.basin_hi}}) {
    SCOPED_TRACE("edge " + std::to_string(edge));
    EXPECT_LE(std::abs(bracket[1] - bracket[0]), width);
    EXPECT_EQ(outcome_at(bracket[0]), HzdBasinOutcome::kConverged);
    EXPECT_NE(outcome_at(bracket[1]), HzdBasinOutcome::kConverged);
    EXPECT_DOUBLE_EQ(edge, 0.5 * (bracket[0] + bracket[1]));
    const double outward = bracket[1] > bracket[0] ? 1.0 : -1.0;
    EXPECT_TRUE(converged(sample(walker, o, bracket[0] - 0.5 * width * outward, l1s)));
    EXPECT_FALSE(converged(sample(walker, o, bracket[1] + 0.5 * width * outward, l1s)));
  }
  EXPECT_NEAR(*v.basin_rel, (*v.basin_hi - *v.basin_lo) / std::abs(l1s), 1e-15);
  // Below L1^min the friction cone is left (eq. (65)); above L1^max the walker does not finish the
  // step (it reverses, or — Bauer — stalls beyond the 3 s return).
  EXPECT_EQ(v.lo_cause, std::string("fell: ") + models::hzd::kStanceFrictionGuard);
  EXPECT_FALSE(v.hi_cause.empty());
  EXPECT_NE(v.hi_cause, "converged");
  EXPECT_NE(v.hi_cause, "not converged");
  // The grid version (line [1.5, 0.45]·L1*, 81 points): the grid points just inside the brackets
  // converge and those just outside do not, so the grid's edges lie within a grid step (plus the
  // bracket) of the bisected ones.
  const double g0 = 1.5 * l1s, step = (0.45 - 1.5) * l1s / 80;  // step > 0: L1⁻ increases
  auto grid = [&](double i) { return g0 + i * step; };
  const double lo_in = std::ceil(((*v.lo_bracket)[0] - g0) / step),
               lo_out = std::floor(((*v.lo_bracket)[1] - g0) / step);
  const double hi_in = std::floor(((*v.hi_bracket)[0] - g0) / step),
               hi_out = std::ceil(((*v.hi_bracket)[1] - g0) / step);
  EXPECT_TRUE(converged(sample(walker, o, grid(lo_in), l1s)));
  EXPECT_FALSE(converged(sample(walker, o, grid(lo_out), l1s)));
  EXPECT_TRUE(converged(sample(walker, o, grid(hi_in), l1s)));
  EXPECT_FALSE(converged(sample(walker, o, grid(hi_out), l1s)));
  EXPECT_LE(std::abs(grid(lo_in) - *v.basin_lo), step + width);
  EXPECT_LE(std::abs(grid(hi_in) - *v.basin_hi), step + width);
  const double grid_rel = (grid(hi_in) - grid(lo_in)) / std::abs(l1s);
  EXPECT_GE(*v.basin_rel, grid_rel);
  EXPECT_LE(*v.basin_rel, grid_rel + 2 * (step + width) / std::abs(l1s));
  // The closed form (eqs. (62)-(65), adaptive): Bauer s_B = 0.6998039 vs 0.6989990 bisected, RABBIT
  // 0.8003045 vs 0.8008545.
  ASSERT_TRUE(v.adaptive.l1_min && v.adaptive.basin_rel);
  EXPECT_NEAR(*v.basin_lo, *v.adaptive.l1_min, width);
  EXPECT_NEAR(*v.basin_hi, v.adaptive.closed_form.l1_max, width);
  EXPECT_NEAR(*v.basin_rel, *v.adaptive.basin_rel, 2 * o.edge_tolerance);
}

// Resolving the edges to 1e-6 |L1*| with returns of up to 6 s: the full model's edges are the
// closed form's L1^min (friction cone, eq. (65)) and L1^max (eq. (63)) to 5e-7 |L1*| (found:
// Bauer 4.6e-7 and 2.2e-7, RABBIT 1.7e-8 and 4.4e-8). With 3 s returns the upper edge moves
// inwards by 7e-5 |L1*| (Bauer): near L1^max the step time diverges.
TEST_P(HzdVerificationRobots, FineEdgesAreTheClosedFormBounds) {
  const auto& walker = *model(GetParam()).walker;
  studies::HzdVerificationOptions o = options(true);
  o.contact_check = false;
  o.edge_tolerance = 1e-6;
  o.max_return_time = 6.0;
  const studies::HzdVerification v = studies::verify_hzd_gait(walker, o);
  ASSERT_TRUE(v.basin_lo && v.basin_hi && v.adaptive.l1_min) << v.basin_note;
  const double l1s = std::abs(*v.l1_star);
  EXPECT_NEAR(*v.basin_lo, *v.adaptive.l1_min, 1e-6 * l1s);
  EXPECT_NEAR(*v.basin_hi, v.adaptive.closed_form.l1_max, 1e-6 * l1s);
  EXPECT_NEAR(*v.basin_rel, *v.adaptive.basin_rel, 2e-6);
  o.max_return_time = 3.0;
  o.edge_tolerance = 1e-5;
  const studies::HzdVerification short_returns = studies::verify_hzd_gait(walker, o);
  ASSERT_TRUE(short_returns.basin_hi);
  EXPECT_LT(*short_returns.basin_hi, v.adaptive.closed_form.l1_max - 1e-5 * l1s);  // inwards (L1 < 0)
  EXPECT_NEAR(*short_returns.basin_lo, *v.basin_lo, 1e-5 * l1s);
}

INSTANTIATE_TEST_SUITE_P(Shipped, HzdVerificationRobots, ::testing::Values("bauer", "rabbit"));

// The samples and edges do not depend on the number of threads.
TEST(HzdVerification, ResultsDoNotDependOnThreads) {
  const auto& walker = *model("rabbit").walker;
  studies::HzdVerificationOptions o = options(true);
  o.contact_check = false;
  o.threads = 1;
  const auto one = studies::verify_hzd_gait(walker, o);
  o.threads = 3;
  const auto three = studies::verify_hzd_gait(walker, o);
  ASSERT_TRUE(one.basin_lo && three.basin_lo);
  EXPECT_EQ(*one.basin_lo, *three.basin_lo);
  EXPECT_EQ(*one.basin_hi, *three.basin_hi);
  ASSERT_EQ(one.basin_samples.size(), three.basin_samples.size());
  for (std::size_t i = 0; i < one.basin_samples.size(); ++i) {
    EXPECT_EQ(one.basin_samples[i].l1, three.basin_samples[i].l1);
    EXPECT_EQ(one.basin_samples[i].label(), three.basin_samples[i].label());
    EXPECT_EQ(one.basin_samples[i].steps, three.basin_samples[i].steps);
  }
}

// A walker with a passive elastic coupling between the hips (WalkerOptions::passive, Bauer2016
// eq. (25)) is verified like any other: the controller cancels the spring, so orbit, multiplier
// and basin edges are those of the plain walker (five_link_passive_test.cpp).
TEST(HzdVerification, HipSpringWalkerVerifiesLikeThePlainOne) {
  const auto& plain = *model("bauer").walker;
  models::hzd::WalkerOptions wo = plain.options();
  Eigen::RowVectorXd w = Eigen::RowVectorXd::Zero(5);
  w(3) = 1.0;  // inter-leg angle
  wo.passive = std::make_shared<const models::control::LinearSpring>(w, 150.0, -M_PI + 0.2);
  const models::hzd::FiveLinkWalker sprung(plain.biped_shared(), plain.gait(), wo);
  const studies::HzdVerificationOptions o = options(true);
  const auto a = studies::verify_hzd_gait(plain, o);
  const auto b = studies::verify_hzd_gait(sprung, o);
  ASSERT_TRUE(a.orbit.converged && b.orbit.converged) << b.orbit.reason;
  EXPECT_NEAR(*b.full_multiplier, b.adaptive.closed_form.multiplier, 1e-6);
  EXPECT_NEAR(*b.full_l1, *a.full_l1, 1e-9 * std::abs(*a.full_l1));
  EXPECT_NEAR(b.orbit.period, a.orbit.period, 1e-9);
  ASSERT_TRUE(b.orbit_violations.has_value());
  EXPECT_TRUE(b.orbit_violations->empty());
  ASSERT_TRUE(a.basin_lo && b.basin_lo && a.basin_hi && b.basin_hi);
  EXPECT_NEAR(*b.basin_lo, *a.basin_lo, 1e-9 * std::abs(*a.l1_star));
  EXPECT_NEAR(*b.basin_hi, *a.basin_hi, 1e-9 * std::abs(*a.l1_star));
}

// A gait without a stable closed-form orbit (the Bauer test gait without trunk lean) is reported,
// not thrown: no L1*, no orbit, and the reason.
TEST(HzdVerification, GaitWithoutClosedFormOrbitIsReported) {
  const auto& bauer = model("bauer");
  models::hzd::TestGaitSpec spec = bauer.design.spec;
  spec.trunk_lean = 0.0;
  const models::hzd::FiveLinkWalker walker(bauer.walker->biped_shared(),
                                           models::hzd::make_test_gait(bauer.walker->biped(), spec));
  const auto v = studies::verify_hzd_gait(walker, options(true));
  EXPECT_FALSE(v.adaptive.closed_form.feasible);
  EXPECT_FALSE(v.l1_star.has_value());
  EXPECT_FALSE(v.orbit.converged);
  EXPECT_FALSE(v.orbit.reason.empty());
  EXPECT_FALSE(v.basin_rel.has_value());
  EXPECT_FALSE(v.basin_note.empty());
  EXPECT_EQ(v.basin_evaluations, 0);
}

TEST(HzdVerification, OptionsAreValidated) {
  const auto& walker = *model("bauer").walker;
  auto expect_rejected = [&](auto change) {
    studies::HzdVerificationOptions o = options(true);
    change(o);
    try {
      o.validate();
      ADD_FAILURE() << "accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("expected"), std::string::npos) << e.what();
    }
    EXPECT_THROW((void)studies::verify_hzd_gait(walker, o), std::invalid_argument);
  };
  expect_rejected([](auto& o) { o.basin_lower = 0.9; });  // must exceed 1 (L1* inside)
  expect_rejected([](auto& o) { o.basin_upper = 1.0; });
  expect_rejected([](auto& o) { o.edge_tolerance = 0.0; });
  expect_rejected([](auto& o) { o.basin_tolerance = 1.0; });
  expect_rejected([](auto& o) { o.basin_steps = 0; });
  expect_rejected([](auto& o) { o.basin_scan_points = 0; });
  expect_rejected([](auto& o) { o.orbit_newton_tolerance = -1.0; });
  expect_rejected([](auto& o) { o.max_return_time = 0.0; });
  expect_rejected([](auto& o) { o.threads = -1; });
  EXPECT_NO_THROW(options(true).validate());
  const hybrid::SimulationResult empty;
  EXPECT_THROW((void)studies::hzd_contact_violations(walker, empty, 0.0), std::invalid_argument);
}

}  // namespace
