#pragma once
/// \file rabbit_walker.hpp
/// RABBIT under Farrell's time-scaling control (time_scaling.hpp) as a hybrid system: one stance
/// mode with the 12 states x = [q, q̇, s, ṡ], the touchdown of the swing foot as guard and the
/// rigid impact with the leg swap as reset (Farrell Secs. II-III, eqs. (1), (9)-(11), (14)-(17)).
///
/// Flow: ẋ = [q̇, q̈, ṡ, s̈] of eqs. (14)-(16); its Jacobian is exact (forward AD with
/// hybrid::Dual through the model, the reference and the law; at the finite-time law's
/// non-Lipschitz set the law's conventional derivative, see control/feedback_law.hpp).
///
/// Guards (mode "stance"):
///   - "impact": the swing-ankle height z_P(q) crossing zero downwards; gradient exact (AD, through
///     q only). Right after an impact the new swing ankle (the old stance ankle) sits at z ≈ 0 and
///     rises; the simulator re-arms the guard (guard.hpp).
///   - "singular" (terminal failure): d5(q) q^d'(s) − min_inertia crossing zero downwards, before
///     the denominator of eq. (16) vanishes (a constraint guard: it also fires at the start).
///   - "reverse" (terminal failure): ṡ crossing zero downwards (the robot stops and falls back;
///     Farrell Sec. III-A assumes s strictly increasing).
///   - "overshoot" (terminal failure): s crossing `max_phase` upwards without a touchdown.
///
/// Reset (eqs. (9)-(11)): q⁺ = E q⁻, q̇⁺ = E Δ(q⁻) q̇⁻, s⁺ = 0 and
///   ṡ⁺ = σ_A⁺/(d5(q⁺) q^d'(0)),   σ_A⁺ = d5(q⁺) q̇⁺,
/// the rate that makes the virtual state's momentum I(0) ṡ⁺ equal the robot's (the value
/// Sec. IV's zero dynamics needs, eq. (18a)). On the reference (y⁻ = ẏ⁻ = 0, eq. (12) holding)
/// q̇⁺ = α E Δ(q^d(1)) q^d'(1) ṡ⁻/α = q^d'(0) ṡ⁻/α, so ṡ⁺ = ṡ⁻/α and y⁺ = ẏ⁺ = 0: the zero-dynamics
/// surface is invariant under the impact. Off the reference s⁺, ṡ⁺ are functions of (q⁺, q̇⁺)
/// only: the reset forgets s⁻ and ṡ⁻ (two structurally zero Floquet multipliers). Its Jacobian is
/// exact (AD through `RabbitModel::impact_velocity_map<Dual>`).
///
/// Contact checks (reported as multibody::ContactViolation, never silently): at an impact the
/// old stance foot must lift off ("impact_no_liftoff") and the impulse must be unilateral and in
/// the friction cone ("impact_unilateral", "impact_friction"); along a step R_z > 0
/// ("stance_unilateral"), |R_x| ≤ μ R_z ("stance_friction") and the swing ankle above the ground
/// between the impacts ("swing_foot_below_ground").
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "stride/hybrid/hybrid_system.hpp"
#include "stride/hybrid/simulator.hpp"
#include "stride/models/multibody/contact_violation.hpp"
#include "stride/models/rabbit/time_scaling.hpp"

namespace stride::models::rabbit {

inline constexpr const char* kRabbitStanceMode = "stance";
inline constexpr const char* kRabbitImpactGuard = "impact";
inline constexpr const char* kRabbitSingularGuard = "singular";
inline constexpr const char* kRabbitReverseGuard = "reverse";
inline constexpr const char* kRabbitOvershootGuard = "overshoot";

/// Settings of the walker. SI units.
struct RabbitWalkerOptions {
  TimeScalingOptions controller;
  /// The "singular" guard fires when d5 q^d' falls below this [kg m²] (> 0).
  double min_inertia = 1e-3;
  /// The "overshoot" guard fires when s exceeds this without a touchdown (> 1).
  double max_phase = 1.5;
  /// μ of the contact checks (Farrell Sec. V-B: the required friction coefficient < 2/3).
  double friction_coefficient = 2.0 / 3.0;
  /// Swing-ankle heights below −tolerance between the impacts are violations [m] (≥ 0).
  double ground_tolerance = 1e-9;
  /// Samples per step in `sample_step` (≥ 3).
  int samples = 401;
  /// Longest simulated step [s] (> 0).
  double max_step_time = 5.0;
  /// \throws std::invalid_argument on out-of-range values.
  void validate() const;
};

/// The impact at a pre-impact state with its checks.
struct RabbitImpactCheck {
  RabbitImpact impact;                                  ///< eqs. (9)-(11)
  std::vector<multibody::ContactViolation> violations;  ///< see the file comment
};

/// One sample along a step.
struct RabbitStepSample {
  double t = 0.0, s = 0.0, sdot = 0.0;
  Vec5 q = Vec5::Zero(), qd = Vec5::Zero();
  Vec4 torques = Vec4::Zero();                         ///< Γ (17) [N m]
  Eigen::Vector2d reaction = Eigen::Vector2d::Zero();  ///< R (8) [N]
  double fri = 0.0;                                    ///< l (6) [m]
  Vec5 y = Vec5::Zero(), ydot = Vec5::Zero();
  double swing_height = 0.0;  ///< z_P [m]
  double power = 0.0;         ///< Γᵀ q̇_{1:4} [W]
  double energy = 0.0;        ///< ½ q̇ᵀ D q̇ + m g z_g + P_k [J]
};

/// One simulated step from a post-impact state to the next impact.
struct RabbitStep {
  bool completed = false;  ///< the impact guard ended the step
  hybrid::SimulationStatus status;
  std::vector<RabbitStepSample> samples;  ///< uniform in t, the last one at the impact (x⁻)
  Eigen::VectorXd pre_impact;             ///< x⁻ (12), if completed
  Eigen::VectorXd post_impact;            ///< x⁺ (12), if completed
  std::optional<RabbitImpactCheck> impact;
  std::vector<multibody::ContactViolation> violations;  ///< stance and impact checks
  double step_time = 0.0;                               ///< [s]
  double step_length = 0.0;                             ///< x_P at the impact [m]
  double speed = 0.0;                                   ///< step_length/step_time [m/s]
  /// C_w = (1/step_length) ∫ |Γᵀ q̇_{1:4}| dt (eq. (31), literal reading), trapezoid [J/m].
  double cost_of_walking = 0.0;
  double actuator_work = 0.0;                               ///< ∫ Γᵀ q̇_{1:4} dt, trapezoid [J]
  double spring_work = 0.0;                                 ///< ∫ −K (q_a − q0) q̇_a dt, trapezoid [J]
  double min_normal_force = 0.0, max_friction_ratio = 0.0;  ///< min R_z [N], max |R_x/R_z|
  double fri_min = 0.0, fri_max = 0.0;                      ///< range of l [m]
  double min_clearance = 0.0;  ///< min z_P over the samples strictly inside the step [m]
};

/// The closed loop as a hybrid system (file comment). Immutable; not copyable or movable (its
/// system's callbacks refer to it).
class RabbitWalker {
 public:
  /// \throws std::invalid_argument on a null model or law, a law of dimension ≠ 5, or invalid
  ///   options.
  RabbitWalker(std::shared_ptr<const RabbitModel> model, ReferenceMotion reference,
               std::shared_ptr<const control::FeedbackLaw> law, RabbitWalkerOptions options = {});
  RabbitWalker(const RabbitWalker&) = delete;
  RabbitWalker& operator=(const RabbitWalker&) = delete;

  [[nodiscard]] const TimeScalingController& controller() const { return controller_; }
  [[nodiscard]] const RabbitModel& model() const { return controller_.model(); }
  [[nodiscard]] const ReferenceMotion& reference() const { return controller_.reference(); }
  [[nodiscard]] const RabbitWalkerOptions& options() const { return options_; }
  /// Mode "stance" (12 states), guards "impact", "singular", "reverse", "overshoot".
  [[nodiscard]] std::shared_ptr<const hybrid::HybridSystem> system() const { return system_; }
  /// The failure guards, for analysis::PoincareOptions::failure_guards.
  [[nodiscard]] static std::vector<std::string> failure_guards();

  /// ẋ (12) at x (12); NaN accelerations where the law is singular.
  void flow(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> dx) const;
  /// ∂ẋ/∂x (12 × 12), exact (forward AD).
  void flow_jacobian(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> jac) const;
  /// The swing-ankle height z_P(q) [m] and its gradient in x (12; zero in q̇, s, ṡ).
  [[nodiscard]] double swing_height(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  [[nodiscard]] Eigen::VectorXd swing_height_gradient(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// The reset x⁺ (12) of a pre-impact state x⁻ and, if `jacobian` is non-null, ∂x⁺/∂x⁻ (exact).
  /// \throws std::invalid_argument on a wrong size or non-finite x.
  [[nodiscard]] Eigen::VectorXd reset(const Eigen::Ref<const Eigen::VectorXd>& x,
                                      Eigen::MatrixXd* jacobian = nullptr) const;
  /// The impact at x⁻ with the lift-off and friction-cone checks (at time t for the records).
  [[nodiscard]] RabbitImpactCheck impact_check(const Eigen::Ref<const Eigen::VectorXd>& x,
                                               double t = 0.0) const;

  /// The state at s = 0 on the zero-dynamics surface: q = q^d(0), q̇ = q^d'(0) ṡ0, s = 0, ṡ = ṡ0.
  [[nodiscard]] Eigen::VectorXd state_on_reference(double sdot0) const;
  /// ṡ0 with ζ = ζ0 on the surface at s = 0: ṡ0 = √(2ζ0)/I(0) (eq. (18a)). \throws
  ///   std::invalid_argument for ζ0 < 0.
  [[nodiscard]] double sdot_for_zeta(double zeta0) const;
  /// ζ = ½ σ_A² = ½ (d5(q) q̇)² [(kg m²/s)²] (Sec. IV).
  [[nodiscard]] double zeta(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// Simulates one step from x0 (a post-impact state) with `solver` and samples it
  /// (options().samples, uniform in t, plus the impact state). Failure guards end it with
  /// completed = false and the status naming the guard.
  [[nodiscard]] RabbitStep sample_step(const Eigen::VectorXd& x0,
                                       const hybrid::SimulatorOptions& solver = {}) const;
  /// The first time after which |y|∞ stays below `threshold` until the end of the step from x0
  /// (judged at every integrator step), or empty if it never does [s].
  [[nodiscard]] std::optional<double> convergence_time(const Eigen::VectorXd& x0, double threshold,
                                                       const hybrid::SimulatorOptions& solver = {}) const;

 private:
  void build_system();
  template <class S>
  [[nodiscard]] Eigen::Matrix<S, Eigen::Dynamic, 1> reset_impl(
      const Eigen::Matrix<S, Eigen::Dynamic, 1>& x) const;

  TimeScalingController controller_;
  RabbitWalkerOptions options_;
  std::shared_ptr<const hybrid::HybridSystem> system_;
};

}  // namespace stride::models::rabbit
