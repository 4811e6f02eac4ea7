#include "stride/models/hzd/walker_model.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace stride::models::hzd {

namespace {

double entry(const ParameterSet& p, const char* key) {
  const auto it = p.find(key);
  if (it == p.end()) throw std::invalid_argument(std::string("hzd walker: missing parameter '") + key + "'");
  return it->second;
}

RobotTestGait robot_of(std::string_view robot) {
  if (robot == "bauer") return bauer_test_gait();
  if (robot == "rabbit") return rabbit_test_gait();
  throw std::invalid_argument("hzd walker: unknown robot '" + std::string(robot) +
                              "' (known: bauer, rabbit)");
}

}  // namespace

WalkerModel make_walker_model(std::string_view robot, const ParameterSet& p) {
  WalkerModel m;
  m.robot = robot_of(robot);
  m.robot.target_speed = entry(p, "target_speed");
  m.robot.spec.half_step_angle = entry(p, "half_step_angle");
  m.robot.spec.knee_flexion = entry(p, "knee_flexion");
  m.robot.spec.swing_knee_bump = entry(p, "swing_knee_bump");
  const double degree = entry(p, "degree");
  if (degree != std::round(degree) || degree < 3 || degree > 32)
    throw std::invalid_argument("hzd walker: degree must be an integer in [3, 32], got " +
                                std::to_string(degree));
  m.robot.spec.degree = static_cast<int>(degree);
  WalkerOptions options;
  options.gains = control::PdGains::second_order(4, entry(p, "omega"), entry(p, "zeta"));
  options.phase_guard = entry(p, "phase_guard") != 0.0;
  options.limits.friction_coefficient = entry(p, "friction_coefficient");
  if (!(options.limits.friction_coefficient > 0.0))
    throw std::invalid_argument("hzd walker: friction_coefficient must be positive");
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

ModelInfo walker_model_info(std::string_view robot) {
  const RobotTestGait r = robot_of(robot);
  ModelInfo info;
  info.name = "hzd." + std::string(robot);
  info.description =
      std::string(robot == "bauer" ? "Bauer2016 5-link biped (80 kg, 1.80 m)" : "RABBIT 5-link biped") +
      " under IO-linearizing HZD control on its test gait (states: q0..q4, qd0..qd4)";
  const WalkerOptions w;
  info.defaults = {{"target_speed", r.target_speed},
                   {"half_step_angle", r.spec.half_step_angle},
                   {"knee_flexion", r.spec.knee_flexion},
                   {"swing_knee_bump", r.spec.swing_knee_bump},
                   {"degree", r.spec.degree},
                   {"omega", 20.0},
                   {"zeta", 1.0},
                   {"phase_guard", 0.0},
                   {"friction_coefficient", w.limits.friction_coefficient},
                   {"start_momentum", 1.0}};
  const std::string name(robot);
  info.make = [name](const ParameterSet& p) {
    WalkerModel wm = make_walker_model(name, p);
    const double factor = entry(p, "start_momentum");
    if (!(factor > 0.0)) throw std::invalid_argument("hzd walker: start_momentum must be positive");
    // Just after an impact from L1⁻ = factor · L1* on the manifold.
    const Eigen::VectorXd pre = wm.walker->surface_state(wm.walker->gait().theta_minus, factor * wm.l1_star);
    const auto& impact = wm.walker->system()->mode(0).guards.front();
    ModelInstance m;
    // The system's callbacks refer to the walker: share its ownership (aliasing constructor).
    m.system = std::shared_ptr<const hybrid::HybridSystem>(wm.walker, wm.walker->system().get());
    m.initial_mode = "stance";
    m.initial_state = impact.reset(0.0, pre);
    m.state_names = {"q0", "q1", "q2", "q3", "q4", "qd0", "qd1", "qd2", "qd3", "qd4"};
    return m;
  };
  return info;
}

}  // namespace stride::models::hzd
