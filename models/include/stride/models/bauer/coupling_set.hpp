#pragma once
/// \file coupling_set.hpp
/// A combination of Bauer2016's passive joint forces on the 5-link biped: any set of elementary
/// elastic couplings (Sec. 2.1.3, elastic_coupling.hpp), the switchable stance-knee spring lt_ls♯
/// with a clutch (Sec. 4.2, Table 3) and viscous joint damping d_J (Sec. 4.3, Table 1), in
/// Bauer2016's coordinates q_B and, through `tree_coupling_force`, as a
/// `control::GeneralizedForce` on the tree coordinates of `multibody::FiveLinkBiped`.

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "stride/models/bauer/elastic_coupling.hpp"
#include "stride/models/control/generalized_force.hpp"

namespace stride::models::bauer {

/// The switchable elastic coupling of thigh and shank lt_ls♯ (Bauer2016 Sec. 4.2, Table 3: linear,
/// k = 374 N m/rad): a power-law spring (eq. (25)) on the STANCE knee q3 only. The clutch closes
/// at touchdown with the spring relaxed, so the resting angle is the stance knee angle at the
/// step start, q3(θ⁺); it opens at take-off and the spring's energy is lost then.
struct ClutchCoupling {
  double stiffness = 0;  ///< k [N m / rad^ν], ≥ 0
  double exponent = 1;   ///< ν > 0
  /// \throws std::invalid_argument naming the field (non-finite, k < 0, ν ≤ 0).
  void validate() const;
};

/// Any combination of couplings at once, the clutch spring and joint damping. τ_p in Bauer
/// coordinates is the sum of every coupling's eq. (26) torque, the clutch's T_ec(q3) e3 and
/// −d_J q̇_J on the four joints (q5 component always 0).
struct CouplingSet {
  std::vector<CouplingParameters> couplings;  ///< may repeat a topology (the torques add)
  std::optional<ClutchCoupling> clutch;       ///< lt_ls♯ on the stance knee
  double joint_damping = 0;                   ///< d_J [N m s/rad] ≥ 0 (Table 1: 8), τ = −d_J q̇_J

  /// \throws std::invalid_argument naming the entry and field.
  void validate() const;
  /// No spring, no clutch and no damping (every torque is 0).
  [[nodiscard]] bool empty() const;

  /// τ_p(q_B, q̇_B) [N m]: all springs, the clutch with resting angle `clutch_rest` [rad] (its
  /// q3(θ⁺)), and −d_J q̇_J. The set must be valid (`validate()`; `tree_coupling_force` checks).
  template <class S>
  BauerVector<S> torque(const BauerVector<S>& q_bauer, const BauerVector<S>& qd_bauer,
                        double clutch_rest) const {
    BauerVector<S> tau = spring_torque(q_bauer, clutch_rest);
    if (joint_damping != 0.0)
      for (int j = 0; j < 4; ++j) tau(j) -= joint_damping * qd_bauer(j);
    return tau;
  }

  /// The conservative part of `torque` (springs and clutch, no damping) [N m].
  template <class S>
  BauerVector<S> spring_torque(const BauerVector<S>& q_bauer, double clutch_rest) const {
    BauerVector<S> tau;
    for (int j = 0; j < 5; ++j) tau(j) = S(0.0);
    for (const CouplingParameters& p : couplings) tau += coupling_torque(p, q_bauer);
    if (clutch) tau(2) += power_law_torque(q_bauer(2), clutch_rest, clutch->stiffness, clutch->exponent);
    return tau;
  }

  /// Energy stored by the springs and the clutch spring [J]; spring_torque = −∇ of it.
  [[nodiscard]] double stored_energy(const Eigen::Matrix<double, 5, 1>& q_bauer, double clutch_rest) const;

  /// One line, e.g. "ls_ls k=2250 ν=1 i=0.364"; entries joined by "; " (the clutch as
  /// "lt_ls♯ k=374 ν=1", damping as "d_J=8"); "none" for an empty set.
  [[nodiscard]] std::string describe() const;
};

/// The same force as a `control::GeneralizedForce` on the FiveLinkBiped's TREE coordinates
/// (5): with q_tree = H q_B + o (`FiveLinkBiped::bauer_to_tree_matrix()`, `_offset()`),
/// q_B = H⁻¹(q_tree − o), q̇_B = H⁻¹ q̇_tree and, by virtual work, τ_tree = H⁻ᵀ τ_B. Evaluated in
/// double and AD; `stored_energy(q_tree)` is the springs' energy.
///
/// The clutch's resting angle is the fixed `clutch_rest` [rad]: on a periodic orbit pass the
/// orbit's stance knee angle q3(θ⁺); off the orbit (a perturbed step starts at another q3) this is
/// an approximation — the exact model resets the rest angle to each step's q3(θ⁺), a discrete
/// state that a GeneralizedForce cannot hold.
/// \throws std::invalid_argument if the set is invalid or clutch_rest is not finite.
std::shared_ptr<const control::GeneralizedForce> tree_coupling_force(const CouplingSet& set,
                                                                     double clutch_rest = 0);

}  // namespace stride::models::bauer
