#pragma once
/// \file farrell_instance.hpp
/// The registry model "rabbit.farrell" (registry.cpp): RABBIT with massless feet and an ankle
/// spring (rabbit_model.hpp) under Farrell's time-scaling control (rabbit_walker.hpp) on the
/// hand-built seed motion of gait_design.hpp (`seed_parameters`; the optimized motions come from
/// the Farrell study, studies/farrell_study.hpp), started on its zero-dynamics surface at s = 0
/// with ζ(0) = zeta_scale · ζ*(0) (eq. (26)) and the stance hip offset by `perturbation`.
/// States: q1…q5, q̇1…q̇5, s, ṡ (Farrell coordinates, rabbit_model.hpp).
#include "stride/models/parameters.hpp"
#include "stride/models/registry.hpp"

namespace stride::models::rabbit {

/// Parameters of "rabbit.farrell". SI units.
struct FarrellWalkerParams {
  double stiffness = 0.0;     ///< K [N m/rad] (eq. (2))
  double offset = 3.3;        ///< q0 [rad]
  double speed = 1.25;        ///< the seed motion's design speed [m/s]
  double zeta_scale = 1.0;    ///< ζ(0)/ζ*(0) of the start (1: on the periodic orbit)
  double perturbation = 0.0;  ///< offset of q1 from the reference at the start [rad]
};

/// The schema of FarrellWalkerParams (owner "rabbit.farrell").
const ParameterSchema<FarrellWalkerParams>& farrell_walker_schema();

/// Builds the closed loop. \throws std::invalid_argument when the seed motion has no periodic
/// orbit with this spring (the reason from zero_dynamics.hpp).
ModelInstance make_farrell_walker_instance(const FarrellWalkerParams& params);

}  // namespace stride::models::rabbit
