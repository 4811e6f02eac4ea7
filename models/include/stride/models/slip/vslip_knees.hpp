#pragma once
/// \file vslip_knees.hpp
/// The controlled V-SLIP model with feet and knees (retracting swing leg) of Visser, Stramigioli
/// & Carloni, "Bipedal locomotion using variable stiffness actuation", Sec. V (eqs. (15)–(19),
/// Proposition 3), as a closed-loop Stride hybrid system.
///
/// Single support: the swing leg is a telescopic link of length q4 at angle q3 (Fig. 9), the
/// foot at (s1, s2) = (q1 − q4 cos q3, q2 − q4 sin q3) (eq. (16)). State
///   x = (q1, q2, q3, q4, p1, p2, p3, p4, c, σ, q3_lo, q4_lo)  (12 entries)
/// with canonical momenta p = M(q) q̇, M = Zᵀ M0 Z (eq. (17)), M0 = diag(m_h, m_h, m_f, m_f), and
/// the flow eq. (18) with u = (u1, τ1, τ2) from Proposition 3, eq. (19). Two single-support
/// modes, "single_support" (σ < T_swing) and "single_support_hold" (σ ≥ T_swing, references held
/// at q3* = π − α0, q4* = L0), so that the jump of q̈4* at the end of the parabola is an event.
/// Double support: the V-SLIP modes of vslip_feet.hpp ("double_support_band", "double_support").
///
/// Guards: "touchdown" — the swing foot in front of the hip comes down to the floor:
/// g = q2 − q4 sin q3 + 10 m·(π/2 − q3)₊² falling (the quadratic term, zero once the leg is past
/// vertical, masks the rear half of the swing; a modelling choice), "swing_end" (σ = T_swing),
/// "flight", "fall"; double-support guards as in vslip_feet.hpp.
///
/// Momentum maps (Sec. V-B): touchdown keeps (q̇1, q̇2), p = M_ds (q̇1, q̇2), front foot at
/// c_f = q1 − q4 cos q3; H⁻ − H⁺ = ½ m_f |ṡ|² − ½ k0 (L0 − q4)²: the foot kinetic energy is lost,
/// and a front leg shorter than L0 at touchdown starts compressed (spring energy appears).
/// Lift-off keeps (q̇1, q̇2) and sets ṡ1 = ṡ2 = 0 (foot at rest), giving q̇4 = L̇_r and
/// q̇3 = (cos q3 q̇2 − sin q3 q̇1)/q4; it conserves H exactly.
///
/// Uneven ground (SwingModelOptions::ground): as in vslip_feet.hpp — legs and the lift-off angle
/// use the foot heights z(c), h1 is measured above the stance foot, the touchdown guard subtracts
/// z(q1 − q4 cos q3) (the ground under the swing foot), no lift-off shift; empty = flat, bit for bit.
///
/// Choices: as in vslip_feet.hpp (periodic reference with coordinate shift at lift-off,
/// T_swing = HipReference::single_support_time, stiffness clipping with τ1, τ2 re-solved from
/// the h3, h4 rows), total mass m_h + 2 m_f in eq. (20).

#include <Eigen/Core>
#include <string_view>

#include "stride/models/slip/vslip_feet.hpp"

namespace stride::models::slip {

/// Parameters of the V-SLIP with knees. Defaults: the feet model's (Table I, m_f = 2.5 kg,
/// κa = 1000, κw = 40) plus κℓ = 1000, κn = 40, Δ = 7.5 cm (Sec. V-C).
struct VslipKneesParams {
  VslipFeetParams base;
  double kappa_l = 1000.0;    ///< swing-length gain κℓ
  double kappa_n = 40.0;      ///< swing-length damping gain κn
  double retraction = 0.075;  ///< Δ [m]
  /// \throws std::invalid_argument for invalid base parameters, non-positive gains or Δ ∉ [0, L0).
  void validate() const;
};

/// Every field of VslipKneesParams: vslip_feet_schema() (of `base`) then kappa_l, kappa_n (> 0)
/// and retraction (>= 0; < rest_length).
const ParameterSchema<VslipKneesParams>& vslip_knees_schema();

/// Dimension of the single-support state of the model with knees.
inline constexpr int kKneesSingleSupportDim = 12;

/// Which branch of the swing references the single-support flow uses.
enum class SwingPhase {
  kByClock,  ///< the parabola q4* while σ < T_swing, held at L0 afterwards
  kSwing,    ///< the parabola at any σ (mode "single_support": its end is the swing_end event)
  kHold,     ///< held references q3* = π − α0, q4* = L0 (mode "single_support_hold")
};

/// M(q) = Zᵀ M0 Z of eq. (17) (depends on q3, q4).
Eigen::Matrix4d knees_mass_matrix(const VslipKneesParams& params, double q3, double q4);
/// H = ½pᵀM⁻¹p + m_h g0 q2 + m_f g0 (q2 − q4 sin q3) + ½k0(L0 − L1)² (Sec. V-A) [J].
double knees_single_support_energy(const VslipKneesParams& params, const Eigen::Ref<const Eigen::VectorXd>& x,
                                   const GroundProfile& ground = {});
/// q̇ = M⁻¹p.
Eigen::Vector4d knees_joint_velocity(const VslipKneesParams& params,
                                     const Eigen::Ref<const Eigen::VectorXd>& x);
/// Swing-foot velocity ṡ = (ṡ1, ṡ2), from eq. (16).
Eigen::Vector2d knees_foot_velocity(const VslipKneesParams& params,
                                    const Eigen::Ref<const Eigen::VectorXd>& x);
/// Proposition 3 inputs (u1, τ1, τ2), eq. (19).
Eigen::Vector3d knees_single_support_control(const VslipKneesParams& params, const HipReference& reference,
                                             const Eigen::Ref<const Eigen::VectorXd>& x,
                                             SwingPhase phase = SwingPhase::kByClock,
                                             const GroundProfile& ground = {});
/// ẋ of the closed-loop single-support state (eq. (18) with (19)), plus audit rates when x has
/// 17 entries.
void knees_single_support_rhs(const VslipKneesParams& params, const HipReference& reference,
                              const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> dx,
                              SwingPhase phase = SwingPhase::kByClock, const GroundProfile& ground = {});
/// Touchdown map (Sec. V-B), single support → double support.
Eigen::VectorXd knees_touchdown_map(const VslipKneesParams& params,
                                    const Eigen::Ref<const Eigen::VectorXd>& x,
                                    const GroundProfile& ground = {});
/// Lift-off map (Sec. V-B), double support → single support, with the −step_length shift.
Eigen::VectorXd knees_lift_off_map(const VslipKneesParams& params, double step_length,
                                   const Eigen::Ref<const Eigen::VectorXd>& x,
                                   const GroundProfile& ground = {});

/// The closed loop of Sec. V as a HybridSystem. \throws std::invalid_argument on invalid input.
hybrid::HybridSystem make_vslip_knees(const VslipKneesParams& params, const HipReference& reference,
                                      const SwingModelOptions& options = {});

/// Error functions (h1, h2, h3, h4) of Proposition 3 (h3 = h4 = 0 in double support, Fig. 10).
Eigen::Vector4d knees_errors(const VslipKneesParams& params, const HipReference& reference,
                             std::string_view mode, const Eigen::Ref<const Eigen::VectorXd>& x,
                             const GroundProfile& ground = {});

/// The model with knees over ground_step(edge, height), the edge `edge_steps` step lengths ahead of
/// the stance foot c of `x0` (12 entries, just after a lift-off); see SwingStepResponse.
SwingStepResponse vslip_knees_step_response(
    const VslipKneesParams& params, const HipReference& reference, const Eigen::VectorXd& x0, double height,
    int steps = 12, double edge_steps = 3.5, double tolerance = 1e-4,
    const hybrid::SimulatorOptions& simulator = swing_step_simulator_options());

/// Average speed, cost of transport and energy audit over `steps` steps from the single-support
/// state `x0` (12 entries, just after a lift-off).
WalkResult walk_vslip_knees(const VslipKneesParams& params, const HipReference& reference,
                            const Eigen::VectorXd& x0, int steps,
                            const hybrid::SimulatorOptions& options = {});

}  // namespace stride::models::slip
