#pragma once
/// \file elastic_coupling.hpp
/// The six elementary elastic couplings of Bauer2016 Sec. 2.1.3 (Fig. 2): a piecewise power-law
/// torque T_ec(φ) (eq. (25)) on a relative angle φ that is linear in the configuration, and its
/// joint torque T = T_ec(φ) ∇_q φ (eq. (26)), in Bauer2016's coordinates
/// q_B = [q1 stance hip, q2 swing hip, q3 stance knee, q4 swing knee, q5 trunk] (see
/// `multibody::FiveLinkBiped::bauer_to_tree_matrix()`: all angles counter-clockwise, q_B = 0
/// upright, q1/q2 each thigh from the downward extension of the trunk, q3/q4 each shank from its
/// thigh, q3, q4 ≤ 0 flexed; the robot walks towards +x).
///
/// Angle convention of the couplings (ours, fixed by Table 3's resting angles). The paper writes
/// the hip springs' angles as φ_t_lt,k = q_k (eq. (27)) and φ_t_ls,k = q_k + i q_{k+2} (eq. (28)),
/// but its resting angles 3.49 rad (t_lt) and 3.06 rad (t_ls) are near π: the hip angles of these
/// springs are measured counter-clockwise FROM THE TRUNK AXIS (hip → head) TO THE THIGH AXIS
/// (hip → knee), which is π + q_k in our q_B. All other angles are the paper's:
///
///              head            +y
///               |               ^
///               |  trunk axis   |
///               |  (hip→head)   +--> +x (walking direction)
///              hip
///               |\     thigh axis (hip → knee): q_k ccw from the downward trunk line;
///               | \    φ_t_lt,k = π + q_k ccw from the trunk axis (round the back to the thigh)
///               |q_k\  (drawn: q_k > 0, the knee ahead of the hip)
///               ¦   knee
///               ¦   /
///                  /   shank (knee → foot): q_{k+2} ccw from the thigh axis, ≤ 0 when flexed
///               foot   (drawn flexed: the foot behind the knee); φ_lt_ls,k = q_{k+2}
///
///   t_lt     2 springs  φ_k = π + q_k                          (k = 1, 2)        eq. (27)
///   t_ls     2 springs  φ_k = π + q_k + i q_{k+2}                                eq. (28)
///   lt_ls    2 springs  φ_k = q_{k+2}                                            eq. (29)
///   lt_lt    1 spring   φ = q2 − q1,                 φ0 = 0                      eq. (30)
///   ls_ls    1 spring   φ = q2 + i q4 − (q1 + i q3), φ0 = 0                      eq. (31)
///   lt1_ls2  2 springs  φ_a = q2 + i q4 − q1,  φ_b = q1 + i q3 − q2 (same φ0)    eq. (32)
///
/// Table 3's resting angles read in this convention: t_lt 3.49 rad = π + 0.348, the thigh
/// 0.348 rad (20°) ahead of the downward trunk line (hip flexed, as in walking); t_ls
/// 3.06 rad = π − 0.082 with i = 0.800; lt_ls −0.475 rad = the knee flexed 27.2°.
///
/// Notes on the paper's text: Sec. 2.1.3 names the shank of lt1_ls2 "lt2" and both of its angles
/// "φ_lt1_ls2" (the second is the thigh of leg 2 against the shank of leg 1); Table 3's columns
/// are shifted in the t_ls and ls_ls rows (there the "c̄_T" column holds the ratio i). Eqs.
/// (82)-(84) agree with the angles above: `coupling_torque` reproduces them for ν = 1 (tested),
/// including (84)'s third and fourth rows, which only look asymmetric — they are images of each
/// other under the leg swap, because both lt1_ls2 springs have the same resting angle.

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>

#include "stride/hybrid/autodiff.hpp"

namespace stride::models::bauer {

/// Configuration in Bauer2016's coordinates q_B (or its velocity) of scalar S.
template <class S>
using BauerVector = Eigen::Matrix<S, 5, 1>;

/// The six elementary couplings (Bauer2016 Fig. 2): within each leg (t_lt, t_ls, lt_ls; two
/// identical springs, one per leg) and between the legs (lt_lt, ls_ls one spring; lt1_ls2 two).
enum class Coupling { kTrunkThigh, kTrunkShank, kThighShank, kThighThigh, kShankShank, kThighShankCross };

/// The paper's name: "t_lt", "t_ls", "lt_ls", "lt_lt", "ls_ls", "lt1_ls2".
std::string_view coupling_name(Coupling c);
/// The coupling of a name (exactly as `coupling_name` spells it).
/// \throws std::invalid_argument naming the six accepted names.
Coupling parse_coupling(std::string_view name);
/// True for the couplings whose relative angle carries a knee transmission ratio i (t_ls,
/// ls_ls, lt1_ls2).
bool coupling_has_ratio(Coupling c);
/// True for the couplings with a free resting angle (t_lt, t_ls, lt_ls, lt1_ls2); lt_lt and ls_ls
/// have φ0 = 0 by definition (eqs. (30), (31)).
bool coupling_has_resting_angle(Coupling c);

/// One elementary coupling's parameters β (Bauer2016 eqs. (27)-(32)).
struct CouplingParameters {
  Coupling topology = Coupling::kShankShank;
  double stiffness = 0;      ///< k [N m / rad^ν], ≥ 0
  double exponent = 1;       ///< ν > 0 (eq. (25)); 1 is a linear spring
  double resting_angle = 0;  ///< φ0 [rad] in the convention of the file comment; 0 for lt_lt, ls_ls
  double ratio = 1;          ///< transmission i (t_ls, ls_ls, lt1_ls2; ignored otherwise), ≥ 0

  /// \throws std::invalid_argument naming the field: non-finite values, k < 0, ν ≤ 0, a nonzero
  ///   φ0 for lt_lt or ls_ls, i < 0 where i is used.
  void validate() const;
};

/// One spring's relative angle, linear in q_B: φ = gradient·q_B + offset.
struct RelativeAngle {
  Eigen::Matrix<double, 5, 1> gradient = Eigen::Matrix<double, 5, 1>::Zero();  ///< ∇_q φ (q5 entry 0)
  double offset = 0;                                                           ///< [rad]: π or 0
};

/// The relative angles of one coupling: `count` (1 or 2) springs, `angle[0..count)`.
struct RelativeAngles {
  int count = 0;
  std::array<RelativeAngle, 2> angle{};
};

/// The springs of a coupling and their angles (table in the file comment); uses p.ratio where
/// the topology has one. \throws std::invalid_argument if p is invalid.
RelativeAngles relative_angles(const CouplingParameters& p);

/// φ = ∇φ·q_B + offset for scalar S.
template <class S>
S relative_angle(const RelativeAngle& a, const BauerVector<S>& q_bauer) {
  S phi = S(a.offset);
  for (int j = 0; j < 5; ++j)
    if (a.gradient(j) != 0.0) phi += a.gradient(j) * q_bauer(j);
  return phi;
}

/// Bauer2016 eq. (25): T_ec = −k (φ − φ0)^ν for φ ≥ φ0 and k (φ0 − φ)^ν below, i.e.
/// −k sign(φ − φ0)|φ − φ0|^ν [N m], odd in φ − φ0, 0 at φ = φ0.
///
/// Derivative dT/dφ = −kν|φ − φ0|^(ν−1): exact everywhere for ν = 1 (−k, also at φ0) and for
/// ν > 1 (0 at φ0). For ν < 1 it is infinite at φ0. Convention (the same as
/// `control::signed_power`): where |φ − φ0| < DBL_MIN (φ0 itself or a subnormal distance, where
/// the slope may overflow) and ν ≠ 1, the value is exact and the returned derivative is ZERO, so
/// no ∞ or NaN enters a Jacobian; derivative-based callers should use ν ≥ 1 there.
/// \throws std::invalid_argument unless k ≥ 0 and ν > 0 are finite.
template <class S>
S power_law_torque(const S& phi, double phi0, double k, double nu) {
  using std::abs;
  using std::pow;
  if (!(std::isfinite(k) && k >= 0.0) || !(std::isfinite(nu) && nu > 0.0) || !std::isfinite(phi0))
    throw std::invalid_argument(
        "power_law_torque: expected finite k >= 0, nu > 0 and phi0, got k = " + std::to_string(k) +
        ", nu = " + std::to_string(nu) + ", phi0 = " + std::to_string(phi0));
  const S d = phi - phi0;
  if (nu == 1.0) return -k * d;
  const double dv = hybrid::value_of(d);
  if (std::abs(dv) < std::numeric_limits<double>::min())
    return S(-k * std::copysign(std::pow(std::abs(dv), nu), dv));  // a constant: zero derivative
  const S magnitude = k * pow(abs(d), nu);
  if (dv > 0.0) return -magnitude;
  return magnitude;
}

/// Energy stored by one spring of eq. (25): V = k|φ − φ0|^(ν+1)/(ν+1) [J], so T_ec = −dV/dφ.
/// \throws std::invalid_argument as `power_law_torque`.
template <class S>
S power_law_energy(const S& phi, double phi0, double k, double nu) {
  using std::abs;
  using std::pow;
  if (!(std::isfinite(k) && k >= 0.0) || !(std::isfinite(nu) && nu > 0.0) || !std::isfinite(phi0))
    throw std::invalid_argument(
        "power_law_energy: expected finite k >= 0, nu > 0 and phi0, got k = " + std::to_string(k) +
        ", nu = " + std::to_string(nu) + ", phi0 = " + std::to_string(phi0));
  const S d = phi - phi0;
  if (nu == 1.0) return 0.5 * k * d * d;
  return k * pow(abs(d), nu + 1.0) / (nu + 1.0);
}

/// Bauer2016 eq. (26): the joint torque T = Σ_springs T_ec(φ) ∇_q φ of one coupling [N m], a
/// 5-vector in Bauer coordinates (q5 component 0). \throws std::invalid_argument if p is invalid.
template <class S>
BauerVector<S> coupling_torque(const CouplingParameters& p, const BauerVector<S>& q_bauer) {
  const RelativeAngles springs = relative_angles(p);
  BauerVector<S> tau;
  for (int j = 0; j < 5; ++j) tau(j) = S(0.0);
  for (int s = 0; s < springs.count; ++s) {
    const RelativeAngle& a = springs.angle[static_cast<std::size_t>(s)];
    const S t = power_law_torque(relative_angle(a, q_bauer), p.resting_angle, p.stiffness, p.exponent);
    for (int j = 0; j < 5; ++j)
      if (a.gradient(j) != 0.0) tau(j) += a.gradient(j) * t;
  }
  return tau;
}

/// Energy stored by one coupling: Σ_springs k|φ − φ0|^(ν+1)/(ν+1) [J]; coupling_torque is
/// −∇_q of it. \throws std::invalid_argument if p is invalid.
template <class S>
S coupling_energy(const CouplingParameters& p, const BauerVector<S>& q_bauer) {
  const RelativeAngles springs = relative_angles(p);
  S e = S(0.0);
  for (int s = 0; s < springs.count; ++s)
    e += power_law_energy(relative_angle(springs.angle[static_cast<std::size_t>(s)], q_bauer),
                          p.resting_angle, p.stiffness, p.exponent);
  return e;
}

}  // namespace stride::models::bauer
