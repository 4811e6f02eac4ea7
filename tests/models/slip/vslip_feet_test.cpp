// V-SLIP with feet (issue #4, Visser et al. Sec. IV, eqs. (11)–(14), Proposition 2): the
// Boltzmann–Hamel port-Hamiltonian form against the Lagrange equations, the momentum maps
// against the kinetic energies they keep or dissipate, the energy audit, the Proposition 2 error
// dynamics, the closed-loop periodic orbit (finite differences vs variational monodromy) and the
// two integrator back ends.

#include "stride/models/slip/vslip_feet.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "../../../bench/vslip_feet_peer_input.hpp"  // the peer's input (header-only, nlohmann::json)
#include "stride/analysis/periodic_orbit.hpp"
#include "swing_test_support.hpp"

namespace stride::models::slip {
namespace {

const VslipFeetParams& params() {
  static const VslipFeetParams p;
  return p;
}

const HipReference& paper_reference() {
  static const HipReference r = hip_reference(make_reference_gait(SlipParams{}));
  return r;
}

/// A single-support state just after lift-off from the reference (the walking start state).
Eigen::VectorXd start_state() {
  return feet_lift_off_map(params(), paper_reference().step_length,
                           reference_lift_off_state(params(), paper_reference()));
}

/// A generic single-support state (not on any gait), for the identities that hold everywhere.
Eigen::VectorXd generic_state(double q3) {
  Eigen::VectorXd x(kFeetSingleSupportDim);
  x << 0.13, 0.93, q3, 14.0, -3.0, 1.7, 0.02, 0.1, 1.1;
  return x;
}

/// The pre-lift-off double-support state after `steps` steps from `x0`.
Eigen::VectorXd lift_off_section_state(const hybrid::HybridSystem& sys, const Eigen::VectorXd& x0,
                                       int steps) {
  hybrid::Simulator sim(sys);
  const hybrid::SimulationResult r = sim.run("single_support", 0.0, x0, 20.0);
  int count = 0;
  for (const auto& e : r.trajectory.events) {
    if (e.guard_name == "lift_off" && ++count == steps) return e.state_before;
  }
  ADD_FAILURE() << "fewer than " << steps << " lift-offs: " << r.status.message;
  return Eigen::VectorXd();
}

// ½ pᵀ M_ss⁻¹ p with p = M_ss S q̇ is the kinetic energy of the two point masses (hip at q,
// foot at q − L0 (cos q3, sin q3)); Sᵀ M_ss S is symmetric positive definite.
TEST(SlipFeet, MassMatrixIsTheTwoPointMassesAndPositiveDefinite) {
  const VslipFeetParams& p = params();
  for (double q3 : {0.4, 1.1, std::numbers::pi / 2, 2.0, 2.9}) {
    const Eigen::Matrix3d m = feet_generalized_mass(p, q3);
    EXPECT_NEAR((m - m.transpose()).norm(), 0.0, 1e-14);
    EXPECT_EQ(Eigen::LLT<Eigen::Matrix3d>(m).info(), Eigen::Success);
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(m).eigenvalues().minCoeff(), 0.0);
    Eigen::Matrix<double, 2, 3> jf;  // foot Jacobian
    jf << 1.0, 0.0, p.rest_length * std::sin(q3), 0.0, 1.0, -p.rest_length * std::cos(q3);
    Eigen::Matrix<double, 2, 3> jh = Eigen::Matrix<double, 2, 3>::Zero();
    jh(0, 0) = jh(1, 1) = 1.0;
    const Eigen::Matrix3d cart = p.hip_mass * jh.transpose() * jh + p.foot_mass * jf.transpose() * jf;
    EXPECT_NEAR((m - cart).norm(), 0.0, 1e-12) << "q3 = " << q3;
    // J_com + m d² is the foot's inertia about the hip, m_f L0².
    EXPECT_NEAR(m(2, 2), p.foot_mass * p.rest_length * p.rest_length, 1e-12);
  }
  const Eigen::VectorXd x = generic_state(1.3);
  const Eigen::Vector3d qd = feet_joint_velocity(p, x);
  const Eigen::Vector3d pm = x.segment<3>(3);
  EXPECT_NEAR(0.5 * pm.dot(feet_body_mass(p).inverse() * pm),
              0.5 * qd.dot(feet_generalized_mass(p, 1.3) * qd), 1e-12);
}

// J of eq. (13) is skew-symmetric and the port-Hamiltonian flow reproduces the Lagrange equations
// d/dt(∂L/∂q̇) − ∂L/∂q = B_q u in the canonical momenta π = Sᵀ p (an independent derivation:
// ∂M/∂q3 by central differences of the generalized mass matrix).
TEST(SlipFeet, BoltzmannHamelFormMatchesLagrangeEquations) {
  const VslipFeetParams& p = params();
  for (double q3 : {0.9, 1.6, 2.2}) {
    const Eigen::VectorXd x = generic_state(q3);
    const Eigen::Matrix<double, 6, 6> j = feet_interconnection(p, x);
    EXPECT_NEAR((j + j.transpose()).norm(), 0.0, 1e-14);
    const Eigen::Vector2d u(-300.0, 12.0);
    const Eigen::Matrix<double, 6, 1> xdot = j * feet_energy_gradient(p, x) + feet_input_matrix(p, x) * u;
    const Eigen::Vector3d qd = feet_joint_velocity(p, x);
    EXPECT_NEAR((xdot.head<3>() - qd).norm(), 0.0, 1e-12);
    // π̇ = Ṡᵀ p + Sᵀ ṗ.
    const Eigen::Matrix3d s = feet_velocity_map(p, q3);
    const double h = 1e-6;
    const Eigen::Matrix3d sdot =
        (feet_velocity_map(p, q3 + h) - feet_velocity_map(p, q3 - h)) / (2 * h) * qd[2];
    const Eigen::Vector3d pm = x.segment<3>(3);
    const Eigen::Vector3d pidot = sdot.transpose() * pm + s.transpose() * xdot.tail<3>();
    // Lagrange: π̇ = ½ q̇ᵀ ∂M/∂q q̇ − ∂V/∂q + B_q u.
    const Eigen::Matrix3d dm =
        (feet_generalized_mass(p, q3 + h) - feet_generalized_mass(p, q3 - h)) / (2 * h);
    const Eigen::Vector2d r(x[0] - x[6], x[1]);
    const double l = r.norm();
    const double m = p.hip_mass + p.foot_mass;
    Eigen::Vector3d rhs;
    rhs[0] = -p.stiffness * (l - p.rest_length) * r[0] / l + u[0] * (p.rest_length - l) * r[0] / l;
    rhs[1] =
        -m * p.gravity - p.stiffness * (l - p.rest_length) * r[1] / l + u[0] * (p.rest_length - l) * r[1] / l;
    rhs[2] = 0.5 * qd.dot(dm * qd) + p.foot_mass * p.gravity * p.rest_length * std::cos(q3) + u[1];
    EXPECT_NEAR((pidot - rhs).norm(), 0.0, 1e-6) << "q3 = " << q3;
    // Power balance: dH/dt = ⟨u|y⟩ with y = [0 Bᵀ]∇H (J skew).
    const double hdot = feet_energy_gradient(p, x).dot(xdot);
    const Eigen::Vector2d y = feet_input_matrix(p, x).transpose() * feet_energy_gradient(p, x);
    EXPECT_NEAR(hdot, u.dot(y), 1e-9);
  }
}

// The double-support phase is the V-SLIP's: this file's Proposition 1 (eqs. (9), (10)) equals
// vslip_control() of vslip.hpp, which the model calls when the reference is a ReferenceGait.
TEST(SlipFeet, DoubleSupportControllerIsTheVslipOne) {
  const VslipFeetParams& p = params();
  const HipReference& ref = paper_reference();
  ASSERT_TRUE(ref.gait);
  for (double q1 : {0.24, 0.3, 0.36, 0.44}) {
    Eigen::VectorXd x(kDoubleSupportDim);
    x << q1, 0.884, 16.5, -0.6, 0.0, ref.step_length;
    for (bool band : {true, false}) {
      const Eigen::Vector2d own = own_double_support_control(p, ref, x, band);
      const Eigen::Vector2d theirs = double_support_control(p, ref, x, band);
      EXPECT_NEAR((own - theirs).cwiseAbs().maxCoeff(), 0.0, 1e-9 * std::max(1.0, own.cwiseAbs().maxCoeff()))
          << "q1 = " << q1 << (band ? " band" : " deep");
    }
  }
}

// Touchdown (compliant impact): the hip keeps its velocity and kinetic energy, the foot's kinetic
// energy ½ m_f |v_foot|² is exactly what the stored energy loses, and the audit records it.
TEST(SlipFeet, TouchdownMapKeepsHipEnergyAndDissipatesExactlyTheFootEnergy) {
  const VslipFeetParams& p = params();
  const double q3 = 2.0;
  Eigen::VectorXd x(kFeetSingleSupportDim + kAuditStates);
  x.setZero();
  x.head(kFeetSingleSupportDim) << 0.2, p.rest_length * std::sin(q3), q3, 16.0, -2.0, 0.8, 0.0, 0.4, 1.1;
  x.tail(kAuditStates) << 3.0, -1.0, 0.5, 0.25, 0.7;
  const Eigen::Vector3d qd = feet_joint_velocity(p, x);
  const Eigen::Vector2d vf = feet_foot_velocity(p, x);
  const Eigen::VectorXd y = feet_touchdown_map(p, x);
  ASSERT_EQ(y.size(), kDoubleSupportDim + kAuditStates);
  EXPECT_NEAR(y[2] / p.hip_mass, qd[0], 1e-14);
  EXPECT_NEAR(y[3] / p.hip_mass, qd[1], 1e-14);
  EXPECT_NEAR(y[5], x[0] - p.rest_length * std::cos(q3), 1e-15);  // c2 = q1 − L0 cos q3
  EXPECT_NEAR(y[4], x[6], 0.0);
  const double hip_ke = 0.5 * p.hip_mass * qd.head<2>().squaredNorm();
  EXPECT_NEAR(0.5 * (y[2] * y[2] + y[3] * y[3]) / p.hip_mass, hip_ke, 1e-12);
  const double loss = feet_single_support_energy(p, x) - double_support_energy(p, y);
  EXPECT_NEAR(loss, 0.5 * p.foot_mass * vf.squaredNorm(), 1e-10);
  EXPECT_GT(loss, 0.0);
  EXPECT_NEAR(y[kDoubleSupportDim + 2], 0.5 + loss, 1e-12);
  EXPECT_NEAR(y[kDoubleSupportDim + 0], 3.0, 0.0);
  EXPECT_NEAR(y[kDoubleSupportDim + 4], 0.7, 0.0);
}

// Lift-off (paper's map: ċ = 0 for the horizontal foot coordinate): the hip keeps its velocity and
// kinetic energy; the foot starts with zero horizontal and L̇_r / sin q3 vertical velocity, whose
// kinetic energy is exactly the stored-energy gain; coordinates shift by −D.
TEST(SlipFeet, LiftOffMapKeepsHipEnergyAndAddsTheVerticalFootEnergy) {
  const VslipFeetParams& p = params();
  const double q3 = 1.05;
  Eigen::VectorXd x(kDoubleSupportDim + kAuditStates);
  x.setZero();
  x.head(kDoubleSupportDim) << p.rest_length * std::cos(q3), p.rest_length * std::sin(q3), 16.0, 4.0, 0.0,
      0.69;
  const double step = 0.69;
  const Eigen::VectorXd y = feet_lift_off_map(p, step, x);
  ASSERT_EQ(y.size(), kFeetSingleSupportDim + kAuditStates);
  EXPECT_NEAR(y[2], q3, 1e-14);
  EXPECT_NEAR(y[0], x[0] - step, 1e-15);
  EXPECT_NEAR(y[6], x[5] - step, 1e-15);
  EXPECT_NEAR(y[7], 0.0, 0.0);
  EXPECT_NEAR(y[8], q3, 1e-14);
  const Eigen::Vector3d qd = feet_joint_velocity(p, y);
  EXPECT_NEAR(qd[0], x[2] / p.hip_mass, 1e-13);
  EXPECT_NEAR(qd[1], x[3] / p.hip_mass, 1e-13);
  const Eigen::Vector2d vf = feet_foot_velocity(p, y);
  EXPECT_NEAR(vf[0], 0.0, 1e-13);
  const double ldot = (x[2] * std::cos(q3) + x[3] * std::sin(q3)) / p.hip_mass;
  EXPECT_NEAR(vf[1], ldot / std::sin(q3), 1e-12);
  const double gain = feet_single_support_energy(p, y) - double_support_energy(p, x);
  EXPECT_NEAR(gain, 0.5 * p.foot_mass * vf.squaredNorm(), 1e-10);
  EXPECT_NEAR(y[kFeetSingleSupportDim + 3], gain, 1e-12);
  EXPECT_NEAR(y[kFeetSingleSupportDim + 4], step, 0.0);
}

// Stored energy change = port work − impact losses (+ lift-off gains), over 10 steps of the
// closed loop with the paper's reference, to 1e-6 of the energy exchanged.
TEST(SlipFeet, EnergyAuditClosesOverTenSteps) {
  const WalkResult w = walk_vslip_feet(params(), paper_reference(), start_state(), 10);
  ASSERT_TRUE(w.ok) << w.message;
  EXPECT_LT(w.audit_residual, 1e-6);
  EXPECT_GT(w.touchdown_loss, 0.0);
  EXPECT_GT(w.abs_port_work, std::abs(w.port_work));
  std::printf(
      "feet 10 steps: v = %.4f m/s, CoT = %.4f, W_abs = %.3f J, W = %.3f J, E_td = %.3f J, E_lo = %.3f J, "
      "residual %.2e\n",
      w.average_speed, w.cost_of_transport, w.abs_port_work, w.port_work, w.touchdown_loss, w.lift_off_gain,
      w.audit_residual);
}

// Proposition 2 in single support: with the input (14) the errors obey the linear dynamics
// ḧ1 + κd ḣ1 + κp h1 = 0 and ḧ3 + κw ḣ3 + κa h3 = 0 exactly (strong input-output decoupling), so
// from a perturbed start they follow the closed-form solution until touchdown.
TEST(SlipFeet, SingleSupportErrorsFollowTheLinearErrorDynamics) {
  const VslipFeetParams& p = params();
  const HipReference& ref = paper_reference();
  Eigen::VectorXd x0 = start_state();
  x0[1] -= 0.005;  // hip 5 mm low
  x0[2] -= 0.05;   // swing leg 0.05 rad behind
  x0[8] = x0[2];   // (the swing reference starts from the lift-off angle, footnote 5)
  x0[2] -= 0.02;   // and a further error against the reference
  const hybrid::HybridSystem sys = make_vslip_feet(p, ref);
  hybrid::Simulator sim(sys);
  const hybrid::SimulationResult r = sim.run("single_support", 0.0, x0, 0.25);
  ASSERT_EQ(r.trajectory.events.size(), 0u) << "touchdown before 0.25 s";
  auto rates = [&](const Eigen::VectorXd& x) {
    const Eigen::Vector3d qd = feet_joint_velocity(p, x);
    const ReferenceSample r3 =
        MinimumJerk(x[8], std::numbers::pi - p.attack_angle, ref.single_support_time)(x[7]);
    return Eigen::Vector2d(ref.height_slope(x[0]) * qd[0] - qd[1], r3.rate - qd[2]);
  };
  const Eigen::Vector3d e0 = feet_errors(p, ref, "single_support", x0);
  const Eigen::Vector2d d0 = rates(x0);
  // Closed form of ḧ + a ḣ + b h = 0: overdamped for (κd, κp) = (40, 350), underdamped for
  // (κw, κa) = (40, 1000).
  const auto solution = testing::second_order_solution;
  for (double t = 0.0; t < 0.25; t += 0.0025) {
    const double k1 = p.stiffness + feet_single_support_control(p, ref, r.trajectory.sample(t))[0];
    ASSERT_GT(k1, p.stiffness_min) << "stiffness clipped at t = " << t;
    ASSERT_LT(k1, p.stiffness_max) << "stiffness clipped at t = " << t;
  }
  for (double t : {0.05, 0.1, 0.2, 0.25}) {
    const Eigen::VectorXd x = r.trajectory.sample(t);
    const Eigen::Vector3d e = feet_errors(p, ref, "single_support", x);
    EXPECT_NEAR(e[0], solution(e0[0], d0[0], p.kappa_d, p.kappa_p, t), 1e-6) << "h1 at t = " << t;
    EXPECT_NEAR(e[2], solution(e0[2], d0[1], p.kappa_w, p.kappa_a, t), 1e-6) << "h3 at t = " << t;
  }
}

// From a perturbed start (hip 1 cm high, 10% slower) the closed loop settles: the step-to-step
// change of the lift-off state shrinks by more than 1000, and after ~15 steps the lift-off state
// and the error functions there are those of the unperturbed run (the same periodic gait, Fig. 7;
// the errors do not vanish on the gait: h2 ≠ 0 since the swing leg perturbs the SLIP dynamics).
TEST(SlipFeet, ErrorsConvergeFromAPerturbedStart) {
  const VslipFeetParams& p = params();
  const HipReference& ref = paper_reference();
  Eigen::VectorXd x0 = start_state();
  x0[1] += 0.01;
  x0.segment<3>(3) *= 0.9;
  testing::expect_settles_on_the_nominal_gait(
      make_vslip_feet(p, ref), x0, start_state(),
      [&](const char* mode, const Eigen::VectorXd& x) { return feet_errors(p, ref, mode, x); }, "feet");
}

// The closed-loop gait as a fixed point of the lift-off-to-lift-off Poincaré map; its monodromy
// by central differences and by variational equations with saltation matrices (AD guard gradients
// and reset Jacobians, differenced flow Jacobians) agree; all multipliers inside the unit circle.
TEST(SlipFeet, PeriodicOrbitMultipliersAgreeBetweenMethods) {
  const VslipFeetParams& p = params();
  const auto sys = std::make_shared<const hybrid::HybridSystem>(make_vslip_feet(p, paper_reference()));
  const Eigen::VectorXd guess = lift_off_section_state(*sys, start_state(), 6);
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
  ASSERT_EQ(orbit.monodromy.rows(), orbit.monodromy_other.rows());
  const double scale = orbit.monodromy.cwiseAbs().maxCoeff();
  EXPECT_LT((orbit.monodromy - orbit.monodromy_other).cwiseAbs().maxCoeff(), 1e-4 * std::max(1.0, scale));
  const Eigen::VectorXcd other = Eigen::EigenSolver<Eigen::MatrixXd>(orbit.monodromy_other).eigenvalues();
  EXPECT_NEAR(orbit.floquet.spectral_radius, other.cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT(orbit.floquet.spectral_radius, 1.0);
  std::printf("feet orbit: period %.6f s, max|lambda| = %.6f; multipliers:", orbit.period,
              orbit.floquet.spectral_radius);
  for (const auto& m : orbit.floquet.multipliers) std::printf(" (%.4f%+.4fi)", m.real(), m.imag());
  std::printf("\n");
}

// CVODE (BDF) and Boost.Odeint (Dormand–Prince) agree on one full step of the closed loop.
TEST(SlipFeet, CvodeAndOdeintAgreeOnOneStep) {
  hybrid::SimulatorOptions cv;
  cv.rtol = 1e-10;
  cv.atol = 1e-12;
  hybrid::SimulatorOptions od = cv;
  od.backend = hybrid::Backend::kOdeint;
  const WalkResult a = walk_vslip_feet(params(), paper_reference(), start_state(), 1, cv);
  const WalkResult b = walk_vslip_feet(params(), paper_reference(), start_state(), 1, od);
  ASSERT_TRUE(a.ok && b.ok) << a.message << " / " << b.message;
  EXPECT_NEAR(a.time, b.time, 1e-7);
  EXPECT_LT((a.final_state - b.final_state).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_NEAR(a.abs_port_work, b.abs_port_work, 1e-6);
}

/// The entries of the JSON array `a` (empty when it is not an array of numbers).
std::vector<double> json_doubles(const nlohmann::json& a) {
  std::vector<double> v;
  if (!a.is_array()) return v;
  for (const auto& x : a) {
    if (!x.is_number()) return {};
    v.push_back(x.get<double>());
  }
  return v;
}

/// The peer's output parsed (a discarded value when it is not JSON, e.g. "failed").
nlohmann::json parse_peer(const std::string& text) { return nlohmann::json::parse(text, nullptr, false); }

/// A number of the peer's output (NaN when missing).
double json_number(const nlohmann::json& out, const char* key) {
  return out.is_object() && out.contains(key) && out[key].is_number() ? out[key].get<double>() : std::nan("");
}

/// The FourierSeries described by one series object of the peer input.
FourierSeries series_from_json(const nlohmann::json& j) {
  FourierSeries f;
  f.period = j.at("period").get<double>();
  f.mean = j.at("mean").get<double>();
  const std::vector<double> c = json_doubles(j.at("cos")), s = json_doubles(j.at("sin"));
  f.cos_coeffs = Eigen::Map<const Eigen::VectorXd>(c.data(), static_cast<Eigen::Index>(c.size()));
  f.sin_coeffs = Eigen::Map<const Eigen::VectorXd>(s.data(), static_cast<Eigen::Index>(s.size()));
  return f;
}

// The peer's input (bench/vslip_feet_peer_input.hpp, as the text file the peer reads) carries
// what the peer needs exactly: the Fourier series parsed back reproduce the reference's height
// and speed (value and both derivatives) at several q1 to 1e-15, the parameters, D, T_swing and
// both start states round-trip bit for bit, and wrong state sizes are refused.
TEST(SlipFeet, PeerInputRoundTripsTheReferenceGaitAndTheStates) {
  const VslipFeetParams& p = params();
  const ReferenceGait gait = make_reference_gait(SlipParams{});
  const auto sys = std::make_shared<const hybrid::HybridSystem>(make_vslip_feet(p, paper_reference()));
  const Eigen::VectorXd section = lift_off_section_state(*sys, start_state(), 3);
  const std::string text = bench::vslip_feet_peer_input(p, gait, start_state(), section).dump(1);
  const nlohmann::json in = nlohmann::json::parse(text);
  const nlohmann::json& ref = in.at("reference");
  EXPECT_EQ(ref.at("step_length").get<double>(), gait.step_length());
  EXPECT_EQ(ref.at("single_support_time").get<double>(), gait.single_support_time());
  const FourierSeries height = series_from_json(ref.at("height"));
  const FourierSeries speed = series_from_json(ref.at("speed"));
  ASSERT_EQ(height.harmonics(), gait.height_series().harmonics());
  ASSERT_EQ(speed.harmonics(), gait.speed_series().harmonics());
  EXPECT_GT(height.harmonics(), 0);
  // Shortest round-trip doubles: the coefficients come back bit for bit.
  EXPECT_TRUE(height.cos_coeffs == gait.height_series().cos_coeffs);
  EXPECT_TRUE(height.sin_coeffs == gait.height_series().sin_coeffs);
  EXPECT_TRUE(speed.cos_coeffs == gait.speed_series().cos_coeffs);
  EXPECT_TRUE(speed.sin_coeffs == gait.speed_series().sin_coeffs);
  EXPECT_EQ(height.period, gait.height_series().period);
  EXPECT_EQ(height.mean, gait.height_series().mean);
  for (const double q1 : {-0.37, -0.1, 0.0, 0.123456789, 0.29, 0.5}) {
    const FourierSample h = height.evaluate(q1), h_ref = gait.height_series().evaluate(q1);
    EXPECT_NEAR(height.value(q1), gait.height_series().value(q1), 1e-15) << "q1 = " << q1;
    EXPECT_NEAR(h.value, h_ref.value, 1e-15) << "q1 = " << q1;
    EXPECT_NEAR(h.derivative, h_ref.derivative, 1e-15) << "q1 = " << q1;
    EXPECT_NEAR(h.second_derivative, h_ref.second_derivative, 1e-15) << "q1 = " << q1;
    EXPECT_NEAR(speed.value(q1), gait.speed_series().value(q1), 1e-15) << "q1 = " << q1;
  }
  const nlohmann::json& jp = in.at("params");
  EXPECT_EQ(jp.size(), 14U);
  EXPECT_EQ(jp.at("hip_mass").get<double>(), p.hip_mass);
  EXPECT_EQ(jp.at("attack_angle").get<double>(), p.attack_angle);
  EXPECT_EQ(jp.at("gravity").get<double>(), p.gravity);
  EXPECT_EQ(jp.at("foot_mass").get<double>(), p.foot_mass);
  EXPECT_EQ(jp.at("kappa_w").get<double>(), p.kappa_w);
  const std::vector<double> x = json_doubles(in.at("state")), xs = json_doubles(in.at("section_state"));
  ASSERT_EQ(x.size(), static_cast<size_t>(kFeetSingleSupportDim));
  ASSERT_EQ(xs.size(), static_cast<size_t>(kDoubleSupportDim));
  for (int i = 0; i < kFeetSingleSupportDim; ++i) EXPECT_EQ(x[i], start_state()[i]) << "entry " << i;
  for (int i = 0; i < kDoubleSupportDim; ++i) EXPECT_EQ(xs[i], section[i]) << "entry " << i;
  EXPECT_THROW((void)bench::vslip_feet_peer_input(p, gait, section, section), std::invalid_argument);
  EXPECT_THROW((void)bench::vslip_feet_peer_input(p, gait, start_state(), start_state()),
               std::invalid_argument);
}

/// Runs bench/peers/vslip_feet_peer.py on `input` in `mode`; empty when python3 or scipy is missing.
std::string run_peer(const std::string& input, const std::string& mode) {
  namespace fs = std::filesystem;
  const fs::path root = fs::path(__FILE__).parent_path().parent_path().parent_path().parent_path();
  const fs::path script = root / "bench" / "peers" / "vslip_feet_peer.py";
  if (!fs::exists(script) || std::system("/usr/bin/python3 -c 'import scipy' > /dev/null 2>&1") != 0)
    return {};
  const fs::path dir = fs::temp_directory_path();
  const std::string tag = std::to_string(reinterpret_cast<std::uintptr_t>(&input));
  const fs::path in = dir / ("stride_feet_peer_in_" + tag + ".json");
  const fs::path out = dir / ("stride_feet_peer_out_" + tag + ".json");
  std::ofstream(in) << input;
  const std::string cmd = "/usr/bin/python3 " + script.string() + " " + in.string() + " --mode " + mode +
                          " --repeat 1 --rtol 1e-10 --atol 1e-12 --method DOP853 > " + out.string();
  const int rc = std::system(cmd.c_str());
  std::ifstream o(out);
  std::stringstream text;
  text << o.rdbuf();
  fs::remove(in);
  fs::remove(out);
  return rc == 0 ? text.str() : std::string("failed");
}

// The Python peer (scipy solve_ivp with events, same equations) agrees with Stride on one step
// (lift-off to lift-off, post-reset state) and on one Poincaré map on the lift-off section.
TEST(SlipFeet, PythonPeerAgreesOnAStepAndAPoincareMap) {
  const VslipFeetParams& p = params();
  const ReferenceGait gait = make_reference_gait(SlipParams{});
  const auto sys = std::make_shared<const hybrid::HybridSystem>(make_vslip_feet(p, paper_reference()));
  const Eigen::VectorXd section = lift_off_section_state(*sys, start_state(), 3);
  const std::string input = bench::vslip_feet_peer_input(p, gait, start_state(), section).dump(1);
  const std::string step_text = run_peer(input, "step");
  if (step_text.empty()) GTEST_SKIP() << "no /usr/bin/python3 with scipy";
  const nlohmann::json step_out = parse_peer(step_text);
  hybrid::SimulatorOptions tight;
  tight.rtol = 1e-10;
  tight.atol = 1e-12;
  const WalkResult w = walk_vslip_feet(p, paper_reference(), start_state(), 1, tight);
  ASSERT_TRUE(w.ok) << w.message;
  ASSERT_TRUE(step_out.is_object()) << step_text;
  const std::vector<double> peer_step = json_doubles(step_out.value("state", nlohmann::json()));
  ASSERT_EQ(peer_step.size(), static_cast<size_t>(kFeetSingleSupportDim)) << step_text;
  for (int i = 0; i < kFeetSingleSupportDim; ++i)
    EXPECT_NEAR(peer_step[i], w.final_state[i], 1e-6) << "entry " << i;
  const std::string map_text = run_peer(input, "poincare");
  const nlohmann::json map_out = parse_peer(map_text);
  ASSERT_TRUE(map_out.is_object()) << map_text;
  analysis::PoincareOptions po;
  po.simulator = tight;
  analysis::PoincareMap map(sys, analysis::Section::event("double_support_band", "lift_off"), po);
  const analysis::PoincareReturn ret = map.evaluate(section);
  ASSERT_TRUE(ret.ok()) << ret.message;
  const std::vector<double> peer_map = json_doubles(map_out.value("state", nlohmann::json()));
  ASSERT_EQ(peer_map.size(), static_cast<size_t>(kDoubleSupportDim)) << map_text;
  for (int i = 0; i < kDoubleSupportDim; ++i) EXPECT_NEAR(peer_map[i], ret.state[i], 1e-6) << "entry " << i;
  EXPECT_NEAR(json_number(map_out, "time"), ret.return_time, 1e-6);
  double d_step = 0.0, d_map = 0.0;
  for (int i = 0; i < kFeetSingleSupportDim; ++i)
    d_step = std::max(d_step, std::abs(peer_step[i] - w.final_state[i]));
  for (int i = 0; i < kDoubleSupportDim; ++i) d_map = std::max(d_map, std::abs(peer_map[i] - ret.state[i]));
  std::printf("peer vs Stride: step max|dx| = %.2e, map max|dx| = %.2e, peer wall %.4f s per map\n", d_step,
              d_map, json_number(map_out, "wall_time_per_call"));
  EXPECT_NEAR(json_number(step_out, "time"), w.time, 1e-6);
}

// The AD guard gradients and reset Jacobians (used by the saltation matrices) against central
// differences of the guard and reset functions, at the states of a walked step (audited system:
// the maps' energy bookkeeping is differentiated too).
TEST(SlipFeet, GuardGradientsAndResetJacobiansMatchFiniteDifferences) {
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(kFeetSingleSupportDim + kAuditStates);
  x0.head(kFeetSingleSupportDim) = start_state();
  testing::expect_event_derivatives_match_differences(
      make_vslip_feet(params(), paper_reference(), {.audit = true}), x0);
}

// Limit check: with a light foot (m_f = 0.1 kg instead of 2.5 kg) the model approaches the V-SLIP
// of Sec. III, which tracks the passive reference gait: the average speed tends to the
// reference's D/T (1.18 m/s) and the cost of transport to the V-SLIP's near-zero value (the
// paper's 3·10⁻³). Measured: about 1.16 m/s and CoT 0.02.
TEST(SlipFeet, LightFootLimitApproachesTheVslip) {
  VslipFeetParams light = params();
  light.foot_mass = 0.1;
  const HipReference& ref = paper_reference();
  const Eigen::VectorXd x0 = feet_lift_off_map(light, ref.step_length, reference_lift_off_state(light, ref));
  const WalkResult settle = walk_vslip_feet(light, ref, x0, 10);
  ASSERT_TRUE(settle.ok) << settle.message;
  const WalkResult w = walk_vslip_feet(light, ref, settle.final_state, 10);
  ASSERT_TRUE(w.ok) << w.message;
  const double v_ref = ref.gait->average_speed();
  EXPECT_NEAR(w.average_speed, v_ref, 0.03 * v_ref);
  EXPECT_LT(w.cost_of_transport, 0.05);
}

TEST(SlipFeet, MisuseThrows) {
  EXPECT_THROW(feet_single_support_energy(params(), Eigen::VectorXd::Zero(5)), std::invalid_argument);
  EXPECT_THROW(feet_touchdown_map(params(), Eigen::VectorXd::Zero(6)), std::invalid_argument);
  EXPECT_THROW(feet_errors(params(), paper_reference(), "flight", generic_state(1.0)), std::invalid_argument);
  VslipFeetParams bad;
  bad.foot_mass = 0.0;
  EXPECT_THROW(make_vslip_feet(bad, paper_reference()), std::invalid_argument);
  EXPECT_THROW(walk_vslip_feet(params(), paper_reference(), Eigen::VectorXd::Zero(4), 1),
               std::invalid_argument);
}

}  // namespace
}  // namespace stride::models::slip
