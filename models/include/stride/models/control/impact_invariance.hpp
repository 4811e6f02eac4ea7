#pragma once
/// \file impact_invariance.hpp
/// Impact-invariant Bézier virtual constraints: α_0, α_1 and θ⁺ from α_M, α_{M−1}, θ⁻ so that the
/// zero-dynamics manifold is mapped into itself by the impact (Bauer2016 eqs. (40)-(42)).

#include <Eigen/Core>
#include <functional>

namespace stride::models::control {

/// The start of a step fixed by impact invariance.
struct ImpactInvariantStart {
  Eigen::VectorXd alpha0;  ///< α_0 = h_r(θ⁺), Bauer2016 eq. (41) [rad]
  Eigen::VectorXd alpha1;  ///< α_1, fixing ∂h_r/∂θ(θ⁺), Bauer2016 eq. (42) [rad]
  double theta_plus = 0;   ///< θ⁺, Bauer2016 eq. (41) [rad]
  /// θ̇⁺/θ̇⁻ = c_θ Δ_q̇ H⁻¹ [∂h_r/∂θ(θ⁻); 1] for a motion on the constraint surface; positive means
  /// the phase keeps its direction through the impact (the denominator of eq. (42)).
  double theta_dot_ratio = 0;
};

/// Configuration on the constraint surface at the end of the step, q⁻ = H⁻¹ [α_M; θ⁻]
/// (Bauer2016 eq. (40) at θ = θ⁻). H = [H_0; c_θ] is the n×n invertible matrix whose first n−1 rows
/// give the controlled coordinates q_J = H_0 q and whose last row the phase θ = c_θ q.
/// \throws std::invalid_argument on a wrong dimension or a singular H.
Eigen::VectorXd pre_impact_configuration(const Eigen::Ref<const Eigen::MatrixXd>& h_matrix,
                                         const Eigen::Ref<const Eigen::VectorXd>& alpha_end,
                                         double theta_minus);

/// α_0, θ⁺ and α_1 of a degree-M Bézier virtual constraint from the end of the step (α_M, α_{M−1},
/// θ⁻) and the impact map q⁺ = Δ_q q⁻, q̇⁺ = Δ_q̇(q⁻) q̇⁻ (Bauer2016 eq. (17)):
///
///   [α_0; θ⁺] = H Δ_q H⁻¹ [α_M; θ⁻]                                        Bauer2016 eq. (41)
///   v⁺ = Δ_q̇ H⁻¹ [M (α_M − α_{M−1})/(θ⁻ − θ⁺); 1]   (q̇⁺ per unit θ̇⁻, from eq. (40))
///   α_1 = α_0 + (θ⁻ − θ⁺)/M · [I 0] H v⁺ / (c_θ v⁺)                         Bauer2016 eq. (42)
///
/// so that q⁺ lies on h_r(θ) = q_J and q̇_J⁺ = ∂h_r/∂θ(θ⁺) θ̇⁺ (eq. (38)). The printed eq. (42) is
/// dimensionally garbled (Δ_q for the velocity map Δ_q̇, H for H⁻¹ in the denominator and n/(θ⁻−θ⁺)
/// for (θ⁻−θ⁺)/n in the first bracket); this is the form of the cited source, Westervelt et al.
/// (2007) pp. 141-143, which the tests verify by the invariance itself.
///
/// \param h_matrix H (n×n, invertible), \param delta_q Δ_q (n×n), \param delta_qdot Δ_q̇(q⁻) (n×n),
/// evaluated at q⁻ = pre_impact_configuration(H, α_M, θ⁻); \param alpha_end α_M (n−1);
/// \param alpha_before_end α_{M−1} (n−1); \param theta_minus θ⁻ [rad]; \param degree M ≥ 3 (for
/// M < 3, α_1 or α_0 would coincide with α_{M−1} or α_M).
/// \throws std::invalid_argument on wrong dimensions, singular H, degree < 3, θ⁺ = θ⁻, or a
///         post-impact phase velocity c_θ v⁺ = 0.
ImpactInvariantStart impact_invariant_start(const Eigen::Ref<const Eigen::MatrixXd>& h_matrix,
                                            const Eigen::Ref<const Eigen::MatrixXd>& delta_q,
                                            const Eigen::Ref<const Eigen::MatrixXd>& delta_qdot,
                                            const Eigen::Ref<const Eigen::VectorXd>& alpha_end,
                                            const Eigen::Ref<const Eigen::VectorXd>& alpha_before_end,
                                            double theta_minus, int degree);

/// Velocity impact map as a function of the pre-impact configuration, Δ_q̇(q⁻) (Bauer2016 eq. (17)).
using VelocityImpactMap = std::function<Eigen::MatrixXd(const Eigen::VectorXd& q_minus)>;

/// Full impact-invariant coefficient set of Bauer2016 eq. (43): given the free parameters
/// α_2..α_M (columns of `alpha_free`, n−1 rows, M − 1 ≥ 2 columns) and θ⁻, returns the (n−1)×(M+1)
/// coefficient matrix [α_0 α_1 α_2 … α_M] (α_0, α_1 from eqs. (41)-(42)) and θ⁺ via `start`.
/// Δ_q̇ is evaluated at q⁻ = pre_impact_configuration(H, α_M, θ⁻).
Eigen::MatrixXd impact_invariant_coefficients(const Eigen::Ref<const Eigen::MatrixXd>& h_matrix,
                                              const Eigen::Ref<const Eigen::MatrixXd>& delta_q,
                                              const VelocityImpactMap& delta_qdot,
                                              const Eigen::Ref<const Eigen::MatrixXd>& alpha_free,
                                              double theta_minus, ImpactInvariantStart* start = nullptr);

}  // namespace stride::models::control
