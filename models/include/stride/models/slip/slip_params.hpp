#pragma once
/// \file slip_params.hpp
/// Parameters of the bipedal SLIP and V-SLIP walkers (Visser, Stramigioli & Carloni,
/// "Bipedal locomotion using variable stiffness actuation", Table I).

#include <numbers>

#include "stride/models/parameters.hpp"

namespace stride::models::slip {

/// Parameters of the bipedal (V-)SLIP model, SI units; the defaults are Visser et al. Table I.
/// The passive SLIP (Sec. II) uses the mechanical parameters only; the controlled V-SLIP
/// (Sec. III) also uses the transition margin, the stiffness bounds and the gains.
struct SlipParams {
  double hip_mass = 15.0;                                 ///< m_h [kg]
  double rest_length = 1.0;                               ///< L0 [m]
  double transition_margin = 0.01;                        ///< L_e [m], band of eq. (9)
  double attack_angle = 62.5 * std::numbers::pi / 180.0;  ///< α0 [rad], touchdown angle, eq. (1)
  double stiffness = 2000.0;                              ///< k0 [N/m], nominal leg stiffness
  double stiffness_min = 0.0;                             ///< lower bound on k0 + u_i [N/m] (eq. (6))
  double stiffness_max = 10000.0;                         ///< upper bound on k0 + u_i [N/m]
  double kappa_p = 350.0;                                 ///< κ_p [1/s²], eqs. (8)–(10)
  double kappa_d = 40.0;                                  ///< κ_d [1/s], eqs. (8)–(10)
  double kappa_v = 15.0;                                  ///< κ_v [1/s], eq. (10)
  double gravity = 9.81;                                  ///< g0 [m/s²]

  /// \throws std::invalid_argument with a message naming the offending parameter: the bounds of
  ///   slip_params_schema() (masses, lengths, stiffness, gains and gravity positive, k_min >= 0,
  ///   0 < α0 <= π/2), then L_e < L0, α0 < π/2 and k_min <= k0 <= k_max.
  void validate() const;
};

/// The mechanical fields of SlipParams, the only ones of the passive SLIP (Sec. II): hip_mass,
/// rest_length, attack_angle, stiffness, gravity.
const ParameterSchema<SlipParams>& slip_mechanics_schema();

/// The controller fields of SlipParams (V-SLIP, Sec. III): transition_margin, stiffness_min,
/// stiffness_max, kappa_p, kappa_d, kappa_v.
const ParameterSchema<SlipParams>& slip_control_schema();

/// Every field of SlipParams: slip_mechanics_schema() then slip_control_schema().
const ParameterSchema<SlipParams>& slip_params_schema();

}  // namespace stride::models::slip
