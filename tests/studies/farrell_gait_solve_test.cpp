// Farrell Sec. V-B solved (studies/farrell_gait_solve.hpp): an optimization from the hand-built
// seed, and the multistart.
#include "stride/studies/farrell_gait_solve.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "stride/models/rabbit/gait_design.hpp"

namespace {

using namespace stride::models::rabbit;
namespace gi = stride::models::rabbit::gait_index;
using stride::studies::FarrellGaitSolve;
using stride::studies::FarrellMultistartResult;
using stride::studies::optimize_farrell_gait;
using stride::studies::optimize_farrell_gait_multistart;

// K = 0 at 1.25 m/s (Farrell Table II, first row) from the seed: SLSQP converges to a point that
// satisfies every constraint of Sec. V-B (and ours), with a cost below the seed's.
TEST(FarrellGaitSolve, OptimizationFromTheSeedConverges) {
  const RabbitModel model;
  FarrellGaitOptions o;
  const FarrellGaitProblem problem(model, o);
  const Eigen::VectorXd seed = seed_parameters(model, 1.25);
  const FarrellGaitValues start = problem.values(seed);
  ASSERT_TRUE(start.profile.exists()) << start.profile.message;
  stride::analysis::NlpOptions no;
  no.ftol_rel = 1e-8;
  no.xtol_rel = 1e-8;
  no.max_evaluations = 2000;
  const FarrellGaitSolve r = optimize_farrell_gait(model, o, no, seed);
  EXPECT_EQ(r.nlp.status, stride::analysis::NlpStatus::kConverged) << r.nlp.message;
  const GaitProfile<double>& g = r.values.profile;
  EXPECT_EQ(g.status, GaitStatus::kExists) << g.message;
  EXPECT_LT(r.values.max_violation, 1e-6) << problem.layout().name(r.values.worst_row);
  EXPECT_NEAR(g.speed, 1.25, 1e-6);
  EXPECT_GT(g.min_normal_force, 100.0 - 1e-4);
  EXPECT_LT(g.max_friction_ratio, 2.0 / 3.0 + 1e-6);
  EXPECT_LT(g.delta * g.delta, 1.0);
  EXPECT_GT(g.zeta_star, g.potential_max);
  EXPECT_GE(r.parameters[gi::kHipZ], 0.6 - 1e-12);
  EXPECT_LE(r.parameters[gi::kHipZ], 0.78 + 1e-12);
  EXPECT_LT(r.values.cost, start.cost);
  EXPECT_NEAR(r.values.cost, g.cost_of_walking, 0.0);
}

// The multi-start picks the cheapest feasible run (coarse grid, two seeds).
TEST(FarrellGaitSolve, MultistartPicksTheCheapestFeasibleRun) {
  const RabbitModel model;
  FarrellGaitOptions o;
  o.n_samples = 41;
  stride::analysis::NlpOptions no;
  no.ftol_rel = 1e-8;
  no.xtol_rel = 1e-8;
  const std::vector<Eigen::VectorXd> family = seed_family(model);
  const std::vector<Eigen::VectorXd> starts = {family[2], family[6]};
  const FarrellMultistartResult m = optimize_farrell_gait_multistart(model, o, no, starts);
  ASSERT_EQ(m.costs.size(), 2u);
  ASSERT_GE(m.best_index, 0);
  EXPECT_LT(m.best.values.max_violation, 1e-6);
  for (std::size_t k = 0; k < 2; ++k) {
    const bool usable = m.statuses[k] == stride::analysis::NlpStatus::kConverged ||
                        m.statuses[k] == stride::analysis::NlpStatus::kRoundoffLimited;
    if (usable && m.violations[k] <= 1e-6) {
      EXPECT_LE(m.best.values.cost, m.costs[k]);
    }
  }
  EXPECT_THROW(optimize_farrell_gait_multistart(model, o, no, {}), std::invalid_argument);
}

}  // namespace
