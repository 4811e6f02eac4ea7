#pragma once
/// \file walker_model.hpp
/// The closed-loop 5-link walkers with their shipped test gaits as registry models
/// ("hzd.bauer", "hzd.rabbit"), so that scenario files, `stride simulate` and `stride report`
/// can build them from a name and a table of numbers.
///
/// Parameters (SI units, angles in rad): target_speed, half_step_angle, knee_flexion,
/// swing_knee_bump, degree (the test-gait family and its lean solve, test_gait.hpp), omega and
/// zeta (PD gains K_P = ω² I, K_D = 2ζω I), phase_guard (1: end the step at θ = θ⁻, Bauer2016
/// eq. (20); 0: at the physical swing-foot touchdown), friction_coefficient (μ0 of the contact
/// guards) and start_momentum (the run starts just after an impact from L1⁻ = start_momentum ·
/// L1*, on the zero-dynamics manifold; 1 starts on the periodic orbit).

#include <memory>
#include <string>
#include <string_view>

#include "stride/models/hzd/test_gait.hpp"
#include "stride/models/registry.hpp"

namespace stride::models::hzd {

/// A walker built from registry parameters, with its gait design.
struct WalkerModel {
  RobotTestGait robot;  ///< robot, spec and target speed as given by the parameters
  TestGaitDesign design;
  std::shared_ptr<const FiveLinkWalker> walker;
  double l1_star = 0.0;  ///< closed-form fixed point (adaptive quadrature) [kg m²/s]
};

/// Builds the walker of `robot` ("bauer" or "rabbit") from a full parameter table.
/// \throws std::invalid_argument for an unknown robot, a missing parameter, invalid values, or a
///   gait whose lean solve finds no feasible orbit (with the reason).
WalkerModel make_walker_model(std::string_view robot, const ParameterSet& parameters);

/// The registry entry "hzd.<robot>".
ModelInfo walker_model_info(std::string_view robot);

}  // namespace stride::models::hzd
