#pragma once
/// \file slip_params.hpp
/// Parameters of the bipedal SLIP and V-SLIP walkers (Visser, Stramigioli & Carloni,
/// "Bipedal locomotion using variable stiffness actuation", Table I).

#include <numbers>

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

  /// \throws std::invalid_argument with a message naming the offending parameter: masses,
  ///   lengths, stiffness and gravity must be positive, 0 < L_e < L0, 0 < α0 < π/2,
  ///   0 <= k_min <= k0 <= k_max, gains positive.
  void validate() const;
};

}  // namespace stride::models::slip
