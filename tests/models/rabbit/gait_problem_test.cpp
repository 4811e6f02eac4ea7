// Farrell Sec. V-B: the gait optimization problem. Exact AD Jacobians against central differences,
// the constraints at the optimum, and the options (the solves: tests/studies/farrell_gait_solve_test.cpp).
#include "stride/models/rabbit/gait_problem.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace {

using namespace stride::models::rabbit;
namespace gi = stride::models::rabbit::gait_index;
using NlpEvaluation = stride::models::rabbit::FarrellGaitEvaluation;

// Central differences of every output of the program, compared with the AD values (relative
// 1e-6 of each row's scale).
void check_jacobian(const FarrellGaitProblem& problem, const Eigen::VectorXd& p) {
  NlpEvaluation ad;
  problem.evaluate(p, true, ad);
  const int np = problem.num_parameters();
  ASSERT_EQ(ad.gradient.size(), np);
  ASSERT_EQ(ad.inequality_jacobian.rows(), problem.layout().num_inequality);
  Eigen::MatrixXd fd_ineq(ad.inequality.size(), np), fd_eq(ad.equality.size(), np);
  Eigen::VectorXd fd_grad(np);
  for (int j = 0; j < np; ++j) {
    const double h = 1e-6 * std::max(1.0, std::abs(p[j]));
    Eigen::VectorXd pp = p, pm = p;
    pp[j] += h;
    pm[j] -= h;
    NlpEvaluation a, b;
    problem.evaluate(pp, false, a);
    problem.evaluate(pm, false, b);
    fd_grad[j] = (a.objective - b.objective) / (2 * h);
    fd_ineq.col(j) = (a.inequality - b.inequality) / (2 * h);
    fd_eq.col(j) = (a.equality - b.equality) / (2 * h);
  }
  EXPECT_LT((ad.gradient - fd_grad).norm(), 1e-6 * (1.0 + fd_grad.norm()));
  for (int r = 0; r < fd_ineq.rows(); ++r) {
    const double scale = 1.0 + fd_ineq.row(r).norm();
    EXPECT_LT((ad.inequality_jacobian.row(r) - fd_ineq.row(r)).norm(), 1e-6 * scale)
        << problem.layout().name(r);
  }
  EXPECT_LT((ad.equality_jacobian - fd_eq).norm(), 1e-6 * (1.0 + fd_eq.norm()));
}

TEST(RabbitGaitProblem, JacobianMatchesCentralDifferences) {
  FarrellGaitOptions o;
  o.n_samples = 31;
  const RabbitModel model;
  check_jacobian(FarrellGaitProblem(model, o), seed_parameters(model, 1.25));
  // Case 3: 17 parameters (K, q0 free) and the foot-size (FRI) rows.
  o.free_spring = true;
  o.foot_size = 0.15;
  const FarrellGaitProblem case3(model.with_spring(20.0, 3.6), o);
  EXPECT_EQ(case3.num_parameters(), 17);
  EXPECT_EQ(case3.layout().num_inequality - case3.layout().fri, 2 * o.n_samples);
  check_jacobian(case3, case3.extend(seed_parameters(model, 1.25)));
  // The variants of the objective.
  o.cost = WalkingCost::kTorqueSquared;
  check_jacobian(FarrellGaitProblem(model.with_spring(20.0, 3.6), o),
                 case3.extend(seed_parameters(model, 1.25)));
}

TEST(RabbitGaitProblem, OptionsAndLayout) {
  FarrellGaitOptions o;
  o.target_speed = 0.0;
  EXPECT_THROW(FarrellGaitProblem(RabbitModel(), o), std::invalid_argument);
  o = {};
  o.lower.resize(3);
  EXPECT_THROW(FarrellGaitProblem(RabbitModel(), o), std::invalid_argument);
  const FarrellGaitProblem p(RabbitModel(), {});
  EXPECT_EQ(p.layout().name(p.layout().stability), "stability");
  EXPECT_EQ(p.layout().name(p.layout().normal + 3), "normal[3]");
  EXPECT_EQ(p.layout().name(-1), "speed");
  EXPECT_EQ(p.layout().fri, p.layout().num_inequality);  // no foot size: no FRI rows
  NlpEvaluation out;
  EXPECT_THROW(p.evaluate(Eigen::VectorXd::Zero(14), false, out), std::invalid_argument);
}

}  // namespace
