// The passive bipedal SLIP (issue #4): Visser et al. Sec. II, eqs. (1)–(4); natural gaits as in
// Geyer, Seyfarth & Blickhan 2006.

#include "stride/models/slip/passive_slip.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>

#include "stride/hybrid/simulator.hpp"
#include "stride/studies/slip_analysis.hpp"

namespace slip = stride::models::slip;
namespace hy = stride::hybrid;
using slip::Matrix;
using slip::Vector;

namespace {

// The reference energy of the 1.18 m/s gait lies in (150, 154) J (measured gait family).
const slip::PassiveGait& paper_gait() {
  static const slip::PassiveGait g = slip::find_passive_gait_at_speed(slip::SlipParams{}, 1.18, 150.0, 154.0);
  return g;
}

hy::SimulatorOptions tight() {
  hy::SimulatorOptions s;
  s.rtol = 1e-12;
  s.atol = 1e-13;
  s.record_dense_output = false;
  return s;
}

}  // namespace

TEST(SlipParams, ValidateRejectsNonsense) {
  slip::SlipParams p;
  EXPECT_NO_THROW(p.validate());
  p.hip_mass = -1;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = {};
  p.transition_margin = 2.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = {};
  p.stiffness_max = 100.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = {};
  p.attack_angle = 2.0;
  EXPECT_THROW(make_passive_slip(p), std::invalid_argument);
  EXPECT_THROW(slip::passive_slip_energy(slip::SlipParams{}, Vector::Zero(3)), std::invalid_argument);
}

// Energy of eq. (4) is conserved by the flow and by both resets (the new leg touches down at its
// rest length, the trailing leg lifts off at its rest length): H at every event, on both sides,
// equals H(0) to 1e-9 relative over 20 steps (rtol 1e-12), from a perturbed (non-periodic) start.
TEST(SlipPassive, EnergyConservedOverTwentySteps) {
  const slip::SlipParams p;
  const auto& g = paper_gait();
  ASSERT_TRUE(g.found) << g.message;
  Vector x0 = g.midstance_state;
  x0[3] += 0.02;  // small vertical momentum: a nearby non-periodic motion on another level
  hy::Simulator sim(slip::make_passive_slip(p), tight());
  const double h0 = slip::passive_slip_energy(p, x0);
  const hy::SimulationResult r = sim.run(0, 0.0, x0, 20 * g.step_time + 0.01);
  ASSERT_EQ(r.status.reason, hy::StopReason::kEndTime) << r.status.message;
  int liftoffs = 0;
  for (const auto& e : r.trajectory.events) {
    EXPECT_NEAR(slip::passive_slip_energy(p, e.state_before), h0, 1e-9 * h0)
        << e.guard_name << " at " << e.time;
    EXPECT_NEAR(slip::passive_slip_energy(p, e.state_after), h0, 1e-9 * h0)
        << e.guard_name << " at " << e.time;
    liftoffs += e.guard_name == "liftoff";
  }
  EXPECT_GE(liftoffs, 19);
  EXPECT_NEAR(slip::passive_slip_energy(p, r.final_state), h0, 1e-9 * h0);
}

// Guard signs along the gait: touchdown is q2 falling through L0 sin α0 (eq. (1)), lift-off the
// trailing leg lengthening through L0 (eq. (2)); the resets keep leg lengths continuous.
TEST(SlipPassive, GuardSignsAndResets) {
  const slip::SlipParams p;
  const auto& g = paper_gait();
  ASSERT_TRUE(g.found);
  const hy::HybridSystem sys = slip::make_passive_slip(p);
  const auto& single = sys.mode(0);
  const auto& dbl = sys.mode(1);
  // touchdown state: g = 0, ∇g·f < 0
  const Vector& xt = g.touchdown_state;
  Vector f(4), grad(4);
  single.flow.rhs(0, xt, f);
  single.guards[0].gradient(0, xt, grad);
  EXPECT_NEAR(single.guards[0].function(0, xt), 0.0, 1e-9);
  EXPECT_LT(grad.dot(f), 0.0);
  // at mid-stance the touchdown guard is positive (hip above L0 sin α0), the fall guard too
  EXPECT_GT(single.guards[0].function(0, g.midstance_state), 0.0);
  EXPECT_GT(single.guards[1].function(0, g.midstance_state), 0.0);
  // the touchdown reset places the leading foot at L0: L2 = L0 after the reset
  const Vector xd = single.guards[0].reset(0, xt);
  ASSERT_EQ(xd.size(), 5);
  EXPECT_NEAR(std::hypot(xd[0] - xd[4], xd[1]), p.rest_length, 1e-9);
  // lift-off state: L1 = L0, ∇g·f > 0; the leading leg is compressed (its guard negative)
  const Vector& xl = g.liftoff_state;
  Vector f5(5), grad5(5);
  dbl.flow.rhs(0, xl, f5);
  dbl.guards[0].gradient(0, xl, grad5);
  EXPECT_NEAR(dbl.guards[0].function(0, xl), 0.0, 1e-9);
  EXPECT_GT(grad5.dot(f5), 0.0);
  EXPECT_LT(dbl.guards[1].function(0, xl), 0.0);
  // relabelling c2 → c1: the new stance leg has the old leading leg's length
  const Vector xs = dbl.guards[0].reset(0, xl);
  EXPECT_NEAR(std::hypot(xs[0], xs[1]), std::hypot(xl[0] - xl[4], xl[1]), 1e-14);
  // symmetric gait: lift-off mirrors touchdown, ξ_lo = L0 cos α0, q2_lo = L0 sin α0
  EXPECT_NEAR(xl[0], p.rest_length * std::cos(p.attack_angle), 1e-8);
  EXPECT_NEAR(xl[1], p.rest_length * std::sin(p.attack_angle), 1e-8);
}

// Analytic flow Jacobians, guard gradients and reset Jacobians against central differences.
TEST(SlipPassive, DerivativesMatchDifferences) {
  const hy::HybridSystem sys = slip::make_passive_slip(slip::SlipParams{});
  const auto& g = paper_gait();
  for (int m = 0; m < 2; ++m) {
    const auto& mode = sys.mode(m);
    const int n = mode.dimension;
    Vector x = m == 0 ? Vector(g.touchdown_state) : Vector(g.liftoff_state);
    x[0] += 0.01;
    x[1] -= 0.005;
    Matrix ja = Matrix::Zero(n, n), jd(n, n);
    mode.flow.jacobian(0, x, ja);
    const double h = 1e-6;
    for (int j = 0; j < n; ++j) {
      Vector xp = x, xm = x, fp(n), fm(n);
      xp[j] += h;
      xm[j] -= h;
      mode.flow.rhs(0, xp, fp);
      mode.flow.rhs(0, xm, fm);
      jd.col(j) = (fp - fm) / (2 * h);
    }
    EXPECT_LT((ja - jd).cwiseAbs().maxCoeff(), 1e-5 * (1.0 + ja.cwiseAbs().maxCoeff())) << "mode " << m;
    for (const auto& guard : mode.guards) {
      if (!guard.gradient) continue;
      Vector ga(n), gd(n);
      guard.gradient(0, x, ga);
      for (int j = 0; j < n; ++j) {
        Vector xp = x, xm = x;
        xp[j] += h;
        xm[j] -= h;
        gd[j] = (guard.function(0, xp) - guard.function(0, xm)) / (2 * h);
      }
      EXPECT_LT((ga - gd).cwiseAbs().maxCoeff(), 1e-8) << guard.name;
      if (!guard.reset) continue;
      const int nt = static_cast<int>(guard.reset(0, x).size());
      Matrix ra = Matrix::Zero(nt, n), rd(nt, n);
      guard.reset_jacobian(0, x, ra);
      for (int j = 0; j < n; ++j) {
        Vector xp = x, xm = x;
        xp[j] += h;
        xm[j] -= h;
        rd.col(j) = (guard.reset(0, xp) - guard.reset(0, xm)) / (2 * h);
      }
      EXPECT_LT((ra - rd).cwiseAbs().maxCoeff(), 1e-8) << guard.name;
    }
  }
}

// The natural gait is a fixed point of the touchdown map: P(x*) = x* (to the integration error),
// its monodromy by finite differences and by variational equations with saltation matrices agree,
// and energy conservation shows as one multiplier equal to 1.
TEST(SlipPassive, PeriodicOrbitAndMonodromyTwoWays) {
  const slip::SlipParams p;
  const auto& g = paper_gait();
  ASSERT_TRUE(g.found);
  const stride::studies::PassiveGaitStability s = stride::studies::passive_gait_stability(p, g);
  ASSERT_TRUE(s.ok) << s.message;
  // the shooting integrates at rtol 1e-11; the map evaluation adds its own error of that order
  // relative to |p1| ≈ 19 kg m/s
  EXPECT_LT(s.return_error, 1e-7);
  ASSERT_EQ(s.monodromy_fd.rows(), 3);
  // central differences with h = cbrt(rtol)·max(1, |z|) carry O(h²) truncation errors, ~1e-5 of
  // the largest entry at |z| ≈ 19
  const double scale = s.monodromy_variational.cwiseAbs().maxCoeff();
  EXPECT_LT((s.monodromy_fd - s.monodromy_variational).cwiseAbs().maxCoeff(), 1e-4 * scale);
  EXPECT_NEAR(s.energy_multiplier_variational, 1.0, 1e-6);
  EXPECT_NEAR(s.energy_multiplier_fd, 1.0, 1e-5);
  EXPECT_NEAR(s.nontrivial_radius_fd, s.nontrivial_radius_variational, 1e-4);
  // Measured: the 1.18 m/s gait has a complex pair 0.081 ± 1.097i, |λ| = 1.100 > 1: unstable on
  // its energy level. (Not area-preserving: the double-support potential depends on where the
  // foot landed, so the step map is not symplectic and |λ1 λ2| ≠ 1 in general.)
  EXPECT_GT(s.nontrivial_radius_variational, 1.0);
}

// Along the family the nontrivial multipliers enter the unit circle at higher energy: at 157 J
// (1.257 m/s) the gait is stable on its level set, |λ| = 0.925 (measured) — consistent with
// Geyer et al. 2006, who report asymptotically stable walking of the bipedal SLIP in a bounded
// region of stiffness, angle of attack and energy.
TEST(SlipPassive, HighEnergyGaitIsStable) {
  const slip::SlipParams p;
  const slip::PassiveGait g = slip::find_passive_gait(p, 157.0);
  ASSERT_TRUE(g.found);
  const stride::studies::PassiveGaitStability s = stride::studies::passive_gait_stability(p, g);
  ASSERT_TRUE(s.ok) << s.message;
  EXPECT_LT(s.nontrivial_radius_variational, 1.0);
  EXPECT_NEAR(s.nontrivial_radius_fd, s.nontrivial_radius_variational, 1e-4);
}

// CVODE and Boost.Odeint give the same step: step length and time to 1e-7.
TEST(SlipPassive, CvodeAndOdeintAgree) {
  const slip::SlipParams p;
  const auto& g = paper_gait();
  ASSERT_TRUE(g.found);
  slip::GaitSearchOptions o;
  o.simulator.backend = hy::Backend::kOdeint;
  o.simulator.rtol = 1e-11;
  o.simulator.atol = 1e-12;
  const slip::PassiveGait go = slip::passive_step_from_midstance(p, g.midstance_height, g.energy, o);
  ASSERT_TRUE(go.found) << go.message;
  EXPECT_NEAR(go.step_length, g.step_length, 1e-7);
  EXPECT_NEAR(go.step_time, g.step_time, 1e-7);
  EXPECT_NEAR(go.shooting_residual, 0.0, 1e-6);
  EXPECT_LT((go.touchdown_state - g.touchdown_state).cwiseAbs().maxCoeff(), 1e-7);
}

// The symmetric gaits form a family in E; speed grows with energy across the family we measured
// (E = 148..156 J), and none exists at 158 J (measured: the family's mid-stance height reaches
// L0 = 1 m near 157.5 J — y = 0.9974 m at 157 J — where the stance spring would be at rest and
// walking turns into a flight phase).
TEST(SlipPassive, GaitFamilyOverEnergy) {
  const slip::SlipParams p;
  double last_speed = 0.0;
  for (double e : {148.0, 152.0, 156.0}) {
    const slip::PassiveGait g = slip::find_passive_gait(p, e);
    ASSERT_TRUE(g.found) << e;
    EXPECT_NEAR(slip::passive_slip_energy(p, g.midstance_state), e, 1e-9 * e);
    EXPECT_GT(g.speed, last_speed);
    EXPECT_NEAR(g.speed, g.step_length / g.step_time, 1e-14);
    last_speed = g.speed;
  }
  EXPECT_FALSE(slip::find_passive_gait(p, 158.0).found);
}
