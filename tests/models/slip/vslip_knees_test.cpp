// V-SLIP with feet and knees (issue #4, Visser et al. Sec. V, eqs. (15)–(19), Proposition 3): the
// mass matrix of eq. (17), the power balance of eq. (18), the momentum maps against the kinetic
// energies they keep or dissipate, the energy audit, the Proposition 3 error dynamics, the
// closed-loop periodic orbit (finite differences vs variational monodromy) and the two back ends.

#include "stride/models/slip/vslip_knees.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>

#include "stride/analysis/periodic_orbit.hpp"
#include "swing_test_support.hpp"

namespace stride::models::slip {
namespace {

const VslipKneesParams& params() {
  static const VslipKneesParams p;
  return p;
}

const HipReference& paper_reference() {
  static const HipReference r = hip_reference(make_reference_gait(SlipParams{}));
  return r;
}

Eigen::VectorXd start_state() {
  return knees_lift_off_map(params(), paper_reference().step_length,
                            reference_lift_off_state(params().base, paper_reference()));
}

Eigen::VectorXd generic_state(double q3, double q4) {
  Eigen::VectorXd x(kKneesSingleSupportDim);
  x << 0.13, 0.93, q3, q4, 14.0, -3.0, 1.7, -0.4, 0.02, 0.1, 1.1, 1.0;
  return x;
}

/// Z = ∂(q1, q2, s1, s2)/∂(q1, q2, q3, q4) of eqs. (15)–(16), written out.
Eigen::Matrix4d tangent_map(double q3, double q4) {
  Eigen::Matrix4d z = Eigen::Matrix4d::Zero();
  z(0, 0) = z(1, 1) = 1.0;
  z.row(2) << 1.0, 0.0, q4 * std::sin(q3), -std::cos(q3);
  z.row(3) << 0.0, 1.0, -q4 * std::cos(q3), -std::sin(q3);
  return z;
}

// M(q) = Zᵀ M0 Z (eq. (17)), symmetric positive definite for q4 > 0.
TEST(SlipKnees, MassMatrixIsZtM0ZAndPositiveDefinite) {
  const VslipKneesParams& p = params();
  const Eigen::Vector4d m0(p.base.hip_mass, p.base.hip_mass, p.base.foot_mass, p.base.foot_mass);
  for (double q3 : {0.5, 1.2, std::numbers::pi / 2, 2.1}) {
    for (double q4 : {0.9, 0.925, 1.0}) {
      const Eigen::Matrix4d m = knees_mass_matrix(p, q3, q4);
      const Eigen::Matrix4d z = tangent_map(q3, q4);
      EXPECT_NEAR((m - z.transpose() * m0.asDiagonal() * z).norm(), 0.0, 1e-12);
      EXPECT_NEAR((m - m.transpose()).norm(), 0.0, 1e-14);
      EXPECT_EQ(Eigen::LLT<Eigen::Matrix4d>(m).info(), Eigen::Success);
      EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(m).eigenvalues().minCoeff(), 0.0);
    }
  }
}

// dH/dt along the closed-loop flow (18) equals the port power ⟨u|y⟩ = uᵀ Bᵀ q̇ (canonical J is
// skew): checked by a central difference of H along the flow.
TEST(SlipKnees, EnergyRateEqualsPortPower) {
  const VslipKneesParams& p = params();
  const HipReference& ref = paper_reference();
  Eigen::VectorXd x = generic_state(1.4, 0.95);
  x[8] = -0.1;
  Eigen::VectorXd dx(kKneesSingleSupportDim + kAuditStates);
  Eigen::VectorXd xa = Eigen::VectorXd::Zero(kKneesSingleSupportDim + kAuditStates);
  xa.head(kKneesSingleSupportDim) = x;
  knees_single_support_rhs(p, ref, xa, dx);
  const double h = 1e-6;
  const Eigen::VectorXd f = dx.head(kKneesSingleSupportDim);
  const double hdot =
      (knees_single_support_energy(p, x + h * f) - knees_single_support_energy(p, x - h * f)) / (2 * h);
  EXPECT_NEAR(hdot, dx[kKneesSingleSupportDim + 1], 1e-6 * std::max(1.0, std::abs(hdot)));
  EXPECT_NEAR(std::abs(dx[kKneesSingleSupportDim + 1]), dx[kKneesSingleSupportDim], 0.0);
}

// Touchdown: hip velocity and kinetic energy kept; H⁻ − H⁺ = ½ m_f |ṡ|² − ½ k0 (L0 − q4)².
TEST(SlipKnees, TouchdownMapKeepsHipEnergyAndDissipatesTheFootEnergy) {
  const VslipKneesParams& p = params();
  for (double q4 : {1.0, 0.995}) {
    const double q3 = 2.02;
    Eigen::VectorXd x(kKneesSingleSupportDim + kAuditStates);
    x.setZero();
    x.head(kKneesSingleSupportDim) << 0.22, q4 * std::sin(q3), q3, q4, 15.0, -2.0, 0.6, 0.3, 0.0, 0.4, 1.1,
        1.0;
    const Eigen::Vector4d qd = knees_joint_velocity(p, x);
    const Eigen::Vector2d sd = knees_foot_velocity(p, x);
    const Eigen::VectorXd y = knees_touchdown_map(p, x);
    EXPECT_NEAR(y[2] / p.base.hip_mass, qd[0], 1e-13);
    EXPECT_NEAR(y[3] / p.base.hip_mass, qd[1], 1e-13);
    EXPECT_NEAR(y[5], x[0] - q4 * std::cos(q3), 1e-15);
    const double loss = knees_single_support_energy(p, x) - double_support_energy(p.base, y);
    const double spring = 0.5 * p.base.stiffness * (p.base.rest_length - q4) * (p.base.rest_length - q4);
    EXPECT_NEAR(loss, 0.5 * p.base.foot_mass * sd.squaredNorm() - spring, 1e-10);
    EXPECT_NEAR(y[kDoubleSupportDim + 2], loss, 1e-12);
  }
}

// Lift-off: the foot is at rest (ṡ = 0), the hip keeps its velocity, q̇4 = L̇_r, and H is
// conserved exactly (no mass appears with velocity).
TEST(SlipKnees, LiftOffMapPutsTheFootAtRestAndConservesEnergy) {
  const VslipKneesParams& p = params();
  const double q3 = 1.05;
  Eigen::VectorXd x(kDoubleSupportDim + kAuditStates);
  x.setZero();
  x.head(kDoubleSupportDim) << std::cos(q3), std::sin(q3), 16.0, 4.0, 0.0, 0.69;
  const Eigen::VectorXd y = knees_lift_off_map(p, 0.69, x);
  const Eigen::Vector4d qd = knees_joint_velocity(p, y);
  EXPECT_NEAR(qd[0], x[2] / p.base.hip_mass, 1e-13);
  EXPECT_NEAR(qd[1], x[3] / p.base.hip_mass, 1e-13);
  EXPECT_NEAR(knees_foot_velocity(p, y).norm(), 0.0, 1e-13);
  EXPECT_NEAR(qd[3], (x[2] * std::cos(q3) + x[3] * std::sin(q3)) / p.base.hip_mass, 1e-13);
  EXPECT_NEAR(knees_single_support_energy(p, y), double_support_energy(p.base, x), 1e-10);
  EXPECT_NEAR(y[kKneesSingleSupportDim + 3], 0.0, 1e-10);
  EXPECT_NEAR(y[3], 1.0, 1e-14);
  EXPECT_NEAR(y[11], 1.0, 1e-14);
}

TEST(SlipKnees, EnergyAuditClosesOverTenSteps) {
  const WalkResult w = walk_vslip_knees(params(), paper_reference(), start_state(), 10);
  ASSERT_TRUE(w.ok) << w.message;
  EXPECT_LT(w.audit_residual, 1e-6);
  EXPECT_GT(w.touchdown_loss, 0.0);
  std::printf(
      "knees 10 steps: v = %.4f m/s, CoT = %.4f, W_abs = %.3f J, W = %.3f J, E_td = %.3f J, E_lo = %.3e J, "
      "residual %.2e\n",
      w.average_speed, w.cost_of_transport, w.abs_port_work, w.port_work, w.touchdown_loss, w.lift_off_gain,
      w.audit_residual);
}

// Proposition 3 in single support: h1, h3, h4 obey their linear error dynamics exactly while
// σ < T_swing and the stiffness is not clipped.
TEST(SlipKnees, SingleSupportErrorsFollowTheLinearErrorDynamics) {
  const VslipKneesParams& p = params();
  const HipReference& ref = paper_reference();
  Eigen::VectorXd x0 = start_state();
  x0[1] -= 0.005;
  x0[2] -= 0.02;
  x0[3] -= 0.01;
  const hybrid::HybridSystem sys = make_vslip_knees(p, ref);
  hybrid::Simulator sim(sys);
  const double tend = 0.3;
  ASSERT_LT(tend, ref.single_support_time);
  const hybrid::SimulationResult r = sim.run("single_support", 0.0, x0, tend);
  ASSERT_EQ(r.trajectory.events.size(), 0u);
  for (double t = 0.0; t < tend; t += 0.0025) {
    const double k1 = p.base.stiffness + knees_single_support_control(p, ref, r.trajectory.sample(t))[0];
    ASSERT_GT(k1, p.base.stiffness_min) << "clipped at t = " << t;
    ASSERT_LT(k1, p.base.stiffness_max) << "clipped at t = " << t;
  }
  const double tsw = ref.single_support_time;
  auto rates = [&](const Eigen::VectorXd& x) {
    const Eigen::Vector4d qd = knees_joint_velocity(p, x);
    const double r3 = MinimumJerk(x[10], std::numbers::pi - p.base.attack_angle, tsw)(x[9]).rate;
    const double r4 = QuadraticRetraction(x[11], p.base.rest_length, p.retraction, tsw)(x[9]).rate;
    return Eigen::Vector3d(ref.height_slope(x[0]) * qd[0] - qd[1], r3 - qd[2], r4 - qd[3]);
  };
  const auto solution = testing::second_order_solution;
  const Eigen::Vector4d e0 = knees_errors(p, ref, "single_support", x0);
  const Eigen::Vector3d d0 = rates(x0);
  for (double t : {0.05, 0.15, 0.3}) {
    const Eigen::Vector4d e = knees_errors(p, ref, "single_support", r.trajectory.sample(t));
    EXPECT_NEAR(e[0], solution(e0[0], d0[0], p.base.kappa_d, p.base.kappa_p, t), 1e-6) << "h1, t = " << t;
    EXPECT_NEAR(e[2], solution(e0[2], d0[1], p.base.kappa_w, p.base.kappa_a, t), 1e-6) << "h3, t = " << t;
    EXPECT_NEAR(e[3], solution(e0[3], d0[2], p.kappa_n, p.kappa_l, t), 1e-6) << "h4, t = " << t;
  }
}

TEST(SlipKnees, ErrorsConvergeFromAPerturbedStart) {
  const VslipKneesParams& p = params();
  const HipReference& ref = paper_reference();
  Eigen::VectorXd x0 = start_state();
  x0[1] += 0.01;
  x0.segment<4>(4) *= 0.9;
  testing::expect_settles_on_the_nominal_gait(
      make_vslip_knees(p, ref), x0, start_state(),
      [&](const char* mode, const Eigen::VectorXd& x) { return knees_errors(p, ref, mode, x); }, "knees");
}

// The closed-loop gait as a fixed point of the lift-off-to-lift-off map; monodromy by central
// differences and by variational equations with saltation (the swing_end event carries the jump
// of q̈4*, so the saltation matrix sees it); all multipliers inside the unit circle.
TEST(SlipKnees, PeriodicOrbitMultipliersAgreeBetweenMethods) {
  const auto sys =
      std::make_shared<const hybrid::HybridSystem>(make_vslip_knees(params(), paper_reference()));
  hybrid::Simulator sim(*sys);
  const hybrid::SimulationResult r = sim.run("single_support", 0.0, start_state(), 20.0);
  Eigen::VectorXd guess;
  int count = 0;
  for (const auto& e : r.trajectory.events)
    if (e.guard_name == "lift_off" && ++count == 6) guess = e.state_before;
  ASSERT_EQ(guess.size(), kDoubleSupportDim);
  analysis::PoincareOptions po;
  po.max_time = 5.0;
  po.simulator.rtol = 1e-10;  // finite differences need the integration noise well below h²
  po.simulator.atol = 1e-12;
  po.failure_guards = {"fall", "flight", "front_lift_off"};
  analysis::PoincareMap map(sys, analysis::Section::event("double_support_band", "lift_off"), po);
  analysis::OrbitOptions oo;
  oo.both_methods = true;
  oo.tolerance = 1e-9;
  const analysis::PeriodicOrbit orbit = analysis::find_periodic_orbit(map, guess, oo);
  ASSERT_TRUE(orbit.converged) << orbit.reason;
  const double scale = orbit.monodromy.cwiseAbs().maxCoeff();
  EXPECT_LT((orbit.monodromy - orbit.monodromy_other).cwiseAbs().maxCoeff(), 1e-4 * std::max(1.0, scale));
  const Eigen::VectorXcd other = Eigen::EigenSolver<Eigen::MatrixXd>(orbit.monodromy_other).eigenvalues();
  EXPECT_NEAR(orbit.floquet.spectral_radius, other.cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT(orbit.floquet.spectral_radius, 1.0);
  std::printf("knees orbit: period %.6f s, max|lambda| = %.6f; multipliers:", orbit.period,
              orbit.floquet.spectral_radius);
  for (const auto& m : orbit.floquet.multipliers) std::printf(" (%.4f%+.4fi)", m.real(), m.imag());
  std::printf("\n");
}

TEST(SlipKnees, CvodeAndOdeintAgreeOnOneStep) {
  hybrid::SimulatorOptions cv;
  cv.rtol = 1e-10;
  cv.atol = 1e-12;
  hybrid::SimulatorOptions od = cv;
  od.backend = hybrid::Backend::kOdeint;
  const WalkResult a = walk_vslip_knees(params(), paper_reference(), start_state(), 1, cv);
  const WalkResult b = walk_vslip_knees(params(), paper_reference(), start_state(), 1, od);
  ASSERT_TRUE(a.ok && b.ok) << a.message << " / " << b.message;
  EXPECT_NEAR(a.time, b.time, 1e-7);
  EXPECT_LT((a.final_state - b.final_state).cwiseAbs().maxCoeff(), 1e-6);
}

// The AD guard gradients and reset Jacobians (used by the saltation matrices) against central
// differences of the guard and reset functions, at the states of a walked step (audited system:
// the maps' energy bookkeeping is differentiated too).
TEST(SlipKnees, GuardGradientsAndResetJacobiansMatchFiniteDifferences) {
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(kKneesSingleSupportDim + kAuditStates);
  x0.head(kKneesSingleSupportDim) = start_state();
  testing::expect_event_derivatives_match_differences(
      make_vslip_knees(params(), paper_reference(), {.audit = true}), x0);
}

// Limit check: with a light foot (m_f = 0.1 kg instead of 2.5 kg) the model approaches the V-SLIP
// of Sec. III, which tracks the passive reference gait: the average speed tends to the
// reference's D/T (1.18 m/s) and the cost of transport to the V-SLIP's near-zero value (the
// paper's 3·10⁻³). Measured: about 1.16 m/s and CoT 0.02.
TEST(SlipKnees, LightFootLimitApproachesTheVslip) {
  VslipKneesParams light = params();
  light.base.foot_mass = 0.1;
  const HipReference& ref = paper_reference();
  const Eigen::VectorXd x0 =
      knees_lift_off_map(light, ref.step_length, reference_lift_off_state(light.base, ref));
  const WalkResult settle = walk_vslip_knees(light, ref, x0, 10);
  ASSERT_TRUE(settle.ok) << settle.message;
  const WalkResult w = walk_vslip_knees(light, ref, settle.final_state, 10);
  ASSERT_TRUE(w.ok) << w.message;
  const double v_ref = ref.gait->average_speed();
  EXPECT_NEAR(w.average_speed, v_ref, 0.03 * v_ref);
  EXPECT_LT(w.cost_of_transport, 0.05);
}

TEST(SlipKnees, MisuseThrows) {
  EXPECT_THROW(knees_single_support_energy(params(), Eigen::VectorXd::Zero(9)), std::invalid_argument);
  EXPECT_THROW(knees_errors(params(), paper_reference(), "single_support", Eigen::VectorXd::Zero(6)),
               std::invalid_argument);
  VslipKneesParams bad;
  bad.retraction = 1.5;
  EXPECT_THROW(make_vslip_knees(bad, paper_reference()), std::invalid_argument);
}

}  // namespace
}  // namespace stride::models::slip
