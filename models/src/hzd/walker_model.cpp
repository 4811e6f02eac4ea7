#include "stride/models/hzd/walker_model.hpp"

#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

namespace stride::models::hzd {

namespace {

RobotTestGait robot_of(std::string_view robot) {
  if (robot == "bauer") return bauer_test_gait();
  if (robot == "rabbit") return rabbit_test_gait();
  throw std::invalid_argument("hzd walker: unknown robot '" + std::string(robot) +
                              "' (known: bauer, rabbit)");
}

}  // namespace

const ParameterSchema<WalkerParameters>& walker_schema() {
  using P = WalkerParameters;
  using S = TestGaitSpec;
  constexpr double kHalfPi = std::numbers::pi / 2;
  static const ParameterSchema<S> spec =
      ParameterSchema<S>("hzd test gait")
          .real("half_step_angle", &S::half_step_angle, "rad",
                "beta: virtual legs at +-beta at impact; < pi/2", kPositive, kHalfPi)
          .real("knee_flexion", &S::knee_flexion, "rad",
                "kappa: knee flexion at impact and of the stance knee", kPositive, kHalfPi)
          .real("swing_knee_bump", &S::swing_knee_bump, "rad", "b: extra swing-knee flexion at mid-step", 0.0,
                kHalfPi)
          .count("degree", &S::degree, "", "M, Bezier degree of the virtual constraints", 3, 32);
  static const ParameterSchema<P> schema =
      ParameterSchema<P>("hzd walker")
          .real("target_speed", &P::target_speed, "m/s", "walking speed the trunk-lean solve aims at",
                kPositive, kInfinity)
          .include(&P::spec, spec)
          .real("omega", &P::omega, "rad/s", "PD gains K_P = omega^2 I (eq. (47))", kPositive, kInfinity)
          .real("zeta", &P::zeta, "", "PD gains K_D = 2 zeta omega I", kPositive, kInfinity)
          .flag("phase_guard", &P::phase_guard,
                "1: end the step at theta = theta- (eq. (20)); 0: at touchdown")
          .real("friction_coefficient", &P::friction_coefficient, "", "mu0 of the contact guards (Table 1)",
                kPositive, kInfinity)
          .real("start_momentum", &P::start_momentum, "", "L1- = start_momentum L1* at the start of a run",
                kPositive, kInfinity);
  return schema;
}

WalkerParameters walker_parameters(std::string_view robot) {
  const RobotTestGait r = robot_of(robot);
  WalkerParameters p;
  p.target_speed = r.target_speed;
  p.spec = r.spec;
  return p;
}

WalkerModel make_walker_model(std::string_view robot, const WalkerParameters& p) {
  walker_schema().check(p);
  WalkerModel m;
  m.robot = robot_of(robot);
  m.robot.target_speed = p.target_speed;
  m.robot.spec = p.spec;
  WalkerOptions options;
  options.gains = control::PdGains::second_order(4, p.omega, p.zeta);
  options.phase_guard = p.phase_guard;
  options.limits.friction_coefficient = p.friction_coefficient;
  m.design = design_test_gait(m.robot, options);
  if (!m.design.converged || !m.design.summary.closed_form.feasible)
    throw std::invalid_argument("hzd walker: no gait of the test family walks at " +
                                std::to_string(m.robot.target_speed) +
                                " m/s with trunk lean in [0, 0.6] rad");
  auto biped = std::make_shared<const multibody::FiveLinkBiped>(m.robot.params);
  m.walker = std::make_shared<const FiveLinkWalker>(biped, m.design.gait, options);
  control::PotentialOptions adaptive;
  adaptive.rule = control::QuadratureRule::kAdaptive;
  m.l1_star = *control::analyze_hzd_closed_form(m.walker->delta0(), m.walker->potential(adaptive)).l1_star;
  return m;
}

WalkerModel make_walker_model(std::string_view robot, const ParameterSet& parameters) {
  return make_walker_model(robot, walker_schema().pick(parameters, walker_parameters(robot)));
}

ModelInstance make_walker_instance(std::string_view robot, const WalkerParameters& parameters) {
  WalkerModel wm = make_walker_model(robot, parameters);
  // Just after an impact from L1⁻ = factor · L1* on the manifold.
  const Eigen::VectorXd pre =
      wm.walker->surface_state(wm.walker->gait().theta_minus, parameters.start_momentum * wm.l1_star);
  const auto& impact = wm.walker->system()->mode(0).guards.front();
  ModelInstance m;
  // The system's callbacks refer to the walker: share its ownership (aliasing constructor).
  m.system = std::shared_ptr<const hybrid::HybridSystem>(wm.walker, wm.walker->system().get());
  m.initial_mode = "stance";
  m.initial_state = impact.reset(0.0, pre);
  m.state_names = {"q0", "q1", "q2", "q3", "q4", "qd0", "qd1", "qd2", "qd3", "qd4"};
  return m;
}

}  // namespace stride::models::hzd
