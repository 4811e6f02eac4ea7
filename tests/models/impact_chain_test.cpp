// The impacting chain (issue #2, large sparse models): KLU, banded and dense CVODE and the
// odeint Rosenbrock back end follow the same trajectory through the same impacts.
#include "stride/models/classic/impact_chain.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "hybrid/test_support.hpp"
#include "stride/models/registry.hpp"

namespace stride::testing {
namespace {

hybrid::SimulationResult run_chain(const models::ImpactChainParams& p, hybrid::SimulatorOptions o,
                                   double t_end) {
  hybrid::Simulator sim(models::make_impact_chain(p), o);
  return sim.run(0, 0.0, models::impact_chain_initial_state(p), t_end);
}

hybrid::SimulatorOptions cvode_with(hybrid::LinearSolver ls) {
  hybrid::SimulatorOptions o;
  o.cvode_method = hybrid::CvodeMethod::kBdf;
  o.linear_solver = ls;
  o.band_upper = o.band_lower = 3;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  return o;
}

void expect_same(const hybrid::SimulationResult& a, const hybrid::SimulationResult& b, double tol) {
  ASSERT_TRUE(a.status.ok()) << a.status.message;
  ASSERT_TRUE(b.status.ok()) << b.status.message;
  ASSERT_EQ(a.trajectory.events.size(), b.trajectory.events.size());
  for (size_t k = 0; k < a.trajectory.events.size(); ++k) {
    EXPECT_EQ(a.trajectory.events[k].guard_name, b.trajectory.events[k].guard_name) << k;
    EXPECT_NEAR(a.trajectory.events[k].time, b.trajectory.events[k].time, tol) << k;
  }
  EXPECT_LT((a.final_state - b.final_state).lpNorm<Eigen::Infinity>(), tol);
}

TEST(ImpactChain, KluBandedAndDenseGiveTheSameTrajectory) {
  models::ImpactChainParams p;
  p.balls = 30;
  const auto dense = run_chain(p, cvode_with(hybrid::LinearSolver::kDense), 4.0);
  const auto klu = run_chain(p, cvode_with(hybrid::LinearSolver::kKlu), 4.0);
  const auto band = run_chain(p, cvode_with(hybrid::LinearSolver::kBanded), 4.0);
  ASSERT_GT(dense.trajectory.events.size(), 10u);  // a run with many impacts
  expect_same(dense, klu, 1e-7);
  expect_same(dense, band, 1e-7);
}

TEST(ImpactChain, OdeintRosenbrockAgreesWithCvode) {
  models::ImpactChainParams p;
  p.balls = 8;
  auto o = cvode_with(hybrid::LinearSolver::kKlu);
  const auto cv = run_chain(p, o, 3.0);
  o.backend = hybrid::Backend::kOdeint;
  o.odeint_stepper = hybrid::OdeintStepper::kRosenbrock4;
  const auto od = run_chain(p, o, 3.0);
  expect_same(cv, od, 1e-6);
}

// Physics: an impact conserves momentum and never creates kinetic energy (e ≤ 1); between
// impacts the damper only removes energy.
TEST(ImpactChain, ImpactsConserveMomentumAndEnergyDecays) {
  models::ImpactChainParams p;
  p.balls = 12;
  const auto r = run_chain(p, cvode_with(hybrid::LinearSolver::kKlu), 4.0);
  ASSERT_TRUE(r.status.ok());
  ASSERT_FALSE(r.trajectory.events.empty());
  for (const auto& e : r.trajectory.events) {
    double momentum_before = 0.0;
    double momentum_after = 0.0;
    for (int i = 0; i < p.balls; ++i) {
      momentum_before += e.state_before[2 * i + 1];
      momentum_after += e.state_after[2 * i + 1];
    }
    EXPECT_NEAR(momentum_before, momentum_after, 1e-12);
    EXPECT_LE(models::impact_chain_energy(p, e.state_after),
              models::impact_chain_energy(p, e.state_before) + 1e-12);
  }
  EXPECT_LT(models::impact_chain_energy(p, r.final_state),
            models::impact_chain_energy(p, models::impact_chain_initial_state(p)));
}

TEST(ImpactChain, KluWithoutPatternIsRejected) {
  hybrid::Mode m;
  m.name = "m";
  m.dimension = 2;
  m.flow.rhs = [](double, hybrid::VecRef x, hybrid::VecOut dx) { dx = -x; };
  hybrid::Simulator sim(hybrid::HybridSystem({m}), cvode_with(hybrid::LinearSolver::kKlu));
  EXPECT_THROW((void)sim.run(0, 0.0, hybrid::Vector::Ones(2), 1.0), std::invalid_argument);
}

TEST(ModelRegistry, BuildsModelsAndRejectsUnknownNamesAndParameters) {
  const auto ball = models::make_model("classic.bouncing_ball", {{"restitution", 0.5}});
  EXPECT_EQ(ball.initial_mode, "flight");
  EXPECT_EQ(ball.state_names.size(), 2u);
  EXPECT_THROW((void)models::make_model("classic.nope"), std::invalid_argument);
  EXPECT_THROW((void)models::make_model("classic.bouncing_ball", {{"mass", 1.0}}), std::invalid_argument);
  EXPECT_THROW((void)models::make_model("classic.bouncing_ball", {{"restitution", 1.5}}),
               std::invalid_argument);
  EXPECT_THROW((void)models::make_model("classic.impact_chain", {{"balls", 2.5}}), std::invalid_argument);
}

}  // namespace
}  // namespace stride::testing
