// The controlled V-SLIP (issue #4): Visser et al. Sec. III, eqs. (5)–(10), Proposition 1,
// cost of transport eq. (20), paper values of Sec. VI.

#include "stride/models/slip/vslip.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>

#include "stride/studies/slip_analysis.hpp"

namespace slip = stride::models::slip;
namespace hy = stride::hybrid;
using slip::Vector;

namespace {

std::shared_ptr<const slip::ReferenceGait> reference() {
  static const auto ref =
      std::make_shared<const slip::ReferenceGait>(slip::make_reference_gait(slip::SlipParams{}));
  return ref;
}

// A double-support state off the reference: hip 1 cm low, 5 % fast, moving down.
Vector double_support_state() {
  const auto& td = reference()->touchdown_state();
  const slip::SlipParams p;
  Vector x(6);
  x << td[0] + 0.08, td[1] - 0.01, td[2] * 1.05, td[3] + 1.0, td[4],
      td[0] + p.rest_length * std::cos(p.attack_angle);
  return x;
}

Vector single_support_state() {
  Vector x = reference()->midstance_state();
  x[0] += 0.03;
  x[1] -= 0.005;
  x[3] -= 0.4;
  return x;
}

// The drift f (u = 0) and input fields g_i of a phase, from the port-Hamiltonian spec.
struct Fields {
  hy::PortHamiltonianFlow phf;
  Vector drift(const Vector& x) const {
    hy::PortHamiltonianSpec s = phf.spec();
    s.input = [](double, hy::VecRef, hy::VecOut u) { u.setZero(); };
    hy::PortHamiltonianFlow f0(s);
    Vector dx(x.size());
    f0.evaluate(0, x, dx);
    return dx;
  }
  Vector input_field(const Vector& x, int i) const {
    hy::Matrix b = hy::Matrix::Zero(x.size(), 2);
    phf.spec().input_matrix(0, x, b);
    return b.col(i);
  }
};

}  // namespace

// The analytic Lie derivatives of the controller against central differences of h1, L_f h1 and
// h2 along the drift and input vector fields.
TEST(SlipVslip, LieDerivativesMatchDifferences) {
  const slip::SlipParams p;
  const auto ref = reference();
  for (auto phase : {slip::VslipPhase::kSingle, slip::VslipPhase::kDouble}) {
    const Vector x = phase == slip::VslipPhase::kSingle ? single_support_state() : double_support_state();
    const Fields f{slip::make_vslip_port_hamiltonian(p, ref, phase)};
    const auto c = slip::vslip_control(p, *ref, phase, x);
    auto along = [&](const Vector& v, auto get) {
      const double e = 1e-6;
      return (get(slip::vslip_control(p, *ref, phase, x + e * v)) -
              get(slip::vslip_control(p, *ref, phase, x - e * v))) /
             (2 * e);
    };
    const Vector fx = f.drift(x);
    EXPECT_NEAR(along(fx, [](const slip::VslipControl& k) { return k.h1; }), c.lf_h1, 1e-7);
    EXPECT_NEAR(along(fx, [](const slip::VslipControl& k) { return k.lf_h1; }), c.lf2_h1, 1e-6);
    EXPECT_NEAR(along(fx, [](const slip::VslipControl& k) { return k.h2; }), c.lf_h2, 1e-6);
    const int legs = phase == slip::VslipPhase::kSingle ? 1 : 2;
    for (int i = 0; i < legs; ++i) {
      const Vector gi = f.input_field(x, i);
      EXPECT_NEAR(along(gi, [](const slip::VslipControl& k) { return k.lf_h1; }), c.lg_lf_h1[i], 1e-9);
      EXPECT_NEAR(along(gi, [](const slip::VslipControl& k) { return k.h2; }), c.lg_h2[i], 1e-9);
      // relative degree: u does not act on h1 directly
      EXPECT_NEAR(along(gi, [](const slip::VslipControl& k) { return k.h1; }), 0.0, 1e-9);
    }
  }
}

// Proposition 1's exact linearization (away from the stiffness bounds): along the closed loop
// ḧ1 = −κ_d ḣ1 − κ_p h1 in single and deep double support, and ḣ2 = −κ_v h2 in deep double
// support (eq. (10)); in the bands (eq. (9)) the h1 dynamics hold too.
TEST(SlipVslip, ClosedLoopErrorDynamics) {
  const slip::SlipParams p;
  const auto ref = reference();
  for (auto phase :
       {slip::VslipPhase::kSingle, slip::VslipPhase::kDouble, slip::VslipPhase::kDoubleTouchdown}) {
    Vector x = phase == slip::VslipPhase::kSingle ? single_support_state() : double_support_state();
    const auto phf = slip::make_vslip_port_hamiltonian(p, ref, phase);
    Vector dx(x.size());
    phf.evaluate(0, x, dx);
    const auto c = slip::vslip_control(p, *ref, phase, x);
    ASSERT_FALSE(c.saturated);
    const double e = 1e-6;
    const auto cp = slip::vslip_control(p, *ref, phase, x + e * dx);
    const auto cm = slip::vslip_control(p, *ref, phase, x - e * dx);
    EXPECT_NEAR((cp.h1 - cm.h1) / (2 * e), c.lf_h1, 1e-7);
    EXPECT_NEAR((cp.lf_h1 - cm.lf_h1) / (2 * e), -p.kappa_d * c.lf_h1 - p.kappa_p * c.h1, 1e-5);
    if (phase == slip::VslipPhase::kDouble) {
      EXPECT_NEAR((cp.h2 - cm.h2) / (2 * e), -p.kappa_v * c.h2, 1e-5);
      EXPECT_EQ(c.law, 10);
    }
  }
}

// Fig. 4 behaviour: from a perturbed start (10 % faster, 0.5 kg m/s downward momentum at
// touchdown) h1 converges (to the integration error) within a few steps and h2 to the floor set
// by the fit mismatch of the reference in single support (measured 4.0e-4 m/s; Visser et al.:
// "the error h2 is never exactly zero"). The energy audit H(t) − H(0) = ∫⟨u|y⟩dt closes to 1e-6
// relative (rtol 1e-10), and every commanded stiffness lies in [k_min, k_max] (Table I).
TEST(SlipVslip, ErrorsConvergeFromPerturbedStart) {
  const slip::SlipParams p;
  const auto ref = reference();
  Vector x0 = ref->touchdown_state();
  x0[2] *= 1.1;
  x0[3] += 0.5;
  const slip::VslipRun r = slip::simulate_vslip(p, ref, x0, 8);
  ASSERT_TRUE(r.completed) << r.status.message;
  EXPECT_GT(r.max_h1.front(), 1e-3);
  EXPECT_GT(r.max_h2.front(), 0.05);
  EXPECT_LT(r.max_h1.back(), 1e-8);
  EXPECT_LT(r.max_h2.back(), 1e-3);
  EXPECT_LT(r.max_h2.back(), 0.01 * r.max_h2.front());
  EXPECT_LT(r.audit_error, 1e-6);
  EXPECT_GE(r.min_stiffness, p.stiffness_min);
  EXPECT_LE(r.max_stiffness, p.stiffness_max);
}

// A large perturbation drives the commanded stiffness into the bounds of eq. (6) (measured: 10000
// N/m when falling fast, 0 N/m when rising); the saturated input is what is applied, the energy
// audit still closes (it does not rely on exact linearization), and the walker recovers.
TEST(SlipVslip, SaturationRespectsBounds) {
  const slip::SlipParams p;
  const auto ref = reference();
  for (double dp2 : {-3.0, 3.0}) {
    Vector x0 = ref->touchdown_state();
    x0[2] *= 1.3;  // 30 % fast, and falling (−3) or rising (+3) at touchdown
    x0[3] += dp2;
    const slip::VslipRun r = slip::simulate_vslip(p, ref, x0, 4, {}, 200, true);
    ASSERT_TRUE(r.completed) << r.status.message;
    EXPECT_TRUE(r.saturated);
    EXPECT_GE(r.min_stiffness, p.stiffness_min);
    EXPECT_LE(r.max_stiffness, p.stiffness_max);
    EXPECT_LT(r.audit_error, 1e-6);
    EXPECT_LT(r.max_h1.back(), 1e-8);  // recovers once the bound is released
    int saturated = 0;
    for (const auto& smp : r.samples) {
      if (!smp.control.saturated) continue;
      ++saturated;
      const auto& c = smp.control;
      const double raw = p.stiffness + c.u_unsaturated[0];
      const double k = c.stiffness[0];
      if (raw < p.stiffness_min) {
        EXPECT_EQ(k, p.stiffness_min);
      }
      if (raw > p.stiffness_max) {
        EXPECT_EQ(k, p.stiffness_max);
      }
      EXPECT_NEAR(c.port_power, c.output.dot(c.u), 1e-9 * (1.0 + std::abs(c.port_power)));
    }
    EXPECT_GT(saturated, 0);
  }
}

// Sec. VI: the V-SLIP walks at 1.18 m/s with C = 3e-3 (eq. (20)). Our reference is the 1.18 m/s
// passive gait, so the closed loop's speed differs from 1.18 m/s only by the fit mismatch
// (measured 1.17991 m/s: tolerance 1e-3 m/s). The cost of transport arises from that mismatch
// alone (C ≡ 0 for an exact reference), so it depends on the fit: ours (16 harmonics) is
// 5.9e-4; we require 0 < C ≤ 3e-3, i.e. at most the paper's value.
TEST(SlipVslip, PaperSpeedAndCostOfTransport) {
  const slip::SlipParams p;
  const auto ref = reference();
  const slip::VslipRun r = slip::simulate_vslip(p, ref, ref->touchdown_state(), 10);
  ASSERT_TRUE(r.completed) << r.status.message;
  EXPECT_NEAR(r.speed, 1.18, 1e-3);
  EXPECT_GT(r.cost_of_transport, 0.0);
  EXPECT_LE(r.cost_of_transport, 3e-3);
  EXPECT_LT(r.audit_error, 1e-6);
  EXPECT_FALSE(r.saturated);
  // nominal control is small (Fig. 12): the stiffness stays within 10 % of k0
  EXPECT_GT(r.min_stiffness, 0.9 * p.stiffness);
  EXPECT_LT(r.max_stiffness, 1.1 * p.stiffness);
}

// The closed-loop gait is a fixed point of the touchdown map (with the D-shift of `wrap`); its
// multipliers by finite differences and by variational equations with saltation matrices agree,
// and it is asymptotically stable (measured max |λ| = 0.0949).
TEST(SlipVslip, PeriodicOrbitMultipliersTwoWays) {
  const slip::SlipParams p;
  const auto ref = reference();
  const stride::studies::VslipOrbit o = stride::studies::vslip_periodic_orbit(p, ref);
  ASSERT_TRUE(o.orbit.converged) << o.orbit.reason;
  ASSERT_EQ(o.multipliers_fd.size(), 4);
  EXPECT_NEAR(std::abs(o.multipliers_fd[0]), std::abs(o.multipliers_variational[0]), 1e-4);
  EXPECT_LT(o.radius_variational, 1.0);
  EXPECT_LT(o.radius_fd, 1.0);
  EXPECT_NEAR(o.speed, 1.18, 1e-3);
  // the orbit lies on the reference's touchdown (c1 = 0 after the shift, q2 = L0 sin α0)
  EXPECT_NEAR(o.orbit.state[4], 0.0, 1e-4);
  EXPECT_NEAR(o.orbit.state[0], ref->phase_origin(), 1e-3);
}

TEST(SlipVslip, MisuseThrows) {
  const slip::SlipParams p;
  slip::VslipOptions o;
  o.wrap = true;  // with audit = true
  EXPECT_THROW(slip::make_vslip(p, reference(), o), std::invalid_argument);
  EXPECT_THROW(slip::make_vslip(p, nullptr), std::invalid_argument);
  EXPECT_THROW(slip::vslip_control(p, *reference(), slip::VslipPhase::kDouble, Vector::Zero(5)),
               std::invalid_argument);
  EXPECT_THROW(slip::simulate_vslip(p, reference(), Vector::Zero(4), 1), std::invalid_argument);
  EXPECT_THROW(slip::vslip_phase(4), std::invalid_argument);
}

// Rough terrain: a single step in the ground between two footholds. Measured: steps of ±1, ±2 cm
// and +5 cm are absorbed (h1 jumps by the step height at the lift-off onto the new level, then
// decays below 1e-5 m within 2–3 steps); a 5 cm step down fails ("flight": the controller holds
// the hip at the reference height above the upper foot, so the stance leg reaches its rest length
// before the swing foot finds the lower ground).
TEST(SlipVslip, SingleStepInTheGround) {
  const slip::SlipParams p;
  const auto ref = reference();
  for (double dz : {-0.02, 0.02, 0.05}) {
    const slip::VslipStepResponse r = slip::vslip_step_response(p, ref, dz, 9);
    ASSERT_TRUE(r.survived) << dz << ": " << r.failure;
    ASSERT_GE(r.disturbed_step, 0);
    EXPECT_NEAR(r.run.max_h1[r.disturbed_step], std::abs(dz), 0.2 * std::abs(dz));
    EXPECT_GT(r.steps_to_recover, 0) << dz;
    EXPECT_LE(r.steps_to_recover, 4) << dz;
    EXPECT_LT(r.run.audit_error, 1e-6);
  }
  const slip::VslipStepResponse down = slip::vslip_step_response(p, ref, -0.05, 9);
  EXPECT_FALSE(down.survived);
  EXPECT_NE(down.failure.find("flight"), std::string::npos) << down.failure;
}

// Basin slices at mid-stance (7×7, hip height × horizontal momentum): the passive 1.18 m/s gait is
// unstable (|λ| = 1.10) and many nearby starts fall within 20 steps, while the controlled V-SLIP
// converges to its orbit from every one of them (measured 15×15 over the wider box
// y ∈ [0.888, 0.999] m, q̇1 ∈ [0.21, 2.3] m/s: 219 of 225 converge).
TEST(SlipVslip, BasinSliceLargerThanPassive) {
  const slip::SlipParams p;
  const auto ref = reference();
  const slip::PassiveGait g = slip::find_passive_gait(p, ref->energy());
  ASSERT_TRUE(g.found);
  const double y = g.midstance_height;
  namespace studies = stride::studies;
  studies::SliceGrid grid;
  grid.height_lo = y - 0.02;
  grid.height_hi = y + 0.02;
  grid.resolution = 7;
  grid.momentum_lo = 0.9 * g.midstance_state[2];
  grid.momentum_hi = 1.1 * g.midstance_state[2];
  grid.max_steps = 20;
  grid.tolerance = 1e-6;
  hy::SimulatorOptions so;  // CVODE BDF
  so.rtol = 1e-9;
  so.atol = 1e-10;
  const auto passive = studies::passive_basin_slice(p, g, grid, so);
  so.rtol = 1e-8;
  so.atol = 1e-9;
  const auto orbit = studies::vslip_midstance_orbit(p, ref, so);
  grid.momentum_lo = 0.9 * orbit.state[2];
  grid.momentum_hi = 1.1 * orbit.state[2];
  grid.max_steps = 30;
  grid.tolerance = 1e-5;
  const auto active = studies::vslip_basin_slice(p, ref, orbit, grid, so);
  using stride::analysis::SampleClass;
  EXPECT_GT(passive.count(SampleClass::kFell), 10);
  EXPECT_EQ(active.count(SampleClass::kConverged), 49);
}

// The port of eq. (5): y = Bᵀ∂H/∂p (PortHamiltonianFlow::output) is the controller's Bᵀq̇, the
// port power ⟨u|y⟩ agrees, and dH/dt along the flow equals it (no dissipation, J skew).
TEST(SlipVslip, PortPowerIsTheEnergyRate) {
  const slip::SlipParams p;
  const auto ref = reference();
  for (auto phase :
       {slip::VslipPhase::kSingle, slip::VslipPhase::kDouble, slip::VslipPhase::kDoubleLiftoff}) {
    const Vector x = phase == slip::VslipPhase::kSingle ? single_support_state() : double_support_state();
    const auto phf = slip::make_vslip_port_hamiltonian(p, ref, phase);
    const auto c = slip::vslip_control(p, *ref, phase, x);
    EXPECT_LT((phf.output(0, x) - Vector(c.output)).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_NEAR(phf.port_power(0, x), c.port_power, 1e-9);
    Vector dx(x.size());
    phf.evaluate(0, x, dx);
    const double e = 1e-6;
    const double dh =
        (slip::vslip_energy(p, phase, x + e * dx) - slip::vslip_energy(p, phase, x - e * dx)) / (2 * e);
    EXPECT_NEAR(dh, c.port_power, 1e-5 * (1.0 + std::abs(c.port_power)));
  }
}

// Guard gradients and reset Jacobians of the closed-loop system against central differences.
TEST(SlipVslip, GuardDerivativesMatchDifferences) {
  const slip::SlipParams p;
  slip::VslipOptions o;
  o.audit = false;
  o.wrap = true;
  const hy::HybridSystem sys = slip::make_vslip(p, reference(), o);
  for (int m = 0; m < sys.num_modes(); ++m) {
    const auto& mode = sys.mode(m);
    const Vector x = m == 0 ? single_support_state() : double_support_state();
    ASSERT_EQ(x.size(), mode.dimension);
    const double h = 1e-6;
    for (const auto& guard : mode.guards) {
      Vector ga(x.size()), gd(x.size());
      guard.gradient(0, x, ga);
      for (int j = 0; j < x.size(); ++j) {
        Vector xp = x, xm = x;
        xp[j] += h;
        xm[j] -= h;
        gd[j] = (guard.function(0, xp) - guard.function(0, xm)) / (2 * h);
      }
      EXPECT_LT((ga - gd).cwiseAbs().maxCoeff(), 1e-8) << mode.name << "/" << guard.name;
      if (!guard.reset) continue;
      const int nt = static_cast<int>(guard.reset(0, x).size());
      hy::Matrix ra = hy::Matrix::Zero(nt, x.size()), rd(nt, x.size());
      guard.reset_jacobian(0, x, ra);
      for (int j = 0; j < x.size(); ++j) {
        Vector xp = x, xm = x;
        xp[j] += h;
        xm[j] -= h;
        rd.col(j) = (guard.reset(0, xp) - guard.reset(0, xm)) / (2 * h);
      }
      EXPECT_LT((ra - rd).cwiseAbs().maxCoeff(), 1e-8) << mode.name << "/" << guard.name;
    }
  }
}

// CVODE and Boost.Odeint integrate the same closed loop: touchdown states after 4 steps from a
// perturbed start agree to 1e-6 (both at rtol 1e-10).
TEST(SlipVslip, CvodeAndOdeintAgree) {
  const slip::SlipParams p;
  const auto ref = reference();
  Vector x0 = ref->touchdown_state();
  x0[3] += 0.3;
  hy::SimulatorOptions odeint = slip::vslip_simulator_options();
  odeint.backend = hy::Backend::kOdeint;
  const slip::VslipRun a = slip::simulate_vslip(p, ref, x0, 4, {}, 20);
  const slip::VslipRun b = slip::simulate_vslip(p, ref, x0, 4, {}, 20, false, odeint);
  ASSERT_TRUE(a.completed && b.completed) << a.status.message << " / " << b.status.message;
  EXPECT_LT((a.touchdown_states.back() - b.touchdown_states.back()).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_NEAR(a.time, b.time, 1e-7);
  EXPECT_NEAR(a.abs_port_work, b.abs_port_work, 1e-6 * (1.0 + a.abs_port_work));
}

// Sec. VI-C: "if the reference had been exact, we would have C ≡ 0". The cost of transport falls
// with the fit error of the reference: measured C = 3.3e-3 with 6 harmonics (the paper's 3e-3),
// 5.9e-4 with 16 and 2.8e-4 with 24, while the closed-loop multipliers barely move (0.0948–0.0949).
TEST(SlipVslip, CostOfTransportFallsWithTheFitError) {
  const slip::SlipParams p;
  const slip::PassiveGait g = slip::find_passive_gait(p, reference()->energy());
  ASSERT_TRUE(g.found);
  double last = 1.0;
  for (int n : {6, 16, 24}) {
    const auto ref = std::make_shared<const slip::ReferenceGait>(slip::make_reference_gait(p, g, n, 2000));
    const slip::VslipRun r = slip::simulate_vslip(p, ref, ref->touchdown_state(), 3, {}, 20);
    ASSERT_TRUE(r.completed);
    EXPECT_LT(r.cost_of_transport, 0.8 * last) << n;
    last = r.cost_of_transport;
  }
}
