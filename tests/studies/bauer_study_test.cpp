// The Bauer2016 study (studies/bauer_study.hpp) on a reduced problem (degree 6, n_θ = 101, two
// speeds): the optimizer lowers c_T from the hand-built start while every constraint of eqs.
// (67)-(73) holds, the optimized gait's closed-form multiplier δ0² matches the full model's
// dominant Floquet multiplier (independent: simulation with saltation matrices), the contact
// conditions hold along the full-model orbit, the results do not depend on the thread count,
// and every claim id of the issue is produced.
#include "stride/studies/bauer_study.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "stride/models/hzd/test_gait.hpp"

namespace {

using namespace stride;

studies::BauerStudyOptions small(int threads) {
  studies::BauerStudyOptions o;
  o.speeds = {1.0, 1.2};
  o.degree = 6;
  o.n_theta = 101;
  o.nlp.max_evaluations = 400;
  o.nlp.ftol_rel = 1e-8;
  o.nlp.xtol_rel = 1e-8;
  o.verification.solver.rtol = 1e-10;
  o.verification.solver.atol = 1e-11;
  o.verification.basin = false;
  o.verification.threads = 1;
  o.threads = threads;
  o.slice_speeds = {1.2};  // one small basin slice per robot (hzd_basin_slice_test.cpp tests the grid)
  o.slice_resolution = 3;
  return o;
}

const studies::BauerStudyResult& result() {
  static const studies::BauerStudyResult r = studies::run_bauer_study(small(2));
  return r;
}

TEST(BauerStudy, OptimizesBelowTheStartGaitWithEveryConstraintHeld) {
  const auto& r = result();
  ASSERT_EQ(r.configurations.size(), 2u);
  // c_T of the start (the shipped test gait at 1.0 m/s) without coupling.
  models::bauer::GaitProblemSpec spec;
  spec.degree = 6;
  spec.n_theta = 101;
  const models::bauer::GaitProblem problem(spec);
  const double start =
      problem.evaluate(problem.parameters(models::hzd::design_test_gait(models::hzd::bauer_test_gait()).gait))
          .energies.c_t;
  const auto* noec = r.find("noec");
  ASSERT_NE(noec, nullptr);
  const auto* at1 = noec->at(1.0);
  ASSERT_NE(at1, nullptr);
  ASSERT_TRUE(at1->feasible) << at1->nlp.message;
  EXPECT_LT(at1->gait.energies.c_t, 0.8 * start);
  for (const auto& c : r.configurations)
    for (const auto& s : c.speeds) {
      ASSERT_TRUE(s.feasible) << c.configuration.id << " " << s.speed << ": " << s.nlp.message;
      // Every constraint within 10× SLSQP's tolerance (1e-6 in the scaled units of gait_problem.hpp).
      const double tol = 10 * small(1).nlp.constraint_tolerance;
      EXPECT_LE(s.gait.max_violation(), tol) << c.configuration.id << " " << s.speed;
      EXPECT_NEAR(s.gait.speed, s.speed, tol);                                    // eq. (67)
      EXPECT_NEAR(s.gait.swing_foot(1, s.gait.swing_foot.cols() - 1), 0.0, tol);  // eq. (68)
      const double weight = 80.0 * 9.81;
      EXPECT_GT(s.gait.stance_force.row(1).minCoeff(), (0.01 - tol) * weight);  // eq. (69) + margin
      EXPECT_LE(s.gait.q.bottomRows(3).topRows(2).maxCoeff(), tol);             // eq. (73)
      EXPECT_GT(s.gait.liftoff_velocity, 0.02 - tol);                           // eq. (71) + margin
    }
}

TEST(BauerStudy, OptimizedGaitsAreStableOnTheFullModel) {
  const auto& r = result();
  for (const auto& c : r.configurations)
    for (const auto& s : c.speeds) {
      ASSERT_TRUE(s.verification.has_value());
      const auto& v = *s.verification;
      ASSERT_TRUE(v.orbit.converged) << v.orbit.reason;
      ASSERT_TRUE(s.zd_multiplier.has_value() && s.max_abs_multiplier.has_value());
      EXPECT_NEAR(*s.zd_multiplier, v.adaptive.closed_form.multiplier, 1e-6)
          << c.configuration.id << " " << s.speed;
      EXPECT_LT(*s.zd_multiplier, 1.0);
      EXPECT_GE(*s.max_abs_multiplier, std::abs(*s.zd_multiplier));
      // Both monodromy methods agree on the zero-dynamics multiplier.
      ASSERT_TRUE(v.fd_eigenvalues.size() > 0);
      EXPECT_LT((v.fd_eigenvalues.array() - *s.zd_multiplier).abs().minCoeff(), 1e-5);
      // The closed form on the optimizer's trapezoid (n_θ = 101) is within its quadrature error.
      EXPECT_NEAR(s.delta0_sq, v.adaptive.closed_form.multiplier, 1e-3);
      ASSERT_TRUE(v.orbit_violations.has_value());
      EXPECT_TRUE(v.orbit_violations->empty())
          << c.configuration.id << " " << s.speed << ": " << v.orbit_violations->front().name;
    }
}

// The basin slices are computed at the slice speeds only, with the verification's rules, on the
// verification's search interval (no 1-D edges: basin off), and their fixed point converges.
TEST(BauerStudy, SlicesAtTheSliceSpeeds) {
  const auto& r = result();
  const auto o = small(2);
  for (const auto& c : r.configurations) {
    EXPECT_FALSE(c.at(1.0)->slice.has_value()) << c.configuration.id;
    const auto* s = c.at(1.2);
    ASSERT_TRUE(s->slice.has_value()) << c.configuration.id;
    const auto& sl = *s->slice;
    EXPECT_EQ(sl.samples.size(), 9u);
    EXPECT_EQ(sl.l1_star, *s->verification->l1_star);
    EXPECT_EQ(sl.l1_factors.front(), o.verification.basin_upper);
    EXPECT_EQ(sl.l1_factors.back(), o.verification.basin_lower);
    EXPECT_EQ(sl.offsets.front(), -o.slice_offset);
    EXPECT_EQ(sl.offsets[1], 0.0);
    EXPECT_EQ(sl.joint_name, "swing hip");
    EXPECT_EQ(sl.fixed_point.outcome, studies::HzdBasinOutcome::kConverged) << sl.fixed_point.label();
  }
  ASSERT_FALSE(r.solver_uses.empty());
  EXPECT_EQ(r.solver_uses.back().purpose, "bauer basin slices");
}

TEST(BauerStudy, CouplingLowersTheCostOfTransport) {
  const auto& r = result();
  for (double v : {1.0, 1.2})
    EXPECT_LT(r.find("lsls")->at(v)->gait.energies.c_t, r.find("noec")->at(v)->gait.energies.c_t) << v;
}

TEST(BauerStudy, ResultsDoNotDependOnTheThreadCount) {
  studies::BauerStudyOptions o = small(1);
  o.verify = false;
  const auto one = studies::run_bauer_study(o);
  for (std::size_t c = 0; c < one.configurations.size(); ++c)
    for (std::size_t i = 0; i < one.configurations[c].speeds.size(); ++i)
      EXPECT_EQ(one.configurations[c].speeds[i].gait.energies.c_t,
                result().configurations[c].speeds[i].gait.energies.c_t);
}

TEST(BauerStudy, ProducesEveryClaimOfTheIssue) {
  std::set<std::string> ids;
  for (const auto& c : result().claims) ids.insert(c.id);
  for (const char* id : {"bauer.noec.ct_mean",
                         "bauer.lsls.ct_mean",
                         "bauer.lsls.ct_saving",
                         "bauer.noec.estat_mean",
                         "bauer.lsls.estat_mean",
                         "bauer.noec.step_2p3",
                         "bauer.lsls.step_2p3",
                         "bauer.noec.trunk_0p3",
                         "bauer.noec.trunk_2p3",
                         "bauer.lsls.trunk_0p3",
                         "bauer.lsls.trunk_2p3",
                         "bauer.noec.sway_2p3",
                         "bauer.lsls.sway_2p3",
                         "bauer.noec.knee_brake_2p3",
                         "bauer.lsls.knee_brake_2p3",
                         "bauer.noec.emech_share_2p3",
                         "bauer.noec.emech_recovered_2p3",
                         "bauer.noec.fds_ratio_2p3",
                         "bauer.noec.fsm_2p3",
                         "bauer.lsls.fsm_2p3",
                         "bauer.noec.max_multiplier",
                         "bauer.lsls.max_multiplier",
                         "bauer.lsls.basin_min"})
    EXPECT_TRUE(ids.count(id)) << id;
}

TEST(BauerStudy, RejectsBadOptions) {
  studies::BauerStudyOptions o = small(1);
  o.speeds = {1.2, 1.0};
  EXPECT_THROW(studies::run_bauer_study(o), std::invalid_argument);
  o = small(1);
  o.degree = 2;
  EXPECT_THROW(studies::run_bauer_study(o), std::invalid_argument);
  o = small(1);
  o.configurations.clear();
  EXPECT_THROW(studies::run_bauer_study(o), std::invalid_argument);
  for (int resolution : {1, 4, 103}) {
    o = small(1);
    o.slice_resolution = resolution;
    EXPECT_THROW(studies::run_bauer_study(o), std::invalid_argument) << resolution;
  }
  o = small(1);
  o.slice_offset = 0.0;
  EXPECT_THROW(studies::run_bauer_study(o), std::invalid_argument);
  o = small(1);
  o.slice_speeds = {-1.0};
  EXPECT_THROW(studies::run_bauer_study(o), std::invalid_argument);
}

}  // namespace
