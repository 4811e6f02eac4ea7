#pragma once
/// \file gait_problem.hpp
/// The trajectory-optimization problem of Bauer2016 Sec. 3.1 for the 5-link robot: the cost of
/// transport c_T (eq. (66)) of the HZD limit cycle of a Bézier gait and the constraints
/// (67)-(73), evaluated on n_θ equidistant samples of θ (Table 2: 401), with EXACT derivatives with
/// respect to the gait parameters p = [α_2; …; α_M; θ⁻] (eq. (43), column by column, 4(M−1) + 1
/// values).
///
/// Method. On the zero-dynamics manifold every quantity at a sample θ_i is a function of
/// z_i = (h_r(θ_i), θ_i, h_r'(θ_i), h_r''(θ_i)) (13 numbers; q = H⁻¹[h_r; θ], q̇ = λ θ̇ with
/// λ = H⁻¹[h_r'; 1], eq. (40)) and of θ̇_i², and everything on the manifold is affine in θ̇²:
///   θ̈ = a θ̇² + b   (the unactuated row of eq. (3), solved for θ̈ with q̈ = λ θ̈ + λ' θ̇²),
///   u = u₂ θ̇² + u₀ (eq. (5)), F1 = F₂ θ̇² + F₀ (the stance-foot rows of the augmented model).
/// The sample physics is one function of z_i written for any scalar; its 13 × 20 Jacobian comes
/// from forward AD (hybrid::Dual) and is chained with ∂z_i/∂p, which the Bernstein basis gives in
/// closed form. The step then needs only sums over samples:
///   V0 by the composite trapezoid (eq. (56)), δ0 = 1 − m r2x ẏ_com/L1⁻ from the conservation of
///   the angular momentum about the impacting foot (eqs. (18)-(19), (58)), L1⁻* (eq. (60)),
///   L1(θ_i) (eq. (55)), θ̇_i = f_θ L1, t(θ_i) by the trapezoid of eq. (57), the actuator
///   energies (eqs. (36), (75)-(79); trapezoid in time with linear interpolation of the zero
///   crossings of the power, Sec. 3.1), the impact impulse F̂2 = m (v_com⁺ − v_com⁻) and the
///   lift-off velocity of the old stance foot.
/// These run in forward AD over all p, so f, c and their Jacobians are exact to rounding.
///
/// Impact invariance: α_0, α_1 and θ⁺ follow from α_M, α_{M−1}, θ⁻ (eqs. (41)-(42)) through the
/// biped's plastic impact; their derivatives use the impact's exact Jacobian.
///
/// Passive forces (elastic couplings, clutch, joint damping; elastic_coupling.hpp) are internal:
/// they do not change the zero dynamics (no torque about the stance foot) nor F1, only the
/// torques, u = u_rigid − τ_p,J.
///
/// Where an iterate has no limit cycle (δ0² ≥ 1, V0(θ⁻) ≤ 0, or L1 reaching zero inside the step),
/// the values use floored radicands (documented at each constraint) so that the solver sees finite
/// numbers and the violated existence constraints; such an iterate is never reported feasible.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "stride/models/bauer/coupling_set.hpp"
#include "stride/models/bauer/elastic_coupling.hpp"
#include "stride/models/bauer/energy.hpp"
#include "stride/models/hzd/five_link_walker.hpp"
#include "stride/models/multibody/five_link_biped.hpp"

namespace stride::models::bauer {

namespace detail {
class StepEvaluator;
}

/// The problem at one speed.
struct GaitProblemSpec {
  std::shared_ptr<const multibody::FiveLinkBiped> biped;  ///< null: Bauer2016 Table 1
  CouplingSet couplings;                                  ///< passive forces (none by default)
  ActuatorModel actuator;                                 ///< c_stat (Table 1)
  double friction = 0.6;                                  ///< μ0 (Table 1)
  int degree = 21;                                        ///< n_α (Table 1)
  int n_theta = 401;                                      ///< n_θ (Table 2)
  double target_speed = 1.0;                              ///< v̄ [m/s], eq. (67)
  /// The step must keep |L1| ≥ momentum_margin · |L1⁻*| (the robot does not stall; a strict
  /// version of L1(θ)² > 0 in eq. (55)).
  double momentum_margin = 0.1;
  double min_phase_span = 0.05;      ///< θ⁺ − θ⁻ ≥ this [rad] (θ strictly decreasing, eq. (8))
  double max_impact_factor = 0.999;  ///< δ0² ≤ this (a stable fixed point, eq. (61))
  /// Design margins on the contact conditions, so that the optimum does not lie ON the full
  /// model's failure guards (a verification started on the orbit would then graze them):
  /// F1y ≥ normal_force_margin · m g, |F1x| ≤ (μ0 − friction_margin) F1y (also for F̂2), and the
  /// old stance foot lifting off at ṙ2y(θ⁺) ≥ liftoff_margin [m/s]. Zero gives eqs. (69)-(71)
  /// exactly.
  double normal_force_margin = 0.01;
  double friction_margin = 0.01;
  double liftoff_margin = 0.02;
  /// The swing foot stays above clearance_margin · 4 s (1 − s) [m] at the samples (s the step
  /// fraction): zero at touchdown and lift-off, the margin at mid-step, so that the continuous
  /// foot path between samples does not scuff the ground (eq. (72) asks r2y ≥ 0 at the samples).
  double clearance_margin = 0.002;
  /// Knees at most −knee_margin [rad] (eq. (73) asks q3, q4 ≤ 0): a straight stance knee at the
  /// constraint would read as hyperextension of the SLSQP tolerance in the full-model check.
  double knee_margin = 1e-4;
  /// \throws std::invalid_argument on a degree < 3, n_θ < 3, non-positive speed, μ0 < 0, margins
  ///         out of range, or invalid couplings/actuator.
  void validate() const;
};

/// The inequality constraints c ≤ 0, in this order (forces in units of the weight m g, impulses
/// in m g·s, heights in m, velocities in m/s, angles in rad):
///   n   margin − F1y/(mg)                 unilateral stance contact, eq. (69)
///   2n  (±F1x − μ' F1y)/(mg)              friction, eq. (70), μ' = μ0 − friction_margin
///   n−2 h(s) − r2y at the interior samples no ground penetration, eq. (72), h = clearance profile
///   2n  q3 + knee_margin, q4 + knee_margin  no knee hyperextension, eq. (73)
///   3   −F̂2y, ±F̂2x − μ' F̂2y              the impact impulse, eqs. (69)-(70)
///   1   liftoff_margin − ṙ2y(θ⁺)           the old stance foot lifts off, eq. (71)
///   2   δ0² − max_impact_factor, −δ0      a stable fixed point exists, L1 keeps its sign, eqs. (58)-(61)
///   1   (1e-6 − V0(θ⁻))/|V0 scale|         the step gains momentum, eq. (60)
///   n   margin² − L1(θ_i)²/L1⁻*²           the step completes, eq. (55)
///   n   −f_θ(θ_i) scaled                   θ̇ ≠ 0 on the manifold (f_θ > 0)
///   1   min_phase_span − (θ⁺ − θ⁻)
/// and the equalities (eqs. (67)-(68)): v̄ − r2x(θ⁻)/t(θ⁻) [m/s], r2y(θ⁻) [m].
struct GaitConstraintLayout {
  int unilateral = 0, friction = 0, clearance = 0, knees = 0, impulse = 0, liftoff = 0, impact_factor = 0,
      potential = 0, momentum = 0, phase_rate = 0, phase_span = 0;  ///< first row of each block
  int num_inequality = 0;
  int num_equality = 2;
  /// The name of inequality row r ("unilateral[17]", "knees[3]", ...).
  [[nodiscard]] std::string name(int row) const;
};

/// Every quantity of one gait's limit cycle (double).
struct GaitValues {
  hzd::HzdGait gait;  ///< full coefficients α_0 … α_M and θ±
  double delta0 = 0, v0_minus = 0, v0_min = 0;
  double l1_star = 0;         ///< L1⁻* (negative) [kg m²/s]
  bool cycle_exists = false;  ///< δ0² < 1, V0(θ⁻) > 0 and L1² > 0 on every sample (unfloored)
  double step_length = 0, step_time = 0, speed = 0;
  Eigen::VectorXd theta, time, l1, theta_dot;         ///< per sample (n_θ)
  Eigen::MatrixXd q;                                  ///< Bauer coordinates q1..q5 (5 × n_θ) [rad]
  Eigen::MatrixXd qd;                                 ///< joint velocities q̇1..q̇4 (4 × n_θ) [rad/s]
  Eigen::MatrixXd u;                                  ///< joint torques (4 × n_θ) [N m], couplings included
  Eigen::MatrixXd stance_force;                       ///< F1 (2 × n_θ) [N], ground on robot, y up
  Eigen::MatrixXd swing_foot;                         ///< r2 (2 × n_θ) [m] from the stance foot
  Eigen::Vector2d impulse = Eigen::Vector2d::Zero();  ///< F̂2 [N s]
  double liftoff_velocity = 0;                        ///< ṙ2y(θ⁺) of the old stance foot [m/s]
  double kinetic_plus = 0, kinetic_minus = 0;         ///< E_kin(θ⁺), E_kin(θ⁻) [J]
  SpecificEnergies<double> energies;                  ///< c_T, e_mech±, e_imp, e_stat (eqs. (75)-(79))
  Eigen::VectorXd inequality, equality;               ///< the constraints (layout above)
  [[nodiscard]] double max_violation() const;
};

/// f, c and (on request) exact Jacobians for a solver.
struct GaitProblemOutput {
  double objective = 0;  ///< c_T
  Eigen::VectorXd gradient;
  Eigen::VectorXd inequality, equality;
  Eigen::MatrixXd inequality_jacobian, equality_jacobian;
};

/// The problem (immutable after construction; evaluations are independent and thread-safe).
class GaitProblem {
 public:
  /// \throws std::invalid_argument on an invalid spec.
  explicit GaitProblem(GaitProblemSpec spec);

  [[nodiscard]] const GaitProblemSpec& spec() const { return spec_; }
  [[nodiscard]] const multibody::FiveLinkBiped& biped() const { return *spec_.biped; }
  [[nodiscard]] int num_parameters() const { return 4 * (spec_.degree - 1) + 1; }
  [[nodiscard]] const GaitConstraintLayout& layout() const { return layout_; }

  /// p from a gait of the same degree (α_2 … α_M column by column, then θ⁻), or of a lower
  /// degree (elevated exactly to `degree` first). \throws std::invalid_argument on a higher
  /// degree or a malformed gait.
  [[nodiscard]] Eigen::VectorXd parameters(const hzd::HzdGait& gait) const;
  /// The impact-invariant gait of p (eqs. (41)-(43)). \throws std::invalid_argument on a wrong size.
  [[nodiscard]] hzd::HzdGait gait(const Eigen::VectorXd& p) const;
  /// All quantities at p. \throws std::invalid_argument on a wrong size or non-finite p.
  [[nodiscard]] GaitValues evaluate(const Eigen::VectorXd& p) const;
  /// Objective and constraints, with exact Jacobians when `derivatives` is set.
  void evaluate(const Eigen::VectorXd& p, bool derivatives, GaitProblemOutput& out) const;

 private:
  GaitProblemSpec spec_;
  GaitConstraintLayout layout_;
  std::shared_ptr<const detail::StepEvaluator> step_;  // immutable, shared by copies
};

/// Bézier degree elevation (exact): the coefficients of the same curve at degree `degree`.
/// \throws std::invalid_argument if `degree` is below the curve's.
Eigen::MatrixXd elevate_bezier(const Eigen::MatrixXd& alpha, int degree);

}  // namespace stride::models::bauer
