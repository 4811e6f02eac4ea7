#pragma once
/// \file walker_model.hpp
/// The closed-loop 5-link walkers with their shipped test gaits as registry models
/// ("hzd.bauer", "hzd.rabbit"; the entries are in registry.cpp), so that scenario files,
/// `stride simulate` and `stride report` can build them from a name and a table of numbers.
///
/// Parameters (WalkerParameters, walker_schema(); SI units, angles in rad): target_speed,
/// half_step_angle, knee_flexion, swing_knee_bump, degree (the test-gait family and its lean
/// solve, test_gait.hpp), omega and zeta (PD gains K_P = ω² I, K_D = 2ζω I), phase_guard (1: end
/// the step at θ = θ⁻, Bauer2016 eq. (20); 0: at the physical swing-foot touchdown),
/// friction_coefficient (μ0 of the contact guards) and start_momentum (the run starts just after
/// an impact from L1⁻ = start_momentum · L1*, on the zero-dynamics manifold; 1 starts on the
/// periodic orbit).

#include <memory>
#include <string>
#include <string_view>

#include "stride/models/hzd/test_gait.hpp"
#include "stride/models/parameters.hpp"
#include "stride/models/registry.hpp"

namespace stride::models::hzd {

/// The registry parameters of a walker. The defaults are Bauer's shipped test gait and the
/// WalkerOptions defaults; walker_parameters(robot) gives each robot's.
struct WalkerParameters {
  double target_speed = bauer_test_gait().target_speed;  ///< [m/s], of the lean solve
  /// half_step_angle β, knee_flexion κ, swing_knee_bump b, degree M; trunk_lean is where the
  /// lean solve starts (not a parameter).
  TestGaitSpec spec = bauer_test_gait().spec;
  double omega = 20.0;                             ///< ω [rad/s] of the PD gains K_P = ω² I
  double zeta = 1.0;                               ///< ζ of K_D = 2ζω I (WalkerOptions: ω = 20, ζ = 1)
  bool phase_guard = WalkerOptions{}.phase_guard;  ///< end the step at θ = θ⁻ (eq. (20))
  double friction_coefficient = multibody::ContactLimits{}.friction_coefficient;  ///< μ0
  double start_momentum = 1.0;  ///< L1⁻ = start_momentum · L1* at the start of a run
};

/// The fields of WalkerParameters with their bounds (angles in (0, π/2], degree in [3, 32],
/// speeds, gains, μ0 and start_momentum > 0).
const ParameterSchema<WalkerParameters>& walker_schema();

/// The shipped test gait of `robot` ("bauer" or "rabbit") as parameters.
/// \throws std::invalid_argument for an unknown robot.
WalkerParameters walker_parameters(std::string_view robot);

/// A walker built from registry parameters, with its gait design.
struct WalkerModel {
  RobotTestGait robot;  ///< robot, spec and target speed as given by the parameters
  TestGaitDesign design;
  std::shared_ptr<const FiveLinkWalker> walker;
  double l1_star = 0.0;  ///< closed-form fixed point (adaptive quadrature) [kg m²/s]
};

/// Builds the walker of `robot` ("bauer" or "rabbit") from `parameters`.
/// \throws std::invalid_argument for an unknown robot, invalid values, or a gait whose lean
///   solve finds no feasible orbit (with the reason).
WalkerModel make_walker_model(std::string_view robot, const WalkerParameters& parameters);

/// make_walker_model with the fields of a parameter table (missing ones: the robot's defaults,
/// other keys ignored). \throws std::invalid_argument as above, or for values out of bounds.
WalkerModel make_walker_model(std::string_view robot, const ParameterSet& parameters);

/// "hzd.<robot>": the walker of make_walker_model, starting in "stance" just after an impact
/// from L1⁻ = start_momentum · L1* on the zero-dynamics manifold (states q0..q4, qd0..qd4).
ModelInstance make_walker_instance(std::string_view robot, const WalkerParameters& parameters);

}  // namespace stride::models::hzd
