// solve_nlp (NLopt SLSQP with exact derivatives) on problems with known optima, and its
// outcomes for bad models and limits.
#include "stride/analysis/nonlinear_program.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace stride::analysis {
namespace {

// Hock & Schittkowski (1981) problem 71: min x1 x4 (x1 + x2 + x3) + x3 s.t. x1 x2 x3 x4 ≥ 25,
// Σ xi² = 40, 1 ≤ x ≤ 5; optimum x* = (1, 4.7429994, 3.8211503, 1.3794082), f* = 17.0140173.
NonlinearProgram hs071() {
  NonlinearProgram p;
  p.num_variables = 4;
  p.num_inequality = 1;
  p.num_equality = 1;
  p.lower = Eigen::VectorXd::Constant(4, 1.0);
  p.upper = Eigen::VectorXd::Constant(4, 5.0);
  p.evaluate = [](const Eigen::VectorXd& x, bool d, NlpEvaluation& e) {
    e.objective = x(0) * x(3) * (x(0) + x(1) + x(2)) + x(2);
    e.inequality = Eigen::VectorXd::Constant(1, 25.0 - x.prod());
    e.equality = Eigen::VectorXd::Constant(1, x.squaredNorm() - 40.0);
    if (!d) return;
    e.gradient.resize(4);
    e.gradient << x(3) * (2 * x(0) + x(1) + x(2)), x(0) * x(3), x(0) * x(3) + 1.0,
        x(0) * (x(0) + x(1) + x(2));
    e.inequality_jacobian.resize(1, 4);
    for (int i = 0; i < 4; ++i) e.inequality_jacobian(0, i) = -x.prod() / x(i);
    e.equality_jacobian = 2.0 * x.transpose();
  };
  return p;
}

TEST(NonlinearProgram, SolvesHockSchittkowski71) {
  Eigen::VectorXd x0(4);
  x0 << 1, 5, 5, 1;
  const NlpResult r = solve_nlp(hs071(), x0);
  ASSERT_EQ(r.status, NlpStatus::kConverged) << r.message;
  EXPECT_NEAR(r.objective, 17.0140173, 1e-6);
  Eigen::VectorXd xs(4);
  xs << 1.0, 4.7429994, 3.8211503, 1.3794082;
  EXPECT_LT((r.x - xs).norm(), 1e-5);
  EXPECT_LE(r.max_violation, 1e-8);
  EXPECT_GT(r.evaluations, 1);
}

TEST(NonlinearProgram, ReportsLimitsAndModelErrorsAsStatus) {
  Eigen::VectorXd x0(4);
  x0 << 1, 5, 5, 1;
  NlpOptions few;
  few.max_evaluations = 2;
  EXPECT_EQ(solve_nlp(hs071(), x0, few).status, NlpStatus::kMaxEvaluations);

  NonlinearProgram bad = hs071();
  bad.evaluate = [](const Eigen::VectorXd&, bool, NlpEvaluation&) {
    throw std::runtime_error("model broke");
  };
  const NlpResult r = solve_nlp(bad, x0);
  EXPECT_EQ(r.status, NlpStatus::kModelError);
  EXPECT_NE(r.message.find("model broke"), std::string::npos);

  NonlinearProgram nan = hs071();
  const auto good = nan.evaluate;
  nan.evaluate = [good](const Eigen::VectorXd& x, bool d, NlpEvaluation& e) {
    good(x, d, e);
    e.objective = std::nan("");
  };
  EXPECT_EQ(solve_nlp(nan, x0).status, NlpStatus::kModelError);

  NonlinearProgram wrong = hs071();
  wrong.evaluate = [good](const Eigen::VectorXd& x, bool d, NlpEvaluation& e) {
    good(x, d, e);
    e.inequality.resize(3);
  };
  EXPECT_EQ(solve_nlp(wrong, x0).status, NlpStatus::kModelError);
}

TEST(NonlinearProgram, InfeasibleProblemIsNotConverged) {
  // x ≥ 2 and x ≤ 1 at once.
  NonlinearProgram p;
  p.num_variables = 1;
  p.num_inequality = 2;
  p.evaluate = [](const Eigen::VectorXd& x, bool d, NlpEvaluation& e) {
    e.objective = x(0) * x(0);
    e.inequality.resize(2);
    e.inequality << 2.0 - x(0), x(0) - 1.0;
    e.equality.resize(0);
    if (!d) return;
    e.gradient = Eigen::VectorXd::Constant(1, 2 * x(0));
    e.inequality_jacobian.resize(2, 1);
    e.inequality_jacobian << -1.0, 1.0;
    e.equality_jacobian.resize(0, 1);
  };
  const NlpResult r = solve_nlp(p, Eigen::VectorXd::Constant(1, 0.0));
  EXPECT_FALSE(r.usable()) << to_string(r.status) << " " << r.message;
  EXPECT_GT(r.max_violation, 0.1);
}

TEST(NonlinearProgram, RejectsMisuse) {
  EXPECT_THROW(solve_nlp(hs071(), Eigen::VectorXd::Zero(3)), std::invalid_argument);
  NonlinearProgram p = hs071();
  p.evaluate = nullptr;
  EXPECT_THROW(solve_nlp(p, Eigen::VectorXd::Ones(4)), std::invalid_argument);
  NlpOptions o;
  o.max_evaluations = 0;
  EXPECT_THROW(solve_nlp(hs071(), Eigen::VectorXd::Ones(4), o), std::invalid_argument);
}

}  // namespace
}  // namespace stride::analysis
