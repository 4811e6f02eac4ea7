#include "stride/models/hzd/test_gait.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <boost/math/tools/roots.hpp>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

#include "stride/models/control/bezier_curve.hpp"

namespace stride::models::hzd {

namespace {

bool in_open_range(double v, double lo, double hi) { return v > lo && v < hi; }

/// Thrown by the lean solve's functor at a lean without an HZD orbit: ends the solve.
struct NoOrbit {};

/// Speed evaluations allowed to the lean solve. Every TOMS 748 iteration (≤ 4 evaluations) at
/// least halves the bracket, so a grid cell of lean_max/30 closes to 2⁻⁴⁹ lean_max within
/// 4·45 = 180 evaluations even on a jump of the speed (~10 on a smooth one): the limit is not what
/// ends the solve, and `converged` is false if it is.
constexpr std::uintmax_t kLeanIterations = 200;

}  // namespace

void TestGaitSpec::validate() const {
  const double half_pi = std::numbers::pi / 2;
  if (!in_open_range(half_step_angle, 0.0, half_pi) || !in_open_range(knee_flexion, 0.0, half_pi))
    throw std::invalid_argument("TestGaitSpec: half_step_angle and knee_flexion must lie in (0, pi/2)");
  if (!(swing_knee_bump >= 0.0 && swing_knee_bump < half_pi) || !(trunk_lean >= 0.0 && trunk_lean < half_pi))
    throw std::invalid_argument("TestGaitSpec: swing_knee_bump and trunk_lean must lie in [0, pi/2)");
  if (degree < 3)
    throw std::invalid_argument("TestGaitSpec: expected degree >= 3, got " + std::to_string(degree));
}

HzdGait make_test_gait(const multibody::FiveLinkBiped& biped, const TestGaitSpec& spec) {
  spec.validate();
  const int m = spec.degree;
  const double theta_plus = spec.half_step_angle;  // by symmetry; invariance recomputes it
  const double theta_minus = -spec.half_step_angle;
  // The family's joint angles at s (file comment of the header).
  auto joints = [&](double s) {
    const double theta = theta_plus + s * (theta_minus - theta_plus);
    const double q3 = -spec.knee_flexion;
    const double q4 = -spec.knee_flexion - 4.0 * spec.swing_knee_bump * s * (1.0 - s);
    Eigen::Vector4d q;
    q << theta + spec.knee_flexion / 2 + spec.trunk_lean, -theta - q4 / 2 + spec.trunk_lean, q3, q4;
    return q;
  };
  // Bernstein collocation at s_i = i/M: exact for these polynomials of degree ≤ 2 ≤ M.
  Eigen::MatrixXd basis(m + 1, m + 1);
  Eigen::MatrixXd values(m + 1, 4);
  for (int i = 0; i <= m; ++i) {
    const double s = static_cast<double>(i) / m;
    basis.row(i) = control::BezierCurve::bernstein_basis(m, s).transpose();
    values.row(i) = joints(s).transpose();
  }
  const Eigen::MatrixXd alpha = basis.partialPivLu().solve(values).transpose();  // 4 × (M+1)
  return make_impact_invariant_gait(biped, alpha.rightCols(m - 1), theta_minus);
}

GaitChecks check_gait(const FiveLinkWalker& walker, int samples) {
  GaitChecks out;
  const multibody::FiveLinkBiped& biped = walker.biped();
  const control::ZeroDynamicsPotential v0 = walker.potential();
  const control::HzdClosedForm cf = control::analyze_hzd_closed_form(walker.delta0(), v0);
  out.orbit_exists = cf.feasible;
  if (!cf.feasible) {
    out.violations.push_back("no_stable_orbit");
    return out;
  }
  const double l1_star = *cf.l1_star;
  const HzdGait& gait = walker.gait();
  multibody::PlanarTreeWorkspace ws = biped.stance().make_workspace();
  multibody::PlanarTreeWorkspace wa = biped.augmented().make_workspace();
  std::vector<multibody::ContactViolation> violations;
  out.min_swing_clearance = std::numeric_limits<double>::infinity();
  out.min_normal_force = std::numeric_limits<double>::infinity();
  out.min_knee_flexion = std::numeric_limits<double>::infinity();
  control::IoWorkspace io = walker.controller().make_workspace();
  Eigen::VectorXd u(4), qdd(5);
  for (int i = 0; i < samples; ++i) {
    const double s = static_cast<double>(i) / (samples - 1);
    const double theta = gait.theta_plus + s * (gait.theta_minus - gait.theta_plus);
    // L1 at θ from eq. (55) with V0 from the adaptive rule on [θ⁺, θ].
    double v = 0.0;
    if (i > 0) {
      control::PotentialOptions po;
      po.rule = control::QuadratureRule::kAdaptive;
      po.n_theta = 2;
      v = control::zero_dynamics_potential([&](double th) { return walker.f_l1(th); },
                                           [&](double th) { return walker.f_theta(th); }, gait.theta_plus,
                                           theta, po)
              .end();
    }
    const auto l1 = walker.l1_along_step(l1_star, v);
    if (!l1) {
      out.violations.push_back("step_not_completed");
      return out;
    }
    const Eigen::VectorXd x = walker.surface_state(theta, *l1);
    if (s >= 0.02 && s <= 0.98)
      out.min_swing_clearance = std::min(out.min_swing_clearance, biped.swing_foot(x.head(5), ws).y());
    walker.controller().evaluate(x.head(5), x.tail(5), io, u, qdd);
    const Eigen::Vector2d f = biped.stance_force(x.head(5), x.tail(5), qdd, wa);
    out.min_normal_force = std::min(out.min_normal_force, f.y());
    out.max_friction_ratio = std::max(out.max_friction_ratio, std::abs(f.x()) / std::max(f.y(), 1e-300));
    const Eigen::Vector2d knees = multibody::FiveLinkBiped::knee_flexion(x.head(5));
    out.min_knee_flexion = std::min(out.min_knee_flexion, knees.minCoeff());
    multibody::ContactLimits limits = walker.options().limits;
    limits.ground_tolerance = 1e-7;  // the feet touch the ground at both ends of the step
    biped.check_stance(s, x.head(5), x.tail(5), qdd, limits, wa, violations);
  }
  // The impact at θ⁻ (Bauer2016 eqs. (21)-(24)).
  const Eigen::VectorXd xm = walker.surface_state(gait.theta_minus, l1_star);
  multibody::ImpactWorkspace iw = biped.make_impact_workspace();
  multibody::ImpactResult r = multibody::FiveLinkBiped::make_impact_result();
  biped.impact(xm.head(5), xm.tail(5), iw, r);
  out.impact_impulse_ratio = std::abs(r.impulse.x()) / std::max(r.impulse.y(), 1e-300);
  out.liftoff = r.qa_dot_plus(1) > 0.0;
  multibody::ContactLimits limits = walker.options().limits;
  limits.ground_tolerance = 1e-7;
  biped.check_impact(1.0, xm.head(5), r, limits, ws, violations);
  for (const auto& v : violations) {
    if (std::find(out.violations.begin(), out.violations.end(), v.name) == out.violations.end())
      out.violations.push_back(v.name);
  }
  if (!(out.min_swing_clearance > 0.0)) out.violations.push_back("swing_clearance");
  return out;
}

TestGaitDesign design_test_gait(std::shared_ptr<const multibody::FiveLinkBiped> biped, TestGaitSpec spec,
                                double target_speed, double lean_max, WalkerOptions options) {
  if (!biped) throw std::invalid_argument("design_test_gait: biped is null");
  spec.validate();
  if (!(target_speed > 0.0)) throw std::invalid_argument("design_test_gait: target_speed must be positive");
  TestGaitDesign out;
  // Speed error of the HZD orbit at lean λ, or NaN where there is no orbit.
  auto speed_error = [&](double lean) {
    TestGaitSpec s = spec;
    s.trunk_lean = lean;
    const FiveLinkWalker walker(biped, make_test_gait(*biped, s), options);
    const HzdSummary sum = summarize_hzd(walker);
    return sum.closed_form.feasible ? sum.speed - target_speed : std::numeric_limits<double>::quiet_NaN();
  };
  // Bracket on a grid of leans, then TOMS 748 (Alefeld, Potra & Shi 1995, ACM TOMS 21:327;
  // Boost.Math toms748_solve) to 50 bits in λ: the speed then meets the target to ~1e-15 m/s.
  constexpr int kGrid = 30;
  double lo = 0.0, hi = 0.0, f_lo = 0.0, f_hi = 0.0;
  bool bracketed = false;
  double prev_lean = 0.0, prev_f = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i <= kGrid && !bracketed; ++i) {
    const double lean = lean_max * i / kGrid;
    const double f = speed_error(lean);
    if (std::isfinite(f) && std::isfinite(prev_f) && (f == 0.0 || (f > 0.0) != (prev_f > 0.0))) {
      lo = prev_lean, f_lo = prev_f, hi = lean, f_hi = f;
      bracketed = true;
    }
    prev_lean = lean, prev_f = f;
  }
  double lean = spec.trunk_lean;
  if (bracketed) {
    // The answer is the evaluated lean with the smallest speed error (an end of the final
    // bracket); a lean without an orbit inside the bracket ends the solve unconverged there.
    double best_error = std::abs(f_lo) < std::abs(f_hi) ? std::abs(f_lo) : std::abs(f_hi);
    lean = std::abs(f_lo) < std::abs(f_hi) ? lo : hi;
    auto finite_error = [&](double l) {
      ++out.iterations;
      const double f = speed_error(l);
      if (!std::isfinite(f)) {
        lean = l;  // reported as it stands, like the former secant loop
        throw NoOrbit{};
      }
      if (std::abs(f) < best_error) best_error = std::abs(f), lean = l;
      return f;
    };
    // 50 bits of λ, or 2⁻⁴⁹ lean_max absolute for a bracket that closes on λ = 0.
    auto tolerance = [rel = boost::math::tools::eps_tolerance<double>(50), abs = std::ldexp(lean_max, -49)](
                         double a, double b) mutable { return b - a <= abs || rel(a, b); };
    std::uintmax_t max_iterations = kLeanIterations;
    try {
      const auto [a, b] =
          boost::math::tools::toms748_solve(finite_error, lo, hi, f_lo, f_hi, tolerance, max_iterations);
      // A closed bracket around a jump of the speed is no solution: the former 1e-9 m/s applies.
      out.converged = (a == b || tolerance(a, b)) && best_error < 1e-9;
    } catch (const NoOrbit&) {
      out.converged = false;
    }
  }
  spec.trunk_lean = lean;
  out.spec = spec;
  out.gait = make_test_gait(*biped, spec);
  const FiveLinkWalker walker(biped, out.gait, options);
  out.summary = summarize_hzd(walker);
  out.checks = check_gait(walker);
  return out;
}

RobotTestGait bauer_test_gait() {
  RobotTestGait r;
  r.name = "bauer";
  r.params = multibody::FiveLinkBipedParams{};
  r.target_speed = 1.0;
  return r;
}

RobotTestGait rabbit_test_gait() {
  RobotTestGait r;
  r.name = "rabbit";
  r.params = multibody::FiveLinkBipedParams::rabbit();
  r.target_speed = 0.8;
  return r;
}

TestGaitDesign design_test_gait(const RobotTestGait& robot, WalkerOptions options) {
  return design_test_gait(std::make_shared<const multibody::FiveLinkBiped>(robot.params), robot.spec,
                          robot.target_speed, 0.6, std::move(options));
}

}  // namespace stride::models::hzd
