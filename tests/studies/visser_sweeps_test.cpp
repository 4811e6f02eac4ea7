// The sweeps of the Visser study's swing-leg section (studies/src/visser_sweeps.cpp, issue 9
// item 7): the swing leg's velocity after lift-off from the model's momenta, the T_swing sweep,
// the lift-off map with a replaced swing-leg velocity (identity at factor 1, energy audit closed
// otherwise) and the literal touchdown rule of Visser et al. footnote 3.
// Inputs are built as the study's callers build them (apps/study_registry.cpp), VisserOptions
// defaults throughout.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "../../studies/src/visser_sweeps.hpp"
#include "stride/models/registry.hpp"
#include "stride/models/slip/names.hpp"
#include "stride/models/slip/slip_registry.hpp"

namespace stride::studies {
namespace {

namespace slip = models::slip;

SwingStudyInput input(SwingKind kind) {
  const models::ParameterSet& defaults = models::find_model(kind == SwingKind::kFeet ? "slip.feet" : "slip.knees").defaults;
  SwingStudyInput in;
  in.kind = kind;
  in.params = {};  // VslipKneesParams defaults (Table I, m_f = 2.5 kg, Sec. IV-C / V-C)
  in.reference = slip::hip_reference(*slip::slip_reference_from(in.params.base, defaults));
  return in;
}

/// The model of the feet study and its unmodified orbit + walk, computed once, exactly as
/// run_swing_study computes them.
struct Feet {
  SwingStudyInput in = input(SwingKind::kFeet);
  VisserOptions options;
  SwingModel model = make_swing_model(in.kind, in.params, in.reference);
  analysis::PeriodicOrbit orbit;
  slip::WalkResult walk;
  double max_multiplier = 0.0;
  Feet() {
    SolverLog solvers(options.solver);
    orbit = swing_orbit(model, solvers.options("swing orbit"));
    walk = model.walk(model.lift_off(orbit.state), options.cot_steps, solvers.options("swing walks"));
    max_multiplier = orbit.floquet.multipliers.cwiseAbs().maxCoeff();
  }
};

const Feet& feet() {
  static const Feet f;
  return f;
}

TEST(VisserSweeps, SwingLegVelocityIsTheModelsJointVelocity) {
  const Feet& f = feet();
  const Eigen::VectorXd& x = f.model.reference_start;
  const double feet_qd3 = slip::feet_joint_velocity(f.in.params.base, x)[2];
  EXPECT_NEAR(swing_leg_velocity(f.model, x), feet_qd3, 1e-13 * std::abs(feet_qd3));
  // The printed map's ċ1 = q̇1 + L0 sin q3 q̇3 = 0.
  const double qd1 = slip::feet_joint_velocity(f.in.params.base, x)[0];
  EXPECT_NEAR(feet_qd3, -qd1 / (f.in.params.base.rest_length * std::sin(x[2])), 1e-12);
  // Audited states too (same value).
  Eigen::VectorXd xa = Eigen::VectorXd::Zero(x.size() + slip::kAuditStates);
  xa.head(x.size()) = x;
  EXPECT_EQ(swing_leg_velocity(f.model, xa), swing_leg_velocity(f.model, x));
  EXPECT_THROW(swing_leg_velocity(f.model, Eigen::VectorXd::Zero(6)), std::invalid_argument);

  // Knees: canonical momenta p = M(q) q̇ (eq. (17)), on the same reference.
  SwingStudyInput kin = input(SwingKind::kKnees);
  const SwingModel knees = make_swing_model(kin.kind, kin.params, f.in.reference);
  const Eigen::VectorXd& y = knees.reference_start;
  const double knees_qd3 = slip::knees_joint_velocity(kin.params, y)[2];
  EXPECT_NEAR(swing_leg_velocity(knees, y), knees_qd3, 1e-13 * std::abs(knees_qd3));
  std::printf("q3dot after the reference's lift-off: feet %.6f rad/s, knees %.6f rad/s\n", feet_qd3, knees_qd3);
}

TEST(VisserSweeps, FactorOneReproducesTheUnmodifiedModel) {
  const Feet& f = feet();
  ASSERT_TRUE(f.orbit.converged) << f.orbit.reason;
  ASSERT_TRUE(f.walk.ok) << f.walk.message;
  VisserOptions o = f.options;
  o.swing_velocity_sweep = {1.0};
  SolverLog solvers(o.solver);
  const std::vector<SweepRow> rows = sweep_liftoff_velocity(f.model, o, solvers);
  ASSERT_EQ(rows.size(), 1u);
  const SweepRow& r = rows[0];
  EXPECT_EQ(r.setting, 1.0);
  EXPECT_TRUE(r.on_orbit);
  ASSERT_TRUE(r.walk.ok) << r.walk.message;
  EXPECT_NEAR(r.walk.average_speed, f.walk.average_speed, 1e-12);
  EXPECT_NEAR(r.walk.cost_of_transport, f.walk.cost_of_transport, 1e-12);
  EXPECT_NEAR(r.walk.lift_off_gain, f.walk.lift_off_gain, 1e-12);
  ASSERT_TRUE(r.max_multiplier.has_value());
  EXPECT_NEAR(*r.max_multiplier, f.max_multiplier, 1e-12);
  EXPECT_EQ(r.swing_velocity, swing_leg_velocity(f.model, f.model.lift_off(f.orbit.state)));
  std::printf("feet printed map: speed %.6f m/s, CoT %.4f, max|l| %.4f, q3dot %.4f rad/s\n", f.walk.average_speed,
              f.walk.cost_of_transport, f.max_multiplier, r.swing_velocity);
}

TEST(VisserSweeps, OwnSwingTimeRowReproducesTheUnmodifiedWalk) {
  const Feet& f = feet();
  VisserOptions o = f.options;
  o.swing_time_sweep = {f.in.reference.single_support_time};
  SolverLog solvers(o.solver);
  const std::vector<SweepRow> rows = sweep_swing_time(f.in, o, solvers);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_TRUE(rows[0].on_orbit);
  ASSERT_TRUE(rows[0].walk.ok) << rows[0].walk.message;
  EXPECT_NEAR(rows[0].walk.average_speed, f.walk.average_speed, 1e-12);
  EXPECT_NEAR(rows[0].walk.cost_of_transport, f.walk.cost_of_transport, 1e-12);
  ASSERT_TRUE(rows[0].max_multiplier.has_value());
  EXPECT_NEAR(*rows[0].max_multiplier, f.max_multiplier, 1e-12);
}

TEST(VisserSweeps, ModifiedLiftOffMapKeepsTheEnergyAuditClosed) {
  const Feet& f = feet();
  VisserOptions o = f.options;
  o.swing_velocity_sweep = {0.0, -1.0};
  SolverLog solvers(o.solver);
  const std::vector<SweepRow> rows = sweep_liftoff_velocity(f.model, o, solvers);
  ASSERT_EQ(rows.size(), 2u);
  for (const SweepRow& r : rows) {
    EXPECT_TRUE(r.on_orbit) << "factor " << r.setting;
    ASSERT_TRUE(r.walk.ok) << "factor " << r.setting << ": " << r.walk.message;
    EXPECT_EQ(r.walk.steps, o.cot_steps);
    EXPECT_LE(r.walk.audit_residual, 1e-6) << "factor " << r.setting;
    // The replacement changes the kinetic energy given at lift-off: the audit sees it.
    EXPECT_GT(std::abs(r.walk.lift_off_gain - f.walk.lift_off_gain), 1.0) << "factor " << r.setting;
    std::printf("factor %+.1f: q3dot %+.4f rad/s, speed %.4f m/s, CoT %.4f, E_lo %.3f J (printed %.3f J), audit %.1e\n",
                r.setting, r.swing_velocity, r.walk.average_speed, r.walk.cost_of_transport, r.walk.lift_off_gain,
                f.walk.lift_off_gain, r.walk.audit_residual);
  }
  // Factor 0: the swing leg starts at rest (to rounding of the momentum update).
  EXPECT_NEAR(rows[0].swing_velocity, 0.0, 1e-12);
  // Factor −1 reverses the printed (backward, ≈ −1.4 rad/s) swing velocity.
  EXPECT_GT(rows[1].swing_velocity, 1.0);
}

TEST(VisserSweeps, LiteralTouchdownRuleMakesTheFeetModelFall) {
  const Feet& f = feet();
  SolverLog solvers(f.options.solver);
  const LiteralTouchdown lt = literal_touchdown_walk(f.in, f.options, solvers);
  std::printf("literal touchdown: %s\n", lt.outcome.c_str());
  // Measured (VisserOptions defaults): MEASURED_PLACEHOLDER
  EXPECT_TRUE(lt.falls) << lt.outcome;
}

}  // namespace
}  // namespace stride::studies
