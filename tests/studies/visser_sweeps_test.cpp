// The sweeps of the Visser study's swing-leg section (studies/src/visser_sweeps.cpp, issue 9
// item 7): the swing leg's velocity after lift-off from the model's momenta, the T_swing sweep,
// the lift-off map with a replaced swing-leg velocity (identity at factor 1, energy audit closed
// otherwise) and the literal touchdown rule of Visser et al. footnote 3.
// Inputs are built as the study's callers build them (apps/study_registry.cpp): VisserOptions
// defaults with the [solver] of scenarios/visser_feet.toml (CVODE BDF, rtol 1e-10, atol 1e-12),
// which the caller copies into VisserOptions::solver. With the SimulatorOptions defaults
// (rtol 1e-8) instead, swing_orbit's Newton (tolerance 1e-9) stalls on the printed feet model at
// a residual of 1.4e-9 ("no decrease along the Newton step"), so no row would start on an orbit.

#include "../../studies/src/visser_sweeps.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "stride/models/registry.hpp"
#include "stride/models/slip/names.hpp"
#include "stride/models/slip/slip_registry.hpp"

namespace stride::studies {
namespace {

namespace slip = models::slip;

SwingStudyInput input(SwingKind kind) {
  const models::ParameterSet& defaults =
      models::find_model(kind == SwingKind::kFeet ? "slip.feet" : "slip.knees").defaults;
  SwingStudyInput in;
  in.kind = kind;
  in.params = {};  // VslipKneesParams defaults (Table I, m_f = 2.5 kg, Sec. IV-C / V-C)
  in.reference = slip::hip_reference(*slip::slip_reference_from(in.params.base, defaults));
  return in;
}

/// VisserOptions defaults with the scenario's [solver].
VisserOptions scenario_options() {
  VisserOptions o;
  o.solver.backend = hybrid::Backend::kCvode;
  o.solver.cvode_method = hybrid::CvodeMethod::kBdf;
  o.solver.rtol = 1e-10;
  o.solver.atol = 1e-12;
  return o;
}

/// A model of the study and its unmodified orbit + walk, computed once, exactly as
/// run_swing_study computes them.
struct Study {
  SwingStudyInput in;
  VisserOptions options = scenario_options();
  SwingModel model;
  analysis::PeriodicOrbit orbit;
  slip::WalkResult walk;
  double max_multiplier = 0.0;
  explicit Study(SwingKind kind)
      : in(input(kind)), model(make_swing_model(in.kind, in.params, in.reference)) {
    SolverLog solvers(options.solver);
    orbit = swing_orbit(model, solvers.options("swing orbit"));
    walk = model.walk(model.lift_off(orbit.state), options.cot_steps, solvers.options("swing walks"));
    if (orbit.converged) max_multiplier = orbit.floquet.multipliers.cwiseAbs().maxCoeff();
  }
};

const Study& feet() {
  static const Study f(SwingKind::kFeet);
  return f;
}

const Study& knees() {
  static const Study k(SwingKind::kKnees);
  return k;
}

/// The lift_off guard of mode double_support_band of `system`.
const hybrid::Guard& lift_off_guard(const hybrid::HybridSystem& system) {
  const int band = system.mode_index(slip::kSwingDoubleBand);
  return system.mode(band).guards.at(
      static_cast<std::size_t>(system.guard_index(band, slip::kSwingLiftOffGuard)));
}

/// Joint velocities and H of a single-support state of either model.
Eigen::VectorXd joint_velocity(const Study& s, const Eigen::VectorXd& y) {
  if (s.in.kind == SwingKind::kFeet) return slip::feet_joint_velocity(s.in.params.base, y);
  return slip::knees_joint_velocity(s.in.params, y);
}
double single_energy(const Study& s, const Eigen::VectorXd& y) {
  if (s.in.kind == SwingKind::kFeet) return slip::feet_single_support_energy(s.in.params.base, y);
  return slip::knees_single_support_energy(s.in.params, y);
}

TEST(VisserSweeps, SwingLegVelocityIsTheModelsJointVelocity) {
  for (const Study* s : {&feet(), &knees()}) {
    const Eigen::VectorXd& x = s->model.reference_start;
    const double qd3 = joint_velocity(*s, x)[2];
    EXPECT_NEAR(swing_leg_velocity(s->model, x), qd3, 1e-13 * std::abs(qd3)) << s->model.key;
    Eigen::VectorXd xa = Eigen::VectorXd::Zero(x.size() + slip::kAuditStates);  // audited: same value
    xa.head(x.size()) = x;
    EXPECT_EQ(swing_leg_velocity(s->model, xa), swing_leg_velocity(s->model, x));
    EXPECT_THROW(swing_leg_velocity(s->model, Eigen::VectorXd::Zero(6)), std::invalid_argument);
    std::printf("%s: q3dot after the reference's lift-off %.6f rad/s\n", s->model.key.c_str(), qd3);
  }
  // Feet: the printed map's ċ1 = q̇1 + L0 sin q3 q̇3 = 0 (measured: −1.4229 rad/s).
  const Study& f = feet();
  const Eigen::VectorXd& x = f.model.reference_start;
  const Eigen::VectorXd qd = joint_velocity(f, x);
  EXPECT_NEAR(qd[2], -qd[0] / (f.in.params.base.rest_length * std::sin(x[2])), 1e-12);
  EXPECT_NEAR(qd[2], -1.42, 0.01);
}

// Φ_f at the map level, on the audited systems: positions and the other joint velocities kept,
// q̇3 scaled by f, E_lo changed by exactly the kinetic energy the change adds, and the reset
// Jacobian (chain rule with AD) equal to central differences of the reset.
TEST(VisserSweeps, ReplacedLiftOffVelocityIsConsistent) {
  for (const Study* s : {&feet(), &knees()}) {
    const std::string& key = s->model.key;
    const Eigen::VectorXd ds = slip::reference_lift_off_state(s->in.params.base, s->in.reference);
    Eigen::VectorXd xm = Eigen::VectorXd::Zero(ds.size() + slip::kAuditStates);
    xm.head(ds.size()) = ds;
    const hybrid::Guard& printed = lift_off_guard(*s->model.audited);
    const Eigen::VectorXd y1 = printed.reset(0.0, xm);
    const int n = s->model.single_dim;
    const Eigen::VectorXd qd1 = joint_velocity(*s, y1.head(n));
    for (const double factor : {1.0, 0.0, -1.0, 0.5}) {
      const SwingModel mod = with_liftoff_swing_velocity(s->model, factor);
      const hybrid::Guard& g = lift_off_guard(*mod.audited);
      const Eigen::VectorXd y = g.reset(0.0, xm);
      ASSERT_EQ(y.size(), y1.size());
      if (factor == 1.0) {
        EXPECT_EQ(y, y1) << key << ": factor 1 is the printed map bit for bit";
        continue;
      }
      const int momenta = key == "feet" ? 3 : 4;  // (q, p) block: positions first, then momenta
      for (int i = 0; i < n; ++i)
        if (i < momenta || i >= 2 * momenta) {
          EXPECT_EQ(y[i], y1[i]) << key << " entry " << i;
        }
      const Eigen::VectorXd qd = joint_velocity(*s, y.head(n));
      for (int i = 0; i < qd.size(); ++i)
        EXPECT_NEAR(qd[i], i == 2 ? factor * qd1[2] : qd1[i], 1e-12)
            << key << " factor " << factor << " q̇" << i + 1;
      EXPECT_NEAR(swing_leg_velocity(mod, y), factor * qd1[2], 1e-12);
      const double dk = single_energy(*s, y.head(n)) - single_energy(*s, y1.head(n));
      EXPECT_NEAR(y[n + 3] - y1[n + 3], dk, 1e-10) << key << " factor " << factor;  // E_lo
      for (int i = 0; i < slip::kAuditStates; ++i)
        if (i != 3) {
          EXPECT_EQ(y[n + i], y1[n + i]);
        }
      // Reset Jacobian vs central differences.
      hybrid::Matrix jac = hybrid::Matrix::Zero(y.size(), xm.size());
      g.reset_jacobian(0.0, xm, jac);
      double worst = 0.0;
      for (Eigen::Index j = 0; j < xm.size(); ++j) {
        const double h = 1e-6 * std::max(1.0, std::abs(xm[j]));
        Eigen::VectorXd xp = xm, xq = xm;
        xp[j] += h;
        xq[j] -= h;
        const Eigen::VectorXd col = (g.reset(0.0, xp) - g.reset(0.0, xq)) / (2.0 * h);
        const double err =
            (jac.col(j) - col).cwiseAbs().maxCoeff() / std::max(1.0, col.cwiseAbs().maxCoeff());
        EXPECT_LT(err, 1e-6) << key << " factor " << factor << " column " << j;
        worst = std::max(worst, err);
      }
      std::printf(
          "%s factor %+.1f: q3dot %+.4f -> %+.4f rad/s, dE_lo %+.4f J, reset Jacobian vs differences %.1e\n",
          key.c_str(), factor, qd1[2], qd[2], y[n + 3] - y1[n + 3], worst);
    }
  }
}

TEST(VisserSweeps, FactorOneReproducesTheUnmodifiedModel) {
  for (const Study* s : {&feet(), &knees()}) {
    ASSERT_TRUE(s->orbit.converged) << s->model.key << ": " << s->orbit.reason;
    ASSERT_TRUE(s->walk.ok) << s->walk.message;
    VisserOptions o = s->options;
    o.swing_velocity_sweep = {1.0};
    SolverLog solvers(o.solver);
    const std::vector<SweepRow> rows = sweep_liftoff_velocity(s->model, o, solvers);
    ASSERT_EQ(rows.size(), 1u);
    const SweepRow& r = rows[0];
    EXPECT_EQ(r.setting, 1.0);
    EXPECT_TRUE(r.on_orbit);
    ASSERT_TRUE(r.walk.ok) << r.walk.message;
    EXPECT_NEAR(r.walk.average_speed, s->walk.average_speed, 1e-12) << s->model.key;
    EXPECT_NEAR(r.walk.cost_of_transport, s->walk.cost_of_transport, 1e-12) << s->model.key;
    EXPECT_NEAR(r.walk.lift_off_gain, s->walk.lift_off_gain, 1e-12) << s->model.key;
    ASSERT_TRUE(r.max_multiplier.has_value());
    EXPECT_NEAR(*r.max_multiplier, s->max_multiplier, 1e-12) << s->model.key;
    EXPECT_EQ(r.swing_velocity, swing_leg_velocity(s->model, s->model.lift_off(s->orbit.state)));
    std::printf(
        "%s, printed map: speed %.6f m/s (diff at factor 1: %.1e), CoT %.4f, max|l| %.4f, q3dot %.4f rad/s\n",
        s->model.key.c_str(), s->walk.average_speed, r.walk.average_speed - s->walk.average_speed,
        s->walk.cost_of_transport, s->max_multiplier, r.swing_velocity);
  }
}

TEST(VisserSweeps, OwnSwingTimeRowReproducesTheUnmodifiedWalk) {
  const Study& f = feet();
  VisserOptions o = f.options;
  o.swing_time_sweep = {f.in.reference.single_support_time};
  SolverLog solvers(o.solver);
  const std::vector<SweepRow> rows = sweep_swing_time(f.in, o, solvers);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].setting, f.in.reference.single_support_time);
  EXPECT_TRUE(rows[0].on_orbit);
  ASSERT_TRUE(rows[0].walk.ok) << rows[0].walk.message;
  EXPECT_NEAR(rows[0].walk.average_speed, f.walk.average_speed, 1e-12);
  EXPECT_NEAR(rows[0].walk.cost_of_transport, f.walk.cost_of_transport, 1e-12);
  ASSERT_TRUE(rows[0].max_multiplier.has_value());
  EXPECT_NEAR(*rows[0].max_multiplier, f.max_multiplier, 1e-12);
  EXPECT_EQ(rows[0].swing_velocity, swing_leg_velocity(f.model, f.model.lift_off(f.orbit.state)));
}

TEST(VisserSweeps, ModifiedLiftOffMapKeepsTheEnergyAuditClosed) {
  for (const Study* s : {&feet(), &knees()}) {
    VisserOptions o = s->options;
    o.swing_velocity_sweep = {0.0, -1.0};
    SolverLog solvers(o.solver);
    const std::vector<SweepRow> rows = sweep_liftoff_velocity(s->model, o, solvers);
    ASSERT_EQ(rows.size(), 2u);
    for (const SweepRow& r : rows) {
      EXPECT_TRUE(r.on_orbit) << s->model.key << " factor " << r.setting;
      ASSERT_TRUE(r.walk.ok) << s->model.key << " factor " << r.setting << ": " << r.walk.message;
      EXPECT_EQ(r.walk.steps, o.cot_steps);
      EXPECT_LE(r.walk.audit_residual, 1e-6) << s->model.key << " factor " << r.setting;
      // The replacement adds kinetic energy at every lift-off, booked in E_lo.
      EXPECT_GT(r.walk.lift_off_gain - s->walk.lift_off_gain, 1.0) << s->model.key << " factor " << r.setting;
      std::printf(
          "%s factor %+.1f: q3dot %+.4f rad/s, speed %.4f m/s, CoT %.4f, E_lo %.3f J (printed %.3f J), "
          "audit %.1e\n",
          s->model.key.c_str(), r.setting, r.swing_velocity, r.walk.average_speed, r.walk.cost_of_transport,
          r.walk.lift_off_gain, s->walk.lift_off_gain, r.walk.audit_residual);
    }
    EXPECT_NEAR(rows[0].swing_velocity, 0.0, 1e-12);  // factor 0: the swing leg starts at rest
    EXPECT_GT(rows[1].swing_velocity, 0.5);           // factor −1: swinging forward
  }
}

TEST(VisserSweeps, LiteralTouchdownRuleMakesTheFeetModelFall) {
  const Study& f = feet();
  SolverLog solvers(f.options.solver);
  const LiteralTouchdown lt = literal_touchdown_walk(f.in, f.options, solvers);
  std::printf("feet, literal touchdown: %s\n", lt.outcome.c_str());
  // Measured (scenario solver, rtol 1e-10; the same with the SimulatorOptions defaults): the
  // first touchdown fires 0.278 s after the lift-off at q3 = 107.2° as the foot emerges from the
  // floor (rising at 1.094 m/s); the first step completes, and step 1 ends at t = 1.478 s with
  // the stance leg at rest length (guard "flight").
  EXPECT_TRUE(lt.falls) << lt.outcome;
  EXPECT_EQ(lt.steps, 1);
  EXPECT_EQ(lt.step, 1);
  EXPECT_EQ(lt.guard, slip::kFlightGuard);
  EXPECT_NEAR(lt.time, 1.478, 0.01);
  EXPECT_NEAR(lt.first_touchdown_angle, 107.2 * std::numbers::pi / 180.0, 0.01);
  EXPECT_GT(lt.first_touchdown_foot_velocity, 0.5);  // emerging

  // The knees model retracts the swing foot above the floor: the literal rule changes nothing
  // (measured: all 10 steps, first touchdown with the foot coming down at 117.5°).
  const Study& k = knees();
  const LiteralTouchdown lk = literal_touchdown_walk(k.in, k.options, solvers);
  std::printf("knees, literal touchdown: %s\n", lk.outcome.c_str());
  EXPECT_FALSE(lk.falls) << lk.outcome;
  EXPECT_EQ(lk.steps, k.options.cot_steps);
  EXPECT_LT(lk.first_touchdown_foot_velocity, 0.0);
}

}  // namespace
}  // namespace stride::studies
