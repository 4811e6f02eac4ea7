#pragma once
/// \file zero_dynamics.hpp
/// The closed form of Farrell Sec. IV on a reference motion q^d(s) and the step profile it
/// implies with perfect tracking (Sec. III).
///
/// On the reference, σ_A = I(s) ṡ with I(s) = d5(q^d(s)) dq^d/ds (eq. (18a)); ζ = ½ σ_A² obeys
/// ζ(s) = ζ(0) − V(s) with V(s) = ∫_0^s I(ξ) (K (q_a(ξ) − q0) − m g x_g(ξ)) dξ (eqs. (20)-(21),
/// x_A = 0). The impact multiplies σ_A by δ (eq. (23)), so the fixed point of
/// ζ_{k+1}(0) = δ² (ζ_k(0) − V(1)) (eq. (25)) is ζ*(0) = −δ² V(1)/(1 − δ²) (eq. (26)), and
/// ṡ*(0) = sqrt(−2 V(1)/(α² I(1)² − I(0)²)) (eq. (27)). On the orbit, per sample s:
/// ζ = ζ*(0) − V(s), σ_A = +sqrt(2ζ) (forward walking), ṡ = σ_A/I, ṡ² = 2ζ/I²,
/// s̈ = −(d5 q^d'' ṡ² + L)/(d5 q^d') (eq. (16), ψ = 0), q̇ = q^d' ṡ, q̈ = q^d' s̈ + q^d'' ṡ²,
/// Γ = [I₄ 0](D q̈ + h + h_k) (eq. (17)), R = m (r̈_g + g e_z) (eq. (8)), l = K (q_a − q0)/R_z
/// (eq. (6)), T = ∫ ds/ṡ, v = (x_P − x_A)/T, C_w = (1/(x_P − x_A)) ∫_0^1 |Γᵀ dq^d_{1:4}/ds| ds
/// (eq. (31) with dt = ds/ṡ; the absolute value of the total actuator power, literally).
///
/// Units: σ_A [kg m²/s], so ζ = ½σ_A², V and ζ*(0) are in kg² m⁴/s² (not energies).
///
/// Quadrature (one rule for V, T and C_w): n equidistant samples s_i = i/(n − 1) including both
/// ends, h = 1/(n − 1); the integral over [s_i, s_{i+1}] is that of the cubic through four
/// neighbouring samples (i − 1 … i + 2; at the ends the first/last four), weights
/// h/24 (−1, 13, 13, −1), h/24 (9, 19, −5, 1), h/24 (1, −5, 19, 9). The cumulative values are
/// fourth-order accurate for smooth integrands: a panel's error is ≤ (19/720) h⁵ max|f⁗| at the
/// ends and (11/720) h⁵ max|f⁗| inside (exact for cubics), so ≤ (19/720) h⁴ max|f⁗| in total; for
/// |Γᵀ q'| (kinks where the power changes sign) the order drops to two.
///
/// Where a gait does not exist (I(s) ≤ 0, no fixed point, ζ reaching zero) the profile's status
/// says why, and the orbit quantities use floored values (ζ ≥ zeta_floor, I ≥ inertia_floor in
/// divisions) so that they stay finite for the optimizer; such a profile is never `exists()`.
/// Templated: S = double or a forward-AD scalar (`GaitAutoDiff`).
#include <Eigen/Core>
#include <string>

#include "stride/models/rabbit/gait_design.hpp"
#include "stride/models/rabbit/rabbit_model.hpp"
#include "stride/models/rabbit/reference_motion.hpp"

namespace stride::models::rabbit {

/// Settings of `evaluate_gait`.
struct GaitOptions {
  int n_samples = 101;          ///< samples of s on [0, 1] including both ends (≥ 5)
  double zeta_floor = 1e-6;     ///< ζ on the orbit ≥ this [kg² m⁴/s²] (non-existing gaits only)
  double inertia_floor = 1e-3;  ///< I(s) in divisions is at least this [kg m²] (non-existing gaits only)
  bool standing = true;         ///< compute Γ_sᵀΓ_s (eq. (32), double, needs a model copy)
  /// \throws std::invalid_argument on n_samples < 5 or non-positive/non-finite floors.
  void validate() const;
};

/// Why a gait exists or not (Sec. IV), in the order it is checked.
enum class GaitStatus {
  kExists,        ///< I(s) > 0, ζ*(0) > max V, radicand of (27) > 0, δ² < 1
  kUnstable,      ///< exists, but δ² ≥ 1 (eq. (28) fails)
  kNonFinite,     ///< a value is NaN/inf (e.g. δ² = 1)
  kMomentumSign,  ///< I(s) ≤ 0 at a sample: σ_A and ṡ cannot keep their sign
  kNoFixedPoint,  ///< −2V(1)/(α²I(1)² − I(0)²) ≤ 0 (eq. (27)): no periodic motion
  kStalls,        ///< ζ*(0) ≤ max V (eq. (22)): the robot stops inside the step
};
/// "exists", "unstable", ...
std::string to_string(GaitStatus status);

/// The step of a reference motion on its periodic orbit (if any). Per-sample columns/entries
/// follow s_i = i/(n − 1).
template <class S>
struct GaitProfile {
  using Vector = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  using Matrix = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
  GaitStatus status = GaitStatus::kNonFinite;
  std::string message;  ///< human-readable reason (empty when the gait exists)

  Eigen::VectorXd s;     ///< samples [−]
  Matrix q, dq;          ///< q^d(s), dq^d/ds (5 × n) [rad]
  Vector inertia;        ///< I(s) = d5 dq^d/ds (eq. (18a)) [kg m²]
  Vector potential;      ///< V(s) (eq. (20)) [kg² m⁴/s²]
  Vector zeta;           ///< ζ(s) = ζ*(0) − V(s) on the orbit (unfloored) [kg² m⁴/s²]
  Vector s_dot, s_ddot;  ///< ṡ [1/s], s̈ (eq. (16)) [1/s²] (floored where ζ < zeta_floor)
  Matrix torque;         ///< Γ (4 × n, eq. (17)) [N m]
  Matrix reaction;       ///< R = (R_x, R_z) (2 × n, eq. (8)) [N]
  Vector fri;            ///< l = K (q_a − q0)/R_z (eq. (6)) [m]
  Vector swing_height;   ///< z of the swing ankle P [m]
  Vector swing_x;        ///< x of the swing ankle P [m]
  Vector tibia_angle;    ///< q_a = q1 + q2 + q5 [rad]
  Vector power;          ///< Γᵀ dq^d_{1:4}/ds [J] (actuator power per unit ṡ)

  S delta{};            ///< δ, eq. (23) literally
  S delta_alpha{};      ///< I(0)/(α I(1)), equal to δ when eq. (12) holds
  S zeta_star{};        ///< ζ*(0), eq. (26) [kg² m⁴/s²]
  S s_dot_star{};       ///< ṡ*(0), eq. (27) [1/s] (0 if its radicand is ≤ 0)
  S radicand{};         ///< −2V(1)/(α² I(1)² − I(0)²) of eq. (27) [1/s²]
  S potential_end{};    ///< V(1) [kg² m⁴/s²]
  S potential_max{};    ///< max_i V(s_i) [kg² m⁴/s²]
  S step_length{};      ///< x_P − x_A at s = 1 [m]
  S step_time{};        ///< T = ∫ ds/ṡ [s]
  S speed{};            ///< (x_P − x_A)/T [m/s]
  S cost_of_walking{};  ///< C_w, eq. (31) literally: (1/d) ∫ |Γᵀ q̇_{1:4}| dt [J/m]
  /// Variants of eq. (31), for comparison (not the paper's formula): the sum of the absolute
  /// joint powers (1/d) ∫ Σ_i |Γ_i q̇_i| dt [J/m] (no energy exchange between joints for free), and
  /// the Joule-loss proxy (1/d) ∫ ΓᵀΓ dt [N² m² s/m] (Sec. V-B: "proportional to this loss").
  S cost_joint_powers{};
  S cost_torque_squared{};
  /// Energy bookkeeping of one periodic step: the net actuator work ∫ Γᵀ q̇ dt equals
  /// impact_loss − spring_energy_jump (the gravity potential is periodic). impact_loss =
  /// KE(1) − KE(0) = KE⁻ − KE⁺ ≥ 0 [J] (KE = ½ ṡ² q'ᵀ D q'). spring_energy_jump =
  /// P_k(q^d(0)) − P_k(q^d(1)) [J]: with massless feet that stay flat (Sec. II-A) the new stance
  /// spring is loaded at touchdown and the old one released at lift-off without any work, so the
  /// model gains this energy for free at every impact (an artefact of the paper's model that a
  /// free spring (Case 3) can exploit; reported, not constrained).
  S impact_loss{};
  S spring_energy_jump{};
  double standing_squared = 0;  ///< Γ_sᵀΓ_s at q^d(1) (eq. (32)) [N² m²]; 0 if not computed
  double min_normal_force = 0, max_friction_ratio = 0;  ///< min R_z [N], max |R_x/R_z|
  double min_fri = 0, max_fri = 0;                      ///< min/max l [m]
  double min_tibia_angle = 0, max_tibia_angle = 0;      ///< q_a range [rad]
  bool momentum_one_sign = false;                       ///< I(s_i) > 0 at every sample
  bool radicand_positive = false;                       ///< eq. (27) has a real solution
  bool above_max_potential = false;                     ///< ζ*(0) > max V (eq. (22))
  bool stable = false;                                  ///< δ² < 1 (eq. (28))
  /// A periodic orbit exists (stable or not).
  [[nodiscard]] bool exists() const {
    return status == GaitStatus::kExists || status == GaitStatus::kUnstable;
  }
};

/// The profile of `reference` with ankle spring K [N m/rad], q0 [rad] given as scalars (the
/// model's own spring is ignored; D, h come from the model) and α = ṡ_k(1)/ṡ_{k+1}(0) (used in
/// δ_α and eq. (27)). \throws std::invalid_argument on invalid options.
template <class S>
GaitProfile<S> evaluate_gait(const RabbitModel& model, const PolynomialReference<S>& reference,
                             const S& alpha, const S& stiffness, const S& offset,
                             const GaitOptions& options = {});

/// The same with the model's spring (RabbitParams::stiffness, offset).
template <class S>
GaitProfile<S> evaluate_gait(const RabbitModel& model, const PolynomialReference<S>& reference,
                             const S& alpha, const GaitOptions& options = {}) {
  const S zero = alpha * 0.0;
  return evaluate_gait<S>(model, reference, alpha, zero + model.params().stiffness,
                          zero + model.params().offset, options);
}

/// The profile of the parameter vector p (15 entries: the model's spring; 17: K = p[15],
/// q0 = p[16]), via reference_from_parameters (with `clamp`, see final_configuration).
template <class S>
GaitProfile<S> evaluate_parameters(const RabbitModel& model, const VectorS<S>& p,
                                   const GaitOptions& options = {}, bool clamp = false);

/// The integrand of eq. (20), I(s) (K (q_a(s) − q0) − m g x_g(s)) [kg² m⁴/s²], with the model's spring, at
/// any s (for independent quadratures).
double zero_dynamics_integrand(const RabbitModel& model, const ReferenceMotion& reference, double s);
/// I(s) = d5(q^d(s)) dq^d/ds (eq. (18a)) [kg m²].
double momentum_factor(const RabbitModel& model, const ReferenceMotion& reference, double s);

/// Cumulative integrals ∫_0^{s_i} f (the rule of the file comment) of equidistant samples f_i
/// with spacing h; out[0] = 0. \throws std::invalid_argument on fewer than 4 samples.
template <class S>
Eigen::Matrix<S, Eigen::Dynamic, 1> cumulative_integral(const Eigen::Matrix<S, Eigen::Dynamic, 1>& f,
                                                        double h);

}  // namespace stride::models::rabbit
