#pragma once
/// \file five_link_walker.hpp
/// The 5-link biped under input-output linearizing control onto impact-invariant Bézier virtual
/// constraints, as a Stride `HybridSystem` (Bauer2016 Sec. 2.3), and its hybrid zero dynamics
/// (HZD) in closed form (Bauer2016 eqs. (53)-(65)).
///
/// Coordinates: the state is x = [q; q̇] in the tree coordinates of `FiveLinkBiped` (10 states).
/// The virtual constraints are written in Bauer2016's coordinates q_B (eq. (3)): the controlled
/// joints q_J = q_B[0:4] = (stance hip, swing hip, stance knee, swing knee) and the phase
/// θ = c_θ q_B = q1 + ½q3 + q5 (eq. (8)), the virtual stance leg's angle from the downward
/// vertical; θ decreases during a forward step (θ⁺ > 0 > θ⁻) and the angular momentum about the
/// stance foot L1 is negative (Bauer2016 footnote 4). Since q_tree = T q_B + o is affine, the
/// controller's output map is q_J = [I 0] T⁻¹ (q − o), θ = c_θ T⁻¹ (q − o), and the joint torques
/// enter as the generalized force Sᵀ u (S = [I 0] T⁻¹: u does work on the joint angles).

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "stride/hybrid/hybrid_system.hpp"
#include "stride/models/control/hzd_closed_form.hpp"
#include "stride/models/control/impact_invariance.hpp"
#include "stride/models/control/io_linearization.hpp"
#include "stride/models/hzd/planar_walker.hpp"
#include "stride/models/multibody/five_link_biped.hpp"

namespace stride::models::hzd {

/// A gait: the Bézier coefficients of h_r(θ) in Bauer2016 coordinates and the phase range.
struct HzdGait {
  Eigen::MatrixXd
      alpha;  ///< 4 × (M+1): α_0 … α_M, rows (stance hip, swing hip, stance knee, swing knee) [rad]
  double theta_plus = 0;   ///< θ⁺ [rad]
  double theta_minus = 0;  ///< θ⁻ [rad]
  [[nodiscard]] int degree() const { return static_cast<int>(alpha.cols()) - 1; }
};

/// Bauer2016 eq. (43): the gait from its free parameters α_2 … α_M (columns of `alpha_free`,
/// 4 rows, M − 1 ≥ 2 columns) and θ⁻, with α_0, α_1 and θ⁺ from impact invariance (eqs. (41)-(42),
/// `control::impact_invariant_coefficients`), using the biped's own impact map in Bauer2016
/// coordinates. \throws std::invalid_argument on wrong sizes or when the map is singular.
HzdGait make_impact_invariant_gait(const multibody::FiveLinkBiped& biped, const Eigen::MatrixXd& alpha_free,
                                   double theta_minus);

/// Leg swap Δ_q in Bauer2016 coordinates (eq. (17): R swaps the legs, the trunk stays).
Eigen::Matrix<double, 5, 5> bauer_relabel_matrix();
/// Δ_q̇(q⁻) in Bauer2016 coordinates at the Bauer configuration `q_bauer` (5 × 5).
Eigen::Matrix<double, 5, 5> bauer_velocity_impact_map(const multibody::FiveLinkBiped& biped,
                                                      const Eigen::Ref<const Eigen::VectorXd>& q_bauer);

/// Options of the closed loop.
struct WalkerOptions {
  /// PD gains of eq. (47); default ω = 20 rad/s, ζ = 1 (see io_linearization.hpp).
  control::PdGains gains = control::PdGains::second_order(4, 20.0, 1.0);
  /// End the step at the paper's phase surface θ = θ⁻ (eq. (20)) instead of the physical event
  /// (swing-foot height crossing zero downward). The reset is the same impact map either way.
  bool phase_guard = false;
  /// Failure guard "hip_low": the hip below this fraction of the leg length (thigh + shank).
  double hip_min_fraction = 0.5;
  /// Failure guards "stance_unilateral" (F1y crossing zero) and "stance_friction"
  /// (μ0|F1y| − |F1x| crossing zero), Bauer2016 eqs. (23)-(24).
  bool contact_guards = true;
  /// Failure guard "reverse": L1 crossing zero upward (the robot stops and falls back).
  bool reverse_guard = true;
  multibody::ContactLimits limits;  ///< μ0 etc.
  /// Passive generalized forces τ_p(q, q̇) in tree coordinates (springs, dampers, elastic couplings,
  /// Bauer2016 Sec. 2.1.3 and eq. (25)); null: none. The IO-linearizing controller cancels what
  /// acts through the joints: a τ_p = B w (any τ_p without a component on q0, the stance shank's
  /// absolute angle, since B = Sᵀ has a zero row 0 and rank 4) leaves the closed-loop motion
  /// unchanged and turns the torques into u − w. A component on q0 (an ankle spring) enters the
  /// zero dynamics instead (PlanarWalker::f_l1).
  std::shared_ptr<const control::GeneralizedForce> passive;
};

/// The walker's one mode and the names of its guards.
inline constexpr const char* kStanceMode = kWalkerStanceMode;
inline constexpr const char* kImpactGuard = kWalkerImpactGuard;
inline constexpr const char* kPhaseGuard = kWalkerPhaseGuard;
inline constexpr const char* kHipLowGuard = kWalkerHipLowGuard;
inline constexpr const char* kScuffGuard = kWalkerScuffGuard;
inline constexpr const char* kStanceUnilateralGuard = kWalkerStanceUnilateralGuard;
inline constexpr const char* kStanceFrictionGuard = kWalkerStanceFrictionGuard;
inline constexpr const char* kReverseGuard = kWalkerReverseGuard;

/// The names of all five failure guards of the stance mode (the WalkerOptions defaults enable
/// them all), for analysis::PoincareOptions::failure_guards.
std::vector<std::string> walker_failure_guards();

/// The closed-loop walker: biped, gait, controller, Stride system, zero dynamics.
class FiveLinkWalker {
 public:
  /// \throws std::invalid_argument on an invalid gait (4 rows, degree ≥ 3, θ⁺ ≠ θ⁻).
  FiveLinkWalker(std::shared_ptr<const multibody::FiveLinkBiped> biped, HzdGait gait,
                 WalkerOptions options = {});
  /// Not copyable or movable: the system's callbacks refer to this object (hold it by pointer).
  FiveLinkWalker(const FiveLinkWalker&) = delete;
  FiveLinkWalker& operator=(const FiveLinkWalker&) = delete;

  [[nodiscard]] const multibody::FiveLinkBiped& biped() const { return *biped_; }
  [[nodiscard]] const std::shared_ptr<const multibody::FiveLinkBiped>& biped_shared() const { return biped_; }
  [[nodiscard]] const HzdGait& gait() const { return gait_; }
  [[nodiscard]] const WalkerOptions& options() const { return options_; }
  [[nodiscard]] const control::IoLinearizingController& controller() const { return walker_->controller(); }
  /// The generic walker this one is an instance of (planar_walker.hpp).
  [[nodiscard]] const PlanarWalker& generic() const { return *walker_; }
  /// Mode "stance" with 10 states; guards: "impact" (swing foot reaching the ground ahead of the
  /// hip; or "phase", θ = θ⁻), then the failure guards "hip_low", "scuff" (the swing foot reaching
  /// the ground behind the hip), "stance_unilateral", "stance_friction", "reverse" (terminal; all but
  /// scuff constraint guards, no reset: they also fire when a step starts with the condition already
  /// violated). The flow Jacobian, the touchdown gradient and the reset Jacobian are exact.
  [[nodiscard]] std::shared_ptr<const hybrid::HybridSystem> system() const { return walker_->system(); }

  /// Closed-loop ẋ at x (10) and the torques u (4) [N m].
  void flow(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> dx,
            Eigen::Ref<Eigen::VectorXd> u) const;
  /// Outputs y (4) and ẏ (4), Bauer2016 eqs. (44)-(45).
  void outputs(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> y,
               Eigen::Ref<Eigen::VectorXd> ydot) const;
  /// θ of a state [rad].
  [[nodiscard]] double theta(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// L1, the angular momentum about the stance foot [kg m²/s] (Bauer2016 eq. (2)).
  [[nodiscard]] double angular_momentum(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// Ground force F1 on the stance foot along the closed loop at x [N] (ground on robot, y up).
  [[nodiscard]] Eigen::Vector2d stance_force(const Eigen::Ref<const Eigen::VectorXd>& x) const;

  /// The state on the zero-dynamics manifold (y = 0, ẏ = 0) at phase θ with momentum L1.
  [[nodiscard]] Eigen::VectorXd surface_state(double theta, double l1) const {
    return walker_->surface_state(theta, l1);
  }
  /// Zero dynamics, Bauer2016 eq. (53): θ̇ = f_θ(θ) L1 with f_θ = 1/(A_1(q) λ(θ)) and
  /// L̇1 = f_L1(θ) = −m g x_com(θ).
  [[nodiscard]] double f_theta(double theta) const { return walker_->f_theta(theta); }
  [[nodiscard]] double f_l1(double theta) const { return walker_->f_l1(theta); }
  /// δ0 = L1⁺/L1⁻ for an impact on the manifold at θ⁻ (Bauer2016 eq. (58)).
  [[nodiscard]] double delta0() const { return walker_->delta0(); }
  /// V0 on the step (Bauer2016 eq. (56)).
  [[nodiscard]] control::ZeroDynamicsPotential potential(
      const control::PotentialOptions& options = {}) const {
    return walker_->potential(options);
  }
  /// L1 along the step on the manifold, eq. (55); empty if the radicand is negative.
  [[nodiscard]] std::optional<double> l1_along_step(double l1_minus, double v0) const {
    return walker_->l1_along_step(l1_minus, v0);
  }
  /// Contact-based lower basin bound, Bauer2016 eqs. (64)-(65): the most negative L1⁻ for which
  /// F1y ≥ 0 and |F1x| ≤ μ0 F1y on all n_θ samples of the next step, by TOMS 748 on the contact
  /// margin over [l1_search_min, l1_star] (PlanarWalker::l1_min).
  [[nodiscard]] std::optional<double> l1_min(double l1_star, const control::ZeroDynamicsPotential& potential,
                                             double l1_search_min, double tolerance = 0.0) const {
    return walker_->l1_min(l1_star, potential, l1_search_min, tolerance);
  }
  /// Step time of the HZD orbit, Bauer2016 eq. (57) [s], and the step length [m].
  [[nodiscard]] double step_time(double l1_minus, const control::ZeroDynamicsPotential& potential) const {
    return walker_->step_time(l1_minus, potential);
  }
  [[nodiscard]] double step_length() const { return walker_->step_length(); }

 private:
  std::shared_ptr<const multibody::FiveLinkBiped> biped_;
  HzdGait gait_;
  WalkerOptions options_;
  std::unique_ptr<PlanarWalker> walker_;
};

/// Evaluates the closed form with `options` (n_θ = 401 trapezoidal by default, Bauer2016 Table 2).
HzdSummary summarize_hzd(const FiveLinkWalker& walker, const control::PotentialOptions& options = {});

}  // namespace stride::models::hzd
