#pragma once
/// \file impact_chain.hpp
/// A chain of N impacting oscillators (a Newton's cradle with soft anchors): a large sparse
/// hybrid system with N − 1 impact guards, used to exercise the KLU sparse solver.

#include "stride/hybrid/hybrid_system.hpp"
#include "stride/models/parameters.hpp"

namespace stride::models {

/// Parameters of the impacting chain (SI units). Ball i (mass m) sits at rest position
/// i·spacing, tied to it by a spring k_anchor and a damper c; neighbours are coupled by a
/// spring k_coupling; when the gap between balls i and i+1 closes they collide with
/// restitution e (equal masses: momentum conserved, relative speed scaled by −e).
struct ImpactChainParams {
  int balls = 10;
  double mass = 1.0;        ///< [kg]
  double k_anchor = 1.0;    ///< [N/m]
  double k_coupling = 5.0;  ///< [N/m]
  double damping = 5.0;     ///< [N s/m]
  double restitution = 0.9;
  double gap = 0.1;         ///< rest distance between neighbouring surfaces [m]
  double kick = 20.0;       ///< initial velocity of ball 0 [m/s]
  double amplitude = 0.03;  ///< initial displacement amplitude u_i = A sin(1.7 i) [m]
  /// impact_chain_schema().check(*this) and |amplitude| < gap / 2. \throws std::invalid_argument.
  void validate() const;
};

/// The fields of ImpactChainParams with their bounds (balls in [2, 10^6], mass and gap > 0,
/// stiffnesses and damping >= 0, restitution in [0, 1]).
const ParameterSchema<ImpactChainParams>& impact_chain_schema();

/// One mode "chain", state [u_0, v_0, u_1, v_1, ...] (displacements and velocities,
/// interleaved so that ∂f/∂x is banded with half-bandwidth 3), analytic dense and sparse
/// Jacobians and sparsity pattern; guards "contact_i" on gap_i = gap + u_{i+1} − u_i falling.
hybrid::HybridSystem make_impact_chain(const ImpactChainParams& params);

hybrid::Vector impact_chain_initial_state(const ImpactChainParams& params);

/// Total mechanical energy (kinetic + anchor and coupling springs) [J].
double impact_chain_energy(const ImpactChainParams& params, hybrid::VecRef x);

/// The analytic energy lost in the impact of balls i and i + 1 of equal mass m with restitution e
/// at the pre-impact state x⁻: m(1 − e²)/4 (v_i⁻ − v_{i+1}⁻)² [J]. Guard i of mode "chain" is
/// contact_i, so an event's guard index is the contact i.
double impact_chain_impact_loss(const ImpactChainParams& params, hybrid::VecRef x_minus, int contact);

}  // namespace stride::models
