// Rough terrain for the swing-leg V-SLIP models (issue 4, the paper's motivation, Visser et al.
// Sec. I): the ground profile of SwingModelOptions enters the models with feet (Sec. IV) and
// with knees (Sec. V) as it enters the V-SLIP (vslip.hpp), a flat profile is the flat model, the
// energy audit closes over a step, and a single step of ±1 cm is recovered from (±2, ±5 cm are
// reported).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "stride/models/slip/vslip_feet.hpp"
#include "stride/models/slip/vslip_knees.hpp"

namespace stride::models::slip {
namespace {

const VslipFeetParams& feet_params() {
  static const VslipFeetParams p;
  return p;
}

const VslipKneesParams& knees_params() {
  static const VslipKneesParams p;
  return p;
}

const HipReference& paper_reference() {
  static const HipReference r = hip_reference(make_reference_gait(SlipParams{}));
  return r;
}

Eigen::VectorXd feet_start() {
  return feet_lift_off_map(feet_params(), paper_reference().step_length,
                           reference_lift_off_state(feet_params(), paper_reference()));
}

Eigen::VectorXd knees_start() {
  return knees_lift_off_map(knees_params(), paper_reference().step_length,
                            reference_lift_off_state(knees_params().base, paper_reference()));
}

GroundProfile zero_profile() {
  return [](double) { return 0.0; };
}

/// Every flow and every guard value of two systems agree exactly at `x` in mode `mode`.
void expect_same_mode(const hybrid::HybridSystem& a, const hybrid::HybridSystem& b, int mode,
                      const Eigen::VectorXd& x) {
  const hybrid::Mode& ma = a.mode(mode);
  const hybrid::Mode& mb = b.mode(mode);
  ASSERT_EQ(ma.dimension, mb.dimension);
  Eigen::VectorXd da(ma.dimension), db(mb.dimension);
  ma.flow.rhs(0.0, x, da);
  mb.flow.rhs(0.0, x, db);
  for (int i = 0; i < ma.dimension; ++i) EXPECT_EQ(da[i], db[i]) << ma.name << " rhs " << i;
  ASSERT_EQ(ma.guards.size(), mb.guards.size());
  for (std::size_t g = 0; g < ma.guards.size(); ++g) {
    EXPECT_EQ(ma.guards[g].function(0.0, x), mb.guards[g].function(0.0, x)) << ma.guards[g].name;
    Eigen::VectorXd ga(ma.dimension), gb(mb.dimension);
    ma.guards[g].gradient(0.0, x, ga);
    mb.guards[g].gradient(0.0, x, gb);
    for (int i = 0; i < ma.dimension; ++i) EXPECT_EQ(ga[i], gb[i]) << ma.guards[g].name << " gradient " << i;
  }
}

// Source: z ≡ 0 makes every q2 − z(c) equal to q2 in IEEE arithmetic (x − 0.0 = x), so a zero
// profile must reproduce the flows, guards and guard gradients of the model without a profile
// exactly; and the walk differs only by the lift-off shift (off with a profile), so the lift-off
// states agree to rounding.
TEST(SlipSwingTerrain, FlatProfileIsTheFlatModel) {
  const HipReference& ref = paper_reference();
  SwingModelOptions with;
  with.ground = zero_profile();
  const hybrid::HybridSystem feet_a = make_vslip_feet(feet_params(), ref);
  const hybrid::HybridSystem feet_b = make_vslip_feet(feet_params(), ref, with);
  Eigen::VectorXd xs(kFeetSingleSupportDim);
  xs << 0.13, 0.93, 2.2, 14.0, -3.0, 1.7, 0.02, 0.1, 1.1;
  Eigen::VectorXd xd(kDoubleSupportDim);
  xd << 0.31, 0.95, 90.0, -4.0, 0.05, 0.72;
  expect_same_mode(feet_a, feet_b, 0, xs);
  expect_same_mode(feet_a, feet_b, 1, xd);
  expect_same_mode(feet_a, feet_b, 2, xd);
  const hybrid::HybridSystem knees_a = make_vslip_knees(knees_params(), ref);
  const hybrid::HybridSystem knees_b = make_vslip_knees(knees_params(), ref, with);
  Eigen::VectorXd xk(kKneesSingleSupportDim);
  xk << 0.13, 0.93, 2.2, 0.95, 14.0, -3.0, 1.7, -0.4, 0.02, 0.1, 1.1, 1.0;
  for (int m = 0; m < 2; ++m) expect_same_mode(knees_a, knees_b, m, xk);
  for (int m = 2; m < 4; ++m) expect_same_mode(knees_a, knees_b, m, xd);
  // A step of height 0 is a zero profile: the walk is the flat one, to rounding.
  const SwingStepResponse f = vslip_feet_step_response(feet_params(), ref, feet_start(), 0.0, 6);
  EXPECT_TRUE(f.survived) << f.failure;
  EXPECT_EQ(f.disturbed_step, -1);
  EXPECT_LT(f.max_deviation, 1e-9);
  const SwingStepResponse k = vslip_knees_step_response(knees_params(), ref, knees_start(), 0.0, 6);
  EXPECT_TRUE(k.survived) << k.failure;
  EXPECT_EQ(k.disturbed_step, -1);
  EXPECT_LT(k.max_deviation, 1e-9);
}

// Source: the energy balance ΔH = W_port − E_td + E_lo (no dissipation in the flows) must close
// on uneven ground too, with H using the foot heights; a step up makes the new leg start
// compressed at touchdown, which E_td has to account for.
TEST(SlipSwingTerrain, EnergyAuditClosesOverAStep) {
  const HipReference& ref = paper_reference();
  for (const double dz : {0.01, -0.01}) {
    SwingModelOptions o{.audit = true, .terminal_lift_off = true};
    const Eigen::VectorXd x0 = feet_start();
    o.ground = ground_step(x0[6] + 1.5 * ref.step_length, dz);
    const hybrid::HybridSystem sys = make_vslip_feet(feet_params(), ref, o);
    const GroundProfile g = o.ground;
    const WalkResult w = walk_steps(
        sys, x0, 4, swing_step_simulator_options(),
        [g](const Eigen::VectorXd& x) { return feet_single_support_energy(feet_params(), x, g); },
        feet_params().total_mass(), feet_params().gravity);
    ASSERT_TRUE(w.ok) << w.message;
    EXPECT_LT(w.audit_residual, 1e-6) << "dz = " << dz;
    // The hip ends on the new level: q2 − z(c) near the flat gait's height, q2 itself shifted by dz.
    EXPECT_NEAR(w.final_state[1] - g(w.final_state[6]), x0[1], 0.02);
    // The same balance for the model with knees.
    const Eigen::VectorXd k0 = knees_start();
    SwingModelOptions ok{.audit = true, .terminal_lift_off = true};
    ok.ground = ground_step(k0[8] + 1.5 * ref.step_length, dz);
    const hybrid::HybridSystem ksys = make_vslip_knees(knees_params(), ref, ok);
    const WalkResult wk = walk_steps(
        ksys, k0, 4, swing_step_simulator_options(),
        [g = ok.ground](const Eigen::VectorXd& x) {
          return knees_single_support_energy(knees_params(), x, g);
        },
        knees_params().base.total_mass(), knees_params().base.gravity);
    ASSERT_TRUE(wk.ok) << wk.message;
    EXPECT_LT(wk.audit_residual, 1e-6) << "knees, dz = " << dz;
  }
}

/// Central differences of a function R^n -> R^m.
Eigen::MatrixXd differences(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f,
                            const Eigen::VectorXd& x, double h) {
  const Eigen::VectorXd f0 = f(x);
  Eigen::MatrixXd j(f0.size(), x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    Eigen::VectorXd a = x, b = x;
    a[i] += h;
    b[i] -= h;
    j.col(i) = (f(a) - f(b)) / (2.0 * h);
  }
  return j;
}

/// AD guard gradients and reset Jacobians of `mode` against central differences at x.
void expect_derivatives(const hybrid::HybridSystem& sys, int mode, const Eigen::VectorXd& x) {
  const hybrid::Mode& m = sys.mode(mode);
  for (const hybrid::Guard& g : m.guards) {
    Eigen::VectorXd grad(m.dimension);
    g.gradient(0.0, x, grad);
    const Eigen::MatrixXd fd = differences(
        [&g](const Eigen::VectorXd& y) { return Eigen::VectorXd::Constant(1, g.function(0.0, y)); }, x, 1e-6);
    EXPECT_LT((fd.row(0).transpose() - grad).norm(), 1e-6 * (1.0 + grad.norm())) << m.name << " " << g.name;
    if (g.reset && g.reset_jacobian) {
      const Eigen::VectorXd y = g.reset(0.0, x);
      Eigen::MatrixXd jac(y.size(), m.dimension);
      g.reset_jacobian(0.0, x, jac);
      const Eigen::MatrixXd fdr =
          differences([&g](const Eigen::VectorXd& z) { return Eigen::VectorXd(g.reset(0.0, z)); }, x, 1e-6);
      EXPECT_LT((fdr - jac).norm(), 1e-5 * (1.0 + jac.norm())) << m.name << " " << g.name << " reset";
    }
  }
}

// Source: central differences. Away from the step edge z is constant, so the AD derivatives of
// the guards and resets (which treat z(c) as a constant) must match the differences, with the
// feet on the raised level (2 cm) — the stance foot, the rear foot and the swing foot.
TEST(SlipSwingTerrain, GuardGradientsAndResetJacobiansOnARaisedLevel) {
  const HipReference& ref = paper_reference();
  SwingModelOptions o;
  o.ground = ground_step(-1.0, 0.02);  // every position used below is on z = 0.02
  const hybrid::HybridSystem feet = make_vslip_feet(feet_params(), ref, o);
  Eigen::VectorXd xs(kFeetSingleSupportDim);
  xs << 0.13, 0.95, 2.2, 14.0, -3.0, 1.7, 0.02, 0.1, 1.1;
  Eigen::VectorXd xd(kDoubleSupportDim);
  xd << 0.31, 0.95, 90.0, -4.0, 0.05, 0.72;
  expect_derivatives(feet, 0, xs);
  expect_derivatives(feet, 1, xd);
  expect_derivatives(feet, 2, xd);
  const hybrid::HybridSystem knees = make_vslip_knees(knees_params(), ref, o);
  Eigen::VectorXd xk(kKneesSingleSupportDim);
  xk << 0.13, 0.95, 2.2, 0.95, 14.0, -3.0, 1.7, -0.4, 0.02, 0.1, 1.1, 1.0;
  expect_derivatives(knees, 0, xk);
  expect_derivatives(knees, 1, xk);
  expect_derivatives(knees, 2, xd);
}

void report(const char* model, const SwingStepResponse& r) {
  std::printf("%s dz = %+.0f cm: survived %d, disturbed at %d, recovered after %d, max deviation %.3g%s%s\n",
              model, 100.0 * r.height, r.survived ? 1 : 0, r.disturbed_step, r.steps_to_recover,
              r.max_deviation, r.failure.empty() ? "" : ", ", r.failure.c_str());
}

/// The failure of a step response names one of the models' terminal guards.
void expect_failure_guard(const SwingStepResponse& r) {
  if (r.survived) return;
  const bool named = r.failure.find("'fall'") != std::string::npos ||
                     r.failure.find("'flight'") != std::string::npos ||
                     r.failure.find("'front_lift_off'") != std::string::npos;
  EXPECT_TRUE(named) << r.failure;
}

// Measured (12 steps, edge 3.5 step lengths ahead, tolerance 1e-4 on the lift-off deviation):
// +1 cm: disturbed at lift-off 3, recovered 4 lift-offs later (max deviation 0.0247);
// −1 cm: disturbed at 3, recovered after 3 (max deviation 0.0327). The edge lies between the
// footholds 3 and 4, so lift-off 3 is the first one from the new level.
TEST(SlipSwingTerrain, FeetRecoverFromOneCentimetre) {
  const struct {
    double dz;
    int recover;
  } cases[] = {{0.01, 4}, {-0.01, 3}};
  for (const auto& c : cases) {
    const SwingStepResponse r =
        vslip_feet_step_response(feet_params(), paper_reference(), feet_start(), c.dz);
    report("feet", r);
    ASSERT_TRUE(r.survived) << r.failure;
    EXPECT_EQ(r.disturbed_step, 3);
    EXPECT_EQ(r.steps_to_recover, c.recover) << "dz = " << c.dz;
    EXPECT_LT(r.deviation.back(), r.tolerance);
  }
}

// Measured (as above): +1 cm: disturbed at lift-off 3, recovered after 5 (max deviation 0.0257);
// −1 cm: disturbed at 3, recovered after 4 (max deviation 0.0349).
TEST(SlipSwingTerrain, KneesRecoverFromOneCentimetre) {
  const struct {
    double dz;
    int recover;
  } cases[] = {{0.01, 5}, {-0.01, 4}};
  for (const auto& c : cases) {
    const SwingStepResponse r =
        vslip_knees_step_response(knees_params(), paper_reference(), knees_start(), c.dz);
    report("knees", r);
    ASSERT_TRUE(r.survived) << r.failure;
    EXPECT_EQ(r.disturbed_step, 3);
    EXPECT_EQ(r.steps_to_recover, c.recover) << "dz = " << c.dz;
    EXPECT_LT(r.deviation.back(), r.tolerance);
  }
}

// Reported, not required (measured): feet +2 cm recovers after 5, −2 cm after 4; knees +2 cm
// recovers after 5, −2 cm falls ('fall', step 5); ±5 cm: both fail — +5 cm feet 'flight' (step 4),
// knees 'fall' (step 7); −5 cm both 'flight' at step 3 (the stance leg reaches its rest length
// before the hip comes down to the lower level). Checked: a failure names a terminal guard, and a
// walk that survives is the flat one before the edge.
TEST(SlipSwingTerrain, LargerStepsReported) {
  for (const double dz : {0.02, -0.02, 0.05, -0.05}) {
    const SwingStepResponse feet =
        vslip_feet_step_response(feet_params(), paper_reference(), feet_start(), dz);
    const SwingStepResponse knees =
        vslip_knees_step_response(knees_params(), paper_reference(), knees_start(), dz);
    report("feet", feet);
    report("knees", knees);
    for (const SwingStepResponse* rp : {&feet, &knees}) {
      const SwingStepResponse& r = *rp;
      expect_failure_guard(r);
      for (std::size_t k = 0; k < std::min<std::size_t>(3, r.deviation.size()); ++k)
        EXPECT_LT(r.deviation[k], 1e-9) << "before the edge, dz = " << dz;
    }
  }
}

}  // namespace
}  // namespace stride::models::slip
