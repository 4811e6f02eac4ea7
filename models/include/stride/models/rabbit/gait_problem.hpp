#pragma once
/// \file gait_problem.hpp
/// Farrell's gait optimization (Sec. V-B): objective, constraints and exact Jacobians for SLSQP
/// (the solve itself is studies/farrell_gait_solve.hpp): minimize the cost of walking C_w (eq. (31)) over the
/// 15 parameters of the reference motion (Sec. V-A, gait_design.hpp), or over 17 with the ankle spring K, q0
/// free (Case 3, Sec. VI-C), subject to, at every sample s_i of the step (zero_dynamics.hpp):
///
/// The paper's constraints (Sec. V-B, Sec. IV, Sec. VI-C):
///   R_z ≥ 100 N; |R_x| ≤ (2/3) R_z; 0 ≤ q_5f ≤ 15° (box; q_5i = q_5f by eq. (30));
///   0.6 ≤ z_hf ≤ 0.78 m and 0.1 ≤ x_P − x_A ≤ 0.8 m (box); existence and stability (eqs. (22),
///   (27), (28)): I(s_i) ≥ I_min > 0, ζ*(0) ≥ (1 + margin) V(s_i) + ζ_min, V(1) ≤ −V_margin (with
///   δ² < 1 this is the radicand of eq. (27) being positive), δ² ≤ 1 − margin; the average speed
///   equals the target (equality); Case 3: −l_max ≤ l(s_i) ≤ l_max (eq. (7), written
///   ±K (q_a − q0) − l_max R_z ≤ 0, no division), 0 ≤ K ≤ 100 N m/rad, 3 ≤ q0 ≤ 5 rad (box).
/// Our additions ("the paper's reference motions are physically valid", Sec. III-A asks the swing
/// foot to be above the ground for 0 < s < 1): the swing ankle above clearance·sin(π s) at the
/// interior samples; no knee hyperextension (q2, q4 ≥ knee_min at the samples); both legs
/// reachable at impact (|hip − A|, |hip − P| ≤ 0.8 m − reach_margin), so that the inverse
/// kinematics of q_f exists (the evaluation clamps it otherwise, and this row is violated).
///
/// Derivatives: forward AD with a fixed 17-vector (`GaitAutoDiff`) through
/// `reference_from_parameters` (atan2, acos, the impact map E Δ(q_f)) and `evaluate_gait`, so f, c
/// and their Jacobians are exact to rounding (tested against central differences).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "stride/models/rabbit/gait_design.hpp"
#include "stride/models/rabbit/rabbit_model.hpp"
#include "stride/models/rabbit/zero_dynamics.hpp"

namespace stride::models::rabbit {

/// The objective: eq. (31) literally, or one of the variants of GaitProfile (for comparison).
/// Observed (1.25 m/s, K = 0, default options): the literal |Γᵀ q̇| lets joints exchange energy for
/// free, so its optimum approaches the impact loss per metre (≈ 5 J/m, local optima 4.7-10 J/m);
/// the sum of joint powers gives ≈ 55 J/m; ∫ΓᵀΓ dt gives a unique optimum (all 12 family seeds)
/// that, times c = V_m/K_t calibrated on C_s = c Γ_sᵀΓ_s = 563 J/s (Table II) at that gait, is
/// ≈ 190 J/m, near Table II's 184 J/m: the paper's "proportional to the Joule loss" reading.
enum class WalkingCost {
  kTotalPower,     ///< C_w = (1/d) ∫ |Γᵀ q̇| dt, eq. (31) as printed [J/m]
  kJointPowers,    ///< (1/d) ∫ Σ_i |Γ_i q̇_i| dt [J/m]
  kTorqueSquared,  ///< (1/d) ∫ ΓᵀΓ dt [N² m² s/m] (Joule losses up to a motor constant)
};

/// Settings of Farrell's optimization (SI units; the paper's values as defaults).
struct FarrellGaitOptions {
  double target_speed = 1.25;  ///< average speed [m/s] (Tables II-III)
  /// Case 3: K and q0 are optimized (p gets 17 entries); otherwise the model's spring is fixed.
  bool free_spring = false;
  double foot_size = 0.0;           ///< l_max [m] of eq. (7) (Case 3, Table III); 0: no FRI constraint
  int n_samples = 101;              ///< samples of s (zero_dynamics.hpp)
  double min_normal_force = 100.0;  ///< R_z ≥ this [N] (Sec. V-B)
  double max_friction = 2.0 / 3.0;  ///< |R_x/R_z| ≤ this (Sec. V-B)
  double min_inertia = 1.0;         ///< I(s) ≥ this [kg m²] (a strict I > 0; the seed has I ≥ 5)
  double potential_margin = 0.05;   ///< ζ*(0) ≥ (1 + this) V(s) + min_zeta (eq. (22) with a margin)
  double min_zeta = 5.0;  ///< ζ(s) ≥ this [kg² m⁴/s²]: ṡ stays away from 0 (ζ ≈ 600 on gaits)
  double min_potential_drop = 1.0;              ///< V(1) ≤ −this [kg² m⁴/s²] (eq. (27) radicand > 0)
  double stability_margin = 0.02;               ///< δ² ≤ 1 − this (eq. (28))
  double clearance = 0.01;                      ///< swing ankle ≥ clearance·sin(π s) [m] (our addition)
  double knee_min = 0.0;                        ///< q2, q4 ≥ this [rad] (our addition)
  double reach_margin = 0.005;                  ///< leg reach ≤ 0.8 m − this at impact [m] (our addition)
  WalkingCost cost = WalkingCost::kTotalPower;  ///< the objective (default: eq. (31) literally)
  double objective_scale = 0.01;                ///< the program minimizes objective_scale·cost
  /// Box of the 15 gait parameters (gait_index order) and of K, q0 (Case 3).
  Eigen::VectorXd lower = default_lower(), upper = default_upper();
  /// The defaults: q_int within ±1.2 rad of a straight leg / [0, 2] rad knees / |q5| ≤ 0.5 rad,
  /// 0.1 ≤ step ≤ 0.8 m, −0.2 ≤ x_hf ≤ 0.8 m, 0.6 ≤ z_hf ≤ 0.78 m, 0 ≤ q_5f ≤ 15°,
  /// |dq_f/ds| ≤ 8 rad, 0.3 ≤ α ≤ 3, 0 ≤ K ≤ 100 N m/rad, 3 ≤ q0 ≤ 5 rad (Sec. V-B, VI-C).
  static Eigen::VectorXd default_lower();
  static Eigen::VectorXd default_upper();
  /// \throws std::invalid_argument on non-positive speed, n_samples < 5, negative margins or
  ///   foot size, or bounds not of size 17 with lower ≤ upper.
  void validate() const;
};

/// First rows of the constraint blocks (inequalities c ≤ 0, scaled as documented per block).
struct FarrellConstraintLayout {
  int n = 0;          ///< samples
  int normal = 0;     ///< n rows (R_min − R_z)/(m g)
  int friction = 0;   ///< 2n rows (±R_x − μ R_z)/(m g)
  int inertia = 0;    ///< n rows (I_min − I)/I_min
  int zeta = 0;       ///< n rows ((1 + margin) V + ζ_min − ζ*)/100 kg² m⁴/s²
  int potential = 0;  ///< 1 row (V(1) + drop)/100 kg² m⁴/s²
  int stability = 0;  ///< 1 row δ² − (1 − margin)
  int clearance = 0;  ///< n − 2 rows (clearance sin(π s) − z_P)/0.01 m, interior samples
  int knees = 0;      ///< 2n rows (knee_min − q2), (knee_min − q4) [rad]
  int reach = 0;      ///< 2 rows (|H − A|² − r²), (|H − P|² − r²) [m²], r = 0.8 − margin
  int fri = 0;        ///< 2n rows (±K (q_a − q0) − l_max R_z)/(0.1 m · m g) (only with a foot size)
  int num_inequality = 0;
  int num_equality = 1;  ///< (v − v_target) [m/s]
  /// "normal[17]", "stability", "speed" (equality row -1) ...
  [[nodiscard]] std::string name(int row) const;
};

/// One evaluation of the program (the fields of analysis::NlpEvaluation, which the studies layer
/// fills from it: models do not depend on analysis).
struct FarrellGaitEvaluation {
  double objective = 0.0;               ///< objective_scale · cost
  Eigen::VectorXd gradient;             ///< ∂f/∂p (with derivatives)
  Eigen::VectorXd inequality;           ///< c_I (layout order), feasible when ≤ 0
  Eigen::MatrixXd inequality_jacobian;  ///< ∂c_I/∂p (with derivatives)
  Eigen::VectorXd equality;             ///< c_E
  Eigen::MatrixXd equality_jacobian;    ///< ∂c_E/∂p (with derivatives)
};

/// A point of the problem in double: the profile and the constraint values.
struct FarrellGaitValues {
  GaitProfile<double> profile;
  double cost = 0;             ///< the objective's cost (FarrellGaitOptions::cost), unscaled
  Eigen::VectorXd inequality;  ///< c_I (layout order), feasible when ≤ 0
  Eigen::VectorXd equality;    ///< c_E
  double max_violation = 0;    ///< max(max c_I⁺, max |c_E|)
  int worst_row = -1;          ///< the most violated inequality row (−1: none, or the equality)
};

/// Farrell's optimization problem for one model (its spring fixed unless free_spring).
class FarrellGaitProblem {
 public:
  /// \throws std::invalid_argument on invalid options.
  FarrellGaitProblem(RabbitModel model, FarrellGaitOptions options = {});

  [[nodiscard]] const FarrellGaitOptions& options() const { return options_; }
  [[nodiscard]] const RabbitModel& model() const { return model_; }
  [[nodiscard]] const FarrellConstraintLayout& layout() const { return layout_; }
  /// 15, or 17 with free_spring.
  [[nodiscard]] int num_parameters() const {
    return options_.free_spring ? kMaxGaitParameters : kNumGaitParameters;
  }
  /// One evaluation at p (values; objective gradient and Jacobians by AD when `derivatives`).
  /// \throws std::invalid_argument on a p of the wrong size or non-finite.
  void evaluate(const Eigen::VectorXd& p, bool derivatives, FarrellGaitEvaluation& out) const;
  /// The double profile (with Γ_sᵀΓ_s) and constraint values at p.
  [[nodiscard]] FarrellGaitValues values(const Eigen::VectorXd& p) const;
  /// p of size 15 extended to num_parameters() with the model's K, q0 (clamped to the box), or p.
  [[nodiscard]] Eigen::VectorXd extend(const Eigen::VectorXd& p) const;

 private:
  template <class S>
  void constraints(const VectorS<S>& p, const GaitProfile<S>& g, std::vector<S>& ineq,
                   std::vector<S>& eq) const;
  RabbitModel model_;
  FarrellGaitOptions options_;
  FarrellConstraintLayout layout_;
};

}  // namespace stride::models::rabbit
