#pragma once
/// \file rimless_wheel.hpp
/// The rimless wheel rolling down a slope (McGeer 1990; Coleman, Chatterjee & Ruina 1997):
/// a point mass on massless spokes, an inverted pendulum between impacts.

#include "stride/hybrid/hybrid_system.hpp"
#include "stride/models/parameters.hpp"

namespace stride::models {

/// Parameters (SI). θ is the stance spoke's angle from the vertical, positive forwards.
struct RimlessWheelParams {
  double gravity = 9.81;  ///< [m/s²]
  double length = 1.0;    ///< spoke length l [m]
  int spokes = 8;         ///< n; half the angle between spokes α = π/n
  double slope = 0.08;    ///< γ [rad], downhill
  /// rimless_wheel_schema().check(*this) and slope < π/n. \throws std::invalid_argument.
  void validate() const;
  [[nodiscard]] double half_angle() const;  ///< α = π/n
};

/// The fields of RimlessWheelParams (gravity, length, slope > 0; spokes in [3, 1000]).
const ParameterSchema<RimlessWheelParams>& rimless_wheel_schema();

/// Where a simulated run of the wheel starts (the registry model "classic.rimless_wheel").
struct RimlessWheelStart {
  double angular_velocity = 1.2;  ///< θ̇ just after an impact [rad/s], positive: rolling forwards
};

/// The field of RimlessWheelStart: angular_velocity.
const ParameterSchema<RimlessWheelStart>& rimless_wheel_start_schema();

/// The state just after an impact: the new stance spoke at θ = γ − α with θ̇ = angular_velocity.
hybrid::Vector rimless_wheel_start_state(const RimlessWheelParams& params, const RimlessWheelStart& start);

/// Mode "stance", state (θ, θ̇), θ̈ = (g/l) sin θ. Guards: "impact" when θ rises through γ + α
/// (the next spoke touches), reset θ⁺ = θ⁻ − 2α, θ̇⁺ = cos(2α) θ̇⁻ (angular momentum about the
/// new contact is conserved); "roll_back" when θ falls through γ − α (terminal: the wheel
/// stopped and rolls back). Analytic Jacobian, guard gradients and reset Jacobian.
hybrid::HybridSystem make_rimless_wheel(const RimlessWheelParams& params);

/// The closed-form step-to-step map of the pre-impact speed ω⁻ = θ̇⁻: energy conservation over
/// the stance from γ − α to γ + α gives ω⁻_{k+1}² = cos²(2α) ω⁻_k² + 4 (g/l) sin α sin γ.
double rimless_wheel_step(const RimlessWheelParams& params, double pre_impact_speed);
/// Its fixed point ω⁻* = sqrt(4 (g/l) sin α sin γ) / sin(2α).
double rimless_wheel_fixed_point(const RimlessWheelParams& params);
/// Its derivative at the fixed point, the Floquet multiplier: cos²(2α).
double rimless_wheel_multiplier(const RimlessWheelParams& params);
/// The analytic lower end of the basin along the pre-impact speed: the wheel gets over the top
/// after the impact iff its post-impact kinetic energy exceeds the rise from γ − α to the
/// vertical, cos²(2α) ω⁻² > 2 (g/l)(1 − cos(γ − α)); returns that ω⁻.
double rimless_wheel_basin_lower_speed(const RimlessWheelParams& params);

}  // namespace stride::models
