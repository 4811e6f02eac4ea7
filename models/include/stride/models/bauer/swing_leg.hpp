#pragma once
/// \file swing_leg.hpp
/// Bauer2016's swing-leg model (Sec. 4.1, Fig. 11, eq. (81)): the swing leg (thigh and shank of
/// `multibody::FiveLinkBipedParams`) frozen at a knee angle and treated as one rigid physical
/// pendulum about the hip, and its small-oscillation eigenfrequency with an optional hip stiffness
///   f_SM0 = 1/(2π) √((m_l g r_l + k_l,l) / (J_l + m_l r_l²)).
///
/// Geometry (Bauer convention): the thigh axis points from the hip to the knee, its centre of mass
/// at r_lt from the hip; the shank axis (knee → foot) is the thigh axis turned counter-clockwise by
/// the knee angle q4 (≤ 0 flexed), its centre of mass at r_ls from the knee (Fig. 4, our reading in
/// five_link_biped.hpp). SI units.

#include <Eigen/Core>

#include "stride/models/multibody/five_link_biped.hpp"

namespace stride::models::bauer {

/// A rigid physical pendulum hinged at the hip.
struct SwingLegPendulum {
  double mass = 0;          ///< m_l [kg]
  double com_distance = 0;  ///< r_l, hip to the leg's centre of mass [m]
  double inertia = 0;       ///< J_l about the leg's centre of mass [kg m²]
};

/// The swing leg at knee angle `knee_angle` [rad] as one rigid body: m_l = m_lt + m_ls, r_l = |c|
/// with c = (m_lt r_lt e_t + m_ls (ℓ_lt e_t + r_ls e_s)) / m_l (e_t, e_s unit thigh and shank axes),
/// J_l = Σ (J_b + m_b |c_b − c|²) (parallel-axis theorem). Any finite knee angle is accepted
/// (hyperextension included). \throws std::invalid_argument on invalid params or a non-finite angle.
SwingLegPendulum swing_leg_pendulum(const multibody::FiveLinkBipedParams& params, double knee_angle);

/// Bauer2016 Sec. 4.1: "the values of the swing leg ... averaged during one step": the weighted
/// means of m_l, r_l and J_l of `swing_leg_pendulum` at the given knee angles, with non-negative
/// weights (e.g. the time weights of the samples over a step; normalised here).
/// \throws std::invalid_argument on empty or differently sized inputs, negative or non-finite
///   weights, weights summing to zero, or non-finite angles.
SwingLegPendulum average_swing_leg(const multibody::FiveLinkBipedParams& params,
                                   const Eigen::VectorXd& knee_angles, const Eigen::VectorXd& weights);

/// Bauer2016 eq. (81): f_SM0 = 1/(2π) √((m_l g r_l + k_l,l) / (J_l + m_l r_l²)) [Hz], the
/// pendulum linearised about its lower rest position, with a hip stiffness k_l,l [N m/rad] ≥ 0
/// (0: no elastic coupling). \throws std::invalid_argument on non-finite or negative mass, r_l,
///   J_l, gravity or stiffness, or a zero inertia about the hip or zero restoring stiffness.
double swing_leg_eigenfrequency(const SwingLegPendulum& leg, double gravity, double hip_stiffness);

}  // namespace stride::models::bauer
