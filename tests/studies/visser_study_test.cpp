// The Visser study (studies/visser_study.hpp) with small grids: the numbers the report's claims
// rest on, checked against their sources — the paper's speed (Visser et al. Sec. VI), the
// port-Hamiltonian energy balance (an identity, to the integration error), Propositions 1-2
// (|λ| < 1), and the scenario's [solver] settings reaching every simulation.
#include "stride/studies/visser_study.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "stride/models/registry.hpp"
#include "stride/models/slip/slip_registry.hpp"

namespace {

using namespace stride;
namespace slip = models::slip;

studies::VisserOptions small_options() {
  studies::VisserOptions o;
  o.solver.rtol = 1e-10;  // as scenarios/visser_vslip.toml
  o.solver.atol = 1e-11;
  o.family_points = 2;
  o.boundary_iterations = 3;
  o.cot_steps = 4;
  o.figure_steps = 2;
  o.figure_samples = 20;
  o.passive_steps = 4;
  o.terrain_steps = 4;
  o.basin_resolution = 2;
  o.basin_steps_passive = 3;
  o.basin_steps = 5;
  o.swing_basin_resolution = 2;
  o.swing_basin_steps = 3;
  o.swing_time_sweep = {};
  o.swing_velocity_sweep = {};
  o.threads = 2;
  o.gait_tolerances.rtol = 1e-11;
  return o;
}

studies::VslipStudyInput vslip_input() {
  const models::ParameterSet params = models::find_model("slip.vslip").defaults;
  studies::VslipStudyInput in;
  in.scenario = "test";
  in.params = slip::slip_params_from(params);
  in.gait = slip::slip_gait_from(in.params, params);
  in.harmonics = 16;
  in.target_speed = params.at("target_speed");
  in.start = in.gait.midstance_state.size() == 4
                 ? hybrid::Vector{{0.0, in.gait.midstance_state[1], in.gait.midstance_state[2], 0.0, 0.0}}
                 : hybrid::Vector(in.gait.midstance_state.head(5));
  return in;
}

TEST(VisserStudy, VslipWalksAtTheReferenceSpeedAndIsStable) {
  const studies::VisserOptions o = small_options();
  const studies::VslipStudyResult r = studies::run_vslip_study(vslip_input(), o);
  ASSERT_TRUE(r.nominal.completed) << r.nominal.status.message;
  EXPECT_NEAR(r.nominal.speed, 1.18, 0.02 * 1.18);  // Visser Sec. VI, the claim's tolerance
  EXPECT_LT(r.nominal.audit_error, 1e-6);           // H(t) − H(0) = ∫⟨u|y⟩dt
  ASSERT_TRUE(r.orbit.orbit.converged) << r.orbit.orbit.reason;
  EXPECT_LT(r.orbit.radius_variational, 1.0);  // Proposition 1
  EXPECT_NEAR(r.orbit.radius_fd, r.orbit.radius_variational, 1e-3);
  // The passive gait at 1.18 m/s is unstable on its energy level (measured |λ| = 1.100).
  ASSERT_TRUE(r.gait_stability.ok);
  EXPECT_GT(r.gait_stability.nontrivial_radius_variational, 1.0);
  EXPECT_NEAR(r.gait_stability.energy_multiplier_variational, 1.0, 1e-6);
  EXPECT_TRUE(r.passive.ok);
  EXPECT_LT(r.passive.relative_error, 1e-8);
  ASSERT_EQ(r.terrain.size(), 6u);
  EXPECT_TRUE(r.terrain[0].survived);  // +1 cm
  ASSERT_EQ(r.claims.size(), 4u);
  for (const auto& u : r.solver_uses) {
    if (u.overridden) {
      EXPECT_EQ(u.purpose, "passive gaits");
      EXPECT_EQ(u.rtol, 1e-11);
    } else {
      EXPECT_EQ(u.rtol, 1e-10) << u.purpose;
    }
  }
}

TEST(VisserStudy, ScenarioToleranceReachesEverySwingSimulation) {
  studies::VisserOptions o = small_options();
  o.solver.rtol = 2e-9;
  o.solver.atol = 2e-11;
  const models::ParameterSet params = models::find_model("slip.feet").defaults;
  studies::SwingStudyInput in;
  in.scenario = "test";
  in.kind = studies::SwingKind::kFeet;
  in.params.base = slip::slip_feet_params_from(params);
  in.reference = slip::hip_reference(*slip::slip_reference_from(in.params.base, params));
  const models::ModelInstance m = models::make_model("slip.feet");
  in.initial_mode = m.initial_mode;
  in.initial_state = m.initial_state;
  in.t_end = 1.0;
  const studies::SwingStudyResult r = studies::run_swing_study(in, o);
  ASSERT_TRUE(r.orbit.converged) << r.orbit.reason;
  ASSERT_TRUE(r.radius_variational.has_value());
  EXPECT_LT(*r.radius_variational, 1.0);  // Proposition 2
  ASSERT_TRUE(r.on_orbit.ok) << r.on_orbit.message;
  EXPECT_LT(r.on_orbit.audit_residual, 1e-6);
  // The walk is slower than the reference (the report's finding: 0.766 m/s against the
  // paper's 1.01 m/s); the CoT with one foot mass exceeds the one with two (smaller m).
  EXPECT_NEAR(r.on_orbit.average_speed, 0.766, 0.01);
  EXPECT_GT(r.cot_one_foot, r.on_orbit.cost_of_transport);
  ASSERT_GE(r.solver_uses.size(), 4u);
  for (const auto& u : r.solver_uses) EXPECT_EQ(u.rtol, 2e-9) << u.purpose;
}

}  // namespace
