// Pattern search (Bauer2016 Sec. 3.2) and the NLopt comparison methods on problems with known
// minima.
#include "stride/analysis/derivative_free.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace stride::analysis {
namespace {

DerivativeFreeOptions box(int n, double lo, double hi) {
  DerivativeFreeOptions o;
  o.lower = Eigen::VectorXd::Constant(n, lo);
  o.upper = Eigen::VectorXd::Constant(n, hi);
  return o;
}

// f = (x0 − 0.3)² + 10 (x1 + 0.7)²: minimum 0 at (0.3, −0.7).
BatchObjective quadratic(int* calls = nullptr, int* points = nullptr) {
  return [calls, points](const std::vector<Eigen::VectorXd>& xs) {
    if (calls) ++*calls;
    if (points) *points += static_cast<int>(xs.size());
    std::vector<double> v;
    for (const auto& x : xs) v.push_back(std::pow(x(0) - 0.3, 2) + 10 * std::pow(x(1) + 0.7, 2));
    return v;
  };
}

TEST(PatternSearch, FindsTheMinimumOfAQuadraticToTheMesh) {
  DerivativeFreeOptions o = box(2, -2, 2);
  o.initial_step = 0.25;
  o.mesh_tolerance = 1e-5;
  int calls = 0, points = 0;
  const auto r = pattern_search(quadratic(&calls, &points), Eigen::Vector2d(1.0, 1.0), o);
  EXPECT_EQ(r.status, DerivativeFreeStatus::kConverged);
  // The minimum lies on the mesh (0.3 = 1 − 0.7 is not a multiple of 0.25/2^k, so within a step).
  EXPECT_NEAR(r.x(0), 0.3, 2e-5);
  EXPECT_NEAR(r.x(1), -0.7, 2e-5);
  EXPECT_LT(r.final_step, 1e-5);
  EXPECT_GE(r.final_step, 0.5e-5);
  // Every distinct point is evaluated once; one batch per poll plus the start.
  EXPECT_EQ(points, r.evaluations);
  EXPECT_LE(calls, r.iterations + 1);  // a poll whose points are all cached makes no call
  EXPECT_GT(calls, 10);
  EXPECT_EQ(static_cast<int>(r.history.size()), r.evaluations);
}

TEST(PatternSearch, PaperRuleMovesWithEqualStepsAndHalvesOnNoImprovement) {
  // One coordinate, f = |x − 1|, start 0, Δ0 = 0.4: the centre walks 0 → 0.4 → 0.8 (two moves
  // with Δ unchanged), then 1.2 is worse, Δ halves to 0.2: 1.0 is the minimum exactly.
  DerivativeFreeOptions o = box(1, -5, 5);
  o.initial_step = 0.4;
  o.mesh_tolerance = 0.1;
  const auto r = pattern_search(
      [](const std::vector<Eigen::VectorXd>& xs) {
        std::vector<double> v;
        for (const auto& x : xs) v.push_back(std::abs(x(0) - 1.0));
        return v;
      },
      Eigen::VectorXd::Zero(1), o);
  EXPECT_NEAR(r.x(0), 1.0, 1e-12);
  ASSERT_GE(r.history.size(), 5u);
  EXPECT_DOUBLE_EQ(r.history[1].x(0), 0.4);
  EXPECT_DOUBLE_EQ(r.history[3].x(0), 0.8);
  EXPECT_DOUBLE_EQ(r.final_step, 0.05);
}

TEST(PatternSearch, RespectsBoundsAndSkipsFailedPoints) {
  // Minimum of the quadratic at x1 = −0.7 lies outside [−0.5, 2]: the search stops on the bound.
  DerivativeFreeOptions o = box(2, -0.5, 2);
  o.mesh_tolerance = 1e-4;
  const auto r = pattern_search(quadratic(), Eigen::Vector2d(1.0, 1.0), o);
  EXPECT_NEAR(r.x(1), -0.5, 1e-12);
  EXPECT_NEAR(r.x(0), 0.3, 1e-4);
  for (const auto& e : r.history) EXPECT_GE(e.x(1), -0.5);
  // A NaN region (x0 < 0.5) is never accepted, even though the true minimum lies in it.
  const auto nan_left = [](const std::vector<Eigen::VectorXd>& xs) {
    std::vector<double> v;
    for (const auto& x : xs) v.push_back(x(0) < 0.5 ? std::nan("") : std::pow(x(0) - 0.3, 2) + x(1) * x(1));
    return v;
  };
  const auto s = pattern_search(nan_left, Eigen::Vector2d(1.0, 1.0), o);
  EXPECT_GE(s.x(0), 0.5);
  EXPECT_NEAR(s.x(0), 0.5, 1e-4);
  EXPECT_TRUE(std::isfinite(s.value));
}

TEST(PatternSearch, ReportsEvaluationCapAndFailedStart) {
  DerivativeFreeOptions o = box(2, -2, 2);
  o.max_evaluations = 9;
  const auto r = pattern_search(quadratic(), Eigen::Vector2d(1.0, 1.0), o);
  EXPECT_EQ(r.status, DerivativeFreeStatus::kMaxEvaluations);
  EXPECT_LE(r.evaluations, 9);
  const auto f = pattern_search(
      [](const std::vector<Eigen::VectorXd>& xs) { return std::vector<double>(xs.size(), INFINITY); },
      Eigen::Vector2d(1.0, 1.0), box(2, -2, 2));
  EXPECT_EQ(f.status, DerivativeFreeStatus::kFailure);
  EXPECT_EQ(f.evaluations, 1);
}

TEST(PatternSearch, RejectsBadInput) {
  DerivativeFreeOptions o = box(2, -2, 2);
  EXPECT_THROW(pattern_search(quadratic(), Eigen::Vector3d(0, 0, 0), o), std::invalid_argument);
  EXPECT_THROW(pattern_search(quadratic(), Eigen::Vector2d(3, 0), o), std::invalid_argument);
  EXPECT_THROW(pattern_search(quadratic(), Eigen::Vector2d(NAN, 0), o), std::invalid_argument);
  o.mesh_tolerance = 0;
  EXPECT_THROW(pattern_search(quadratic(), Eigen::Vector2d(0, 0), o), std::invalid_argument);
  o = box(2, 1, 1);
  EXPECT_THROW(pattern_search(quadratic(), Eigen::Vector2d(1, 1), o), std::invalid_argument);
  EXPECT_THROW(pattern_search(BatchObjective{}, Eigen::Vector2d(0, 0), box(2, -2, 2)), std::invalid_argument);
}

TEST(NloptDerivativeFree, BobyqaAndSbplxFindTheQuadraticsMinimum) {
  for (const NloptMethod m : {NloptMethod::kBobyqa, NloptMethod::kSbplx}) {
    DerivativeFreeOptions o = box(2, -2, 2);
    o.xtol_abs = 1e-7;
    const auto r = minimize_nlopt(m, quadratic(), Eigen::Vector2d(1.0, 1.0), o);
    EXPECT_EQ(r.status, DerivativeFreeStatus::kConverged) << r.method << ": " << r.message;
    EXPECT_NEAR(r.x(0), 0.3, 1e-5) << r.method;
    EXPECT_NEAR(r.x(1), -0.7, 1e-5) << r.method;
    EXPECT_EQ(static_cast<int>(r.history.size()), r.evaluations);
  }
}

TEST(NloptDerivativeFree, AnObjectiveThatThrowsIsReportedNotSwallowed) {
  const BatchObjective bad = [](const std::vector<Eigen::VectorXd>&) -> std::vector<double> {
    throw std::runtime_error("inner loop broke");
  };
  EXPECT_THROW(
      {
        try {
          minimize_nlopt(NloptMethod::kSbplx, bad, Eigen::Vector2d(1, 1), box(2, -2, 2));
        } catch (const std::runtime_error& e) {
          EXPECT_NE(std::string(e.what()).find("inner loop broke"), std::string::npos);
          throw;
        }
      },
      std::runtime_error);
}

}  // namespace
}  // namespace stride::analysis
