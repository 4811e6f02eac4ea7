#pragma once
/// \file energy.hpp
/// Bauer2016's actuator model and specific energies: the electric power of a DC motor through its
/// transmission, p = c_stat u² + u q̇ (Sec. 2.2, eqs. (34), (35)), its positive part integrated over
/// a step (eq. (36), no recuperation), and the specific cost of transport c_T, the specific
/// positive and negative mechanical works, the specific impact loss and the specific static energy
/// (Sec. 4.1, eqs. (75)-(79)), all per weight and step length.
///
/// Quadrature (Bauer2016 Sec. 3.1): on sampled trajectories each panel [t_j, t_j+1] integrates the
/// linear interpolant of the power p; ∫max(p, 0) and ∫min(p, 0) interpolate the zero crossing
/// linearly (a trapezoid cut at the crossing), so the rule is exact for piecewise-linear p and
/// second order otherwise. Everything is templated on the scalar S (double, hybrid::Dual): the
/// results differentiate wherever no sample sits exactly on a zero crossing (and are C¹ there).
///
/// Relations the results obey exactly (same panels, linear interpolants A of c u² ≥ 0 and B of
/// u q̇): e_stat + e_mech⁺ − e_mech⁻ ≤ c_T ≤ e_stat + e_mech⁺, since max(A + B, 0) ≥ A + B and
/// max(A + B, 0) ≤ A + max(B, 0). c_T ≥ e_stat holds when no joint brakes (u q̇ ≥ 0), not in general:
/// a braking joint with |u q̇| > c u² draws no electric power but still heats its armature in this
/// model's e_stat.

#include <Eigen/Core>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "stride/hybrid/autodiff.hpp"

namespace stride::models::bauer {

/// The DC motor with cable-and-pulley transmission of Bauer2016 Sec. 2.2 reduced to one constant.
struct ActuatorModel {
  /// c_stat = R_A / (k_T i_T)² [W/(N m)²], Table 1 (MABEL's actuators).
  double c_stat = 1.81e-3;
  /// \throws std::invalid_argument unless c_stat is finite and ≥ 0.
  void validate() const;
};

/// Bauer2016 eq. (35): electric power p = c_stat u² + u q̇ [W] of a joint with torque u [N m] and
/// angular velocity q̇ [rad/s].
template <class S>
S electric_power(const S& u, const S& qd, double c_stat) {
  return c_stat * u * u + u * qd;
}

/// ∫_{t0}^{t1} max(p, 0) dt for p linear from p0 at t0 to p1 at t1 [J for W and s]: the trapezoid
/// ½(t1 − t0)(p0 + p1) when p0, p1 ≥ 0, 0 when both ≤ 0, and ½(t1 − t0) p_+²/(p_+ − p_−) across a
/// zero crossing (the triangle up to t* = t0 + (t1 − t0) p0/(p0 − p1)). Exact for linear p.
/// \throws std::invalid_argument if t1 < t0.
template <class S>
S positive_part_panel(const S& t0, const S& t1, const S& p0, const S& p1) {
  if (!(hybrid::value_of(t1) >= hybrid::value_of(t0)))
    throw std::invalid_argument(
        "positive_part_panel: expected t1 >= t0, got t0 = " + std::to_string(hybrid::value_of(t0)) +
        ", t1 = " + std::to_string(hybrid::value_of(t1)));
  const double a = hybrid::value_of(p0), b = hybrid::value_of(p1);
  const S h = t1 - t0;
  if (a >= 0.0 && b >= 0.0) return 0.5 * h * (p0 + p1);
  if (a <= 0.0 && b <= 0.0) return S(0.0);
  if (a > 0.0) return 0.5 * h * p0 * p0 / (p0 - p1);  // p0 > 0 > p1
  return 0.5 * h * p1 * p1 / (p1 - p0);               // p0 < 0 < p1
}

/// ∫_{t0}^{t1} min(p, 0) dt (≤ 0) for linear p: −positive_part_panel(t0, t1, −p0, −p1); the two
/// parts add up to the trapezoid ½(t1 − t0)(p0 + p1). \throws std::invalid_argument if t1 < t0.
template <class S>
S negative_part_panel(const S& t0, const S& t1, const S& p0, const S& p1) {
  return -positive_part_panel(t0, t1, S(-p0), S(-p1));
}

/// Bauer2016's specific energies of one step (eqs. (75)-(79)), dimensionless: energies divided
/// by weight m g and step length r_2x(θ⁻).
template <class S>
struct SpecificEnergies {
  S c_t;          ///< specific cost of transport, Σ_i ∫max(c u_i² + u_i q̇_i, 0) dt / (m g r_2x)  (75)
  S e_mech_plus;  ///< specific positive mechanical work, Σ_i ∫max(u_i q̇_i, 0) dt / (m g r_2x)   (76)
  S e_mech_minus;  ///< specific negative mechanical work, −Σ_i ∫min(u_i q̇_i, 0) dt / (m g r_2x) ≥ 0 (77)
  S e_imp;   ///< specific impact loss, −(E_kin(θ⁺) − E_kin(θ⁻)) / (m g r_2x)              (78)
  S e_stat;  ///< specific static energy, Σ_i ∫c u_i² dt / (m g r_2x)                    (79)
};

/// Bauer2016 eqs. (75)-(79) from samples of one step: times t (n ≥ 2, strictly increasing) [s],
/// joint torques u and joint velocities qd (4 × n, column j at t[j]) [N m, rad/s], the kinetic
/// energy just after the impact E_kin(θ⁺) (`kinetic_plus`) and just before it E_kin(θ⁻)
/// (`kinetic_minus`) [J], the step length r_2x(θ⁻) > 0 [m] and the weight m g > 0 [N]. The
/// electric energy is Σ_i ∫max(c u_i² + u_i q̇_i, 0) dt (eq. (36): no recuperation); integrals by
/// the panel rules above (∫c u² by the trapezoid on the samples of c u²).
/// \throws std::invalid_argument on sizes, non-increasing or non-finite times, a non-positive step
///   length or weight, or an invalid actuator model.
template <class S>
SpecificEnergies<S> specific_energies(const std::vector<S>& t, const Eigen::Matrix<S, 4, Eigen::Dynamic>& u,
                                      const Eigen::Matrix<S, 4, Eigen::Dynamic>& qd, const S& kinetic_plus,
                                      const S& kinetic_minus, const S& step_length, double weight,
                                      const ActuatorModel& actuator) {
  using hybrid::value_of;
  actuator.validate();
  const auto n = static_cast<Eigen::Index>(t.size());
  if (n < 2)
    throw std::invalid_argument("specific_energies: expected n >= 2 samples, got " + std::to_string(n));
  if (u.cols() != n || qd.cols() != n)
    throw std::invalid_argument("specific_energies: expected u and qd with " + std::to_string(n) +
                                " columns (one per time), got " + std::to_string(u.cols()) + " and " +
                                std::to_string(qd.cols()));
  for (Eigen::Index j = 0; j < n; ++j) {
    if (!std::isfinite(value_of(t[static_cast<std::size_t>(j)])))
      throw std::invalid_argument("specific_energies: expected finite times, got t[" + std::to_string(j) +
                                  "] = " + std::to_string(value_of(t[static_cast<std::size_t>(j)])));
    if (j > 0 && !(value_of(t[static_cast<std::size_t>(j)]) > value_of(t[static_cast<std::size_t>(j - 1)])))
      throw std::invalid_argument(
          "specific_energies: expected strictly increasing times, got t[" + std::to_string(j - 1) +
          "] = " + std::to_string(value_of(t[static_cast<std::size_t>(j - 1)])) + " >= t[" +
          std::to_string(j) + "] = " + std::to_string(value_of(t[static_cast<std::size_t>(j)])));
  }
  if (!(value_of(step_length) > 0.0) || !std::isfinite(value_of(step_length)))
    throw std::invalid_argument("specific_energies: expected a finite step length r2x > 0, got " +
                                std::to_string(value_of(step_length)));
  if (!(weight > 0.0) || !std::isfinite(weight))
    throw std::invalid_argument("specific_energies: expected a finite weight m g > 0, got " +
                                std::to_string(weight));
  const double c = actuator.c_stat;
  S electric = S(0.0), plus = S(0.0), minus = S(0.0), stat = S(0.0);
  for (Eigen::Index j = 0; j + 1 < n; ++j) {
    const S& t0 = t[static_cast<std::size_t>(j)];
    const S& t1 = t[static_cast<std::size_t>(j + 1)];
    for (int i = 0; i < 4; ++i) {
      const S m0 = u(i, j) * qd(i, j), m1 = u(i, j + 1) * qd(i, j + 1);
      const S s0 = c * u(i, j) * u(i, j), s1 = c * u(i, j + 1) * u(i, j + 1);
      electric += positive_part_panel(t0, t1, S(s0 + m0), S(s1 + m1));
      plus += positive_part_panel(t0, t1, m0, m1);
      minus += negative_part_panel(t0, t1, m0, m1);
      stat += 0.5 * (t1 - t0) * (s0 + s1);
    }
  }
  const S denominator = weight * step_length;
  SpecificEnergies<S> e;
  e.c_t = electric / denominator;
  e.e_mech_plus = plus / denominator;
  e.e_mech_minus = -minus / denominator;
  e.e_imp = (kinetic_minus - kinetic_plus) / denominator;
  e.e_stat = stat / denominator;
  return e;
}

}  // namespace stride::models::bauer
