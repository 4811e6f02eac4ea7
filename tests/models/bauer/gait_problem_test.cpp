// The trajectory-optimization problem of Bauer2016 Sec. 3.1 (gait_problem.hpp) checked against
// independent computations: the closed-loop walker's own closed form and flow (FiveLinkWalker,
// which computes δ0 through the impact map and u, F1 through the controller), central
// differences for every exact derivative, and the energy balance of a periodic step.
#include "stride/models/bauer/gait_problem.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "stride/models/hzd/test_gait.hpp"

namespace stride::models::bauer {
namespace {

using multibody::FiveLinkBiped;

// The shipped Bauer test gait (a feasible gait at 1.0 m/s, degree 5), elevated to `degree`.
struct Fixture {
  std::shared_ptr<const FiveLinkBiped> biped = std::make_shared<const FiveLinkBiped>();
  hzd::TestGaitDesign design = hzd::design_test_gait(hzd::bauer_test_gait());
  GaitProblem problem(int degree, int n_theta, CouplingSet couplings = {}) const {
    GaitProblemSpec spec;
    spec.biped = biped;
    spec.degree = degree;
    spec.n_theta = n_theta;
    spec.target_speed = 1.0;
    spec.couplings = std::move(couplings);
    return GaitProblem(spec);
  }
};

TEST(BauerGaitProblem, DegreeElevationKeepsTheCurve) {
  Eigen::MatrixXd a(2, 4);
  a << 0.1, -0.3, 0.7, 0.2, 1.0, 0.5, -0.2, 0.4;
  const Eigen::MatrixXd b = elevate_bezier(a, 9);
  ASSERT_EQ(b.cols(), 10);
  for (double s : {0.0, 0.13, 0.5, 0.91, 1.0}) {
    Eigen::VectorXd va = Eigen::VectorXd::Zero(2), vb = Eigen::VectorXd::Zero(2);
    for (int j = 0; j <= 3; ++j)
      va += a.col(j) * std::tgamma(4) / (std::tgamma(j + 1) * std::tgamma(4 - j)) * std::pow(s, j) *
            std::pow(1 - s, 3 - j);
    for (int j = 0; j <= 9; ++j)
      vb += b.col(j) * std::tgamma(10) / (std::tgamma(j + 1) * std::tgamma(10 - j)) * std::pow(s, j) *
            std::pow(1 - s, 9 - j);
    EXPECT_LT((va - vb).norm(), 1e-13) << s;
  }
  EXPECT_THROW(elevate_bezier(a, 2), std::invalid_argument);
}

// The same gait through two independent routes: our sums over samples against the walker's
// closed form (V0 by the same trapezoid, δ0 from the impact map instead of eq. (19)), and our
// torques and contact forces against the controller's at the same manifold states.
TEST(BauerGaitProblem, MatchesTheClosedLoopWalker) {
  Fixture f;
  const GaitProblem problem = f.problem(8, 401);
  const Eigen::VectorXd p = problem.parameters(f.design.gait);
  const GaitValues v = problem.evaluate(p);
  ASSERT_TRUE(v.cycle_exists);
  const auto walker = std::make_shared<const hzd::FiveLinkWalker>(f.biped, v.gait);
  const hzd::HzdSummary sum = hzd::summarize_hzd(*walker);
  EXPECT_NEAR(v.delta0, sum.closed_form.delta0, 1e-11);
  EXPECT_NEAR(v.v0_minus, sum.closed_form.v0_minus, 1e-9 * std::abs(sum.closed_form.v0_minus));
  ASSERT_TRUE(sum.closed_form.l1_star.has_value());
  EXPECT_NEAR(v.l1_star, *sum.closed_form.l1_star, 1e-9 * std::abs(v.l1_star));
  EXPECT_NEAR(v.step_time, sum.step_time, 1e-9 * sum.step_time);
  EXPECT_NEAR(v.step_length, sum.step_length, 1e-12);
  // The elevated gait is the design's gait, which the lean solve put at 1.0 m/s.
  EXPECT_NEAR(v.speed, 1.0, 1e-8);
  EXPECT_NEAR(v.equality(0), 0.0, 1e-8);
  Eigen::VectorXd dx(10), u(4);
  for (int i : {0, 57, 200, 333, 400}) {
    const Eigen::VectorXd x = walker->surface_state(v.theta(i), v.l1(i));
    walker->flow(x, dx, u);
    EXPECT_LT((u - v.u.col(i)).norm(), 1e-8 * (1.0 + u.norm())) << "sample " << i;
    const Eigen::Vector2d f1 = walker->stance_force(x);
    EXPECT_LT((f1 - v.stance_force.col(i)).norm(), 1e-8 * f1.norm()) << "sample " << i;
    EXPECT_NEAR(walker->angular_momentum(x), v.l1(i), 1e-9 * std::abs(v.l1(i)));
  }
  // The impulse and the kinetic energies against the plastic impact at θ⁻.
  const Eigen::VectorXd xm = walker->surface_state(v.gait.theta_minus, v.l1_star);
  const auto imp = walker->generic().impact_result(xm);
  EXPECT_LT((imp.impulse - v.impulse).norm(), 1e-8 * imp.impulse.norm());
  EXPECT_NEAR(imp.kinetic_energy_before, v.kinetic_minus, 1e-9 * v.kinetic_minus);
  EXPECT_NEAR(imp.kinetic_energy_after, v.kinetic_plus, 1e-9 * v.kinetic_plus);
}

// Net actuator work over a periodic step = the kinetic energy lost at impact (the potential
// energy and the stored spring energy return to their start values), Bauer2016 Sec. 4.1: e_mech⁺
// − e_mech⁻ = e_imp. The trapezoid in time is second order: without coupling 401 samples give
// 1e-6; the coupled robot's larger, sign-changing joint powers need more samples, and the
// imbalance falls by ≈ 4 per doubling of n_θ.
TEST(BauerGaitProblem, NetActuatorWorkBalancesTheImpactLoss) {
  Fixture f;
  auto imbalance = [&](const CouplingSet& c, int n) {
    const GaitProblem problem = f.problem(8, n, c);
    const GaitValues v = problem.evaluate(problem.parameters(f.design.gait));
    const auto& e = v.energies;
    EXPECT_GT(e.e_imp, 0.0);
    EXPECT_GE(e.c_t, e.e_stat);
    EXPECT_GE(e.c_t, e.e_mech_plus - 1e-12);
    return e.e_mech_plus - e.e_mech_minus - e.e_imp;
  };
  EXPECT_LT(std::abs(imbalance(CouplingSet{}, 401)), 1e-6);
  CouplingSet lsls;
  lsls.couplings.push_back({Coupling::kShankShank, 2250.0, 1.0, 0.0, 0.364});
  const double e401 = imbalance(lsls, 401), e801 = imbalance(lsls, 801), e1601 = imbalance(lsls, 1601);
  RecordProperty("imbalance_401_801_1601",
                 std::to_string(e401) + " " + std::to_string(e801) + " " + std::to_string(e1601));
  EXPECT_NEAR(e801 / e401, 0.25, 0.05);
  EXPECT_NEAR(e1601 / e801, 0.25, 0.05);
  EXPECT_LT(std::abs(e1601), 2e-6);
}

// Every exact derivative against central differences.
TEST(BauerGaitProblem, ExactJacobiansMatchCentralDifferences) {
  Fixture f;
  CouplingSet lsls;
  lsls.couplings.push_back({Coupling::kShankShank, 2250.0, 1.0, 0.0, 0.364});
  const GaitProblem problem = f.problem(6, 61, lsls);
  const Eigen::VectorXd p = problem.parameters(f.design.gait);
  GaitProblemOutput exact;
  problem.evaluate(p, true, exact);
  const int np = problem.num_parameters();
  ASSERT_EQ(exact.gradient.size(), np);
  double worst = 0.0;
  for (int k = 0; k < np; ++k) {
    const double h = 1e-6;
    Eigen::VectorXd pp = p, pm = p;
    pp(k) += h;
    pm(k) -= h;
    GaitProblemOutput a, b;
    problem.evaluate(pp, false, a);
    problem.evaluate(pm, false, b);
    const double dg = (a.objective - b.objective) / (2 * h);
    EXPECT_NEAR(exact.gradient(k), dg, 1e-6 * (1.0 + std::abs(dg))) << "objective, p" << k;
    const Eigen::VectorXd di = (a.inequality - b.inequality) / (2 * h);
    const Eigen::VectorXd de = (a.equality - b.equality) / (2 * h);
    const Eigen::VectorXd ei = exact.inequality_jacobian.col(k);
    for (int r = 0; r < di.size(); ++r) {
      const double err = std::abs(ei(r) - di(r)) / (1.0 + std::abs(di(r)));
      worst = std::max(worst, err);
      EXPECT_LT(err, 1e-5) << problem.layout().name(r) << ", p" << k;
    }
    EXPECT_LT((exact.equality_jacobian.col(k) - de).norm(), 1e-6 * (1.0 + de.norm())) << "p" << k;
  }
  RecordProperty("worst_relative_error", std::to_string(worst));
}

TEST(BauerGaitProblem, RejectsBadInput) {
  Fixture f;
  const GaitProblem problem = f.problem(6, 41);
  EXPECT_THROW(problem.evaluate(Eigen::VectorXd::Zero(3)), std::invalid_argument);
  Eigen::VectorXd p = problem.parameters(f.design.gait);
  p(2) = std::nan("");
  EXPECT_THROW(problem.evaluate(p), std::invalid_argument);
  GaitProblemSpec bad;
  bad.degree = 2;
  EXPECT_THROW(GaitProblem{bad}, std::invalid_argument);
  bad = {};
  bad.target_speed = -1;
  EXPECT_THROW(GaitProblem{bad}, std::invalid_argument);
}

}  // namespace
}  // namespace stride::models::bauer
