#pragma once
/// \file farrell_study.hpp
/// The Farrell reproduction (Secs. V-VI, Tables II-III): RABBIT with massless feet and linear
/// ankle springs under time-scaling control, walking at 1.25 m/s. Every gait is found by SLSQP
/// with exact gradients on the closed-form zero dynamics (models/rabbit/gait_problem.hpp), then
/// verified on the full 12-state closed loop (studies/farrell_verification.hpp): fixed point at
/// s = 0, all multipliers by both monodromy methods, contact and FRI conditions along the orbit.
///
/// Cases (Farrell Sec. VI): the nominal no-spring optimum; Case 1, that motion with springs
/// K ∈ {25, 50, 75} N m/rad and q0 ∈ {3.2, 3.3, 3.4} rad added (speed, cost and foot size change);
/// Case 2, the motion re-optimized for each spring of Table II; Case 3, spring and motion
/// optimized together for maximum foot sizes 5…30 cm (Table III); and the no-spring optima at
/// 0.75, 1, 1.25 and 1.5 m/s for the q_a ranges of Sec. VI.
///
/// Cost of standing. C_s = (V_m/K_t) Γ_sᵀΓ_s (Sec. V-C). RABBIT's motor voltage and torque
/// constant are not in the paper, so V_m/K_t is calibrated once on Table II's no-spring row
/// (C_s = 563 J/s) with our no-spring optimum's Γ_s; every other C_s is then a prediction. The
/// report says so, and the no-spring C_s is not a claim. The same factor prices walking in the
/// Joule reading of C_w (FarrellStudyOptions::objective), so the no-spring C_w is a prediction too.

#include <optional>
#include <string>
#include <vector>

#include "stride/analysis/nonlinear_program.hpp"
#include "stride/models/rabbit/gait_problem.hpp"
#include "stride/studies/claim.hpp"
#include "stride/studies/farrell_verification.hpp"
#include "stride/studies/solver.hpp"

namespace stride::studies {

/// One spring of the study (K = 0: none).
struct FarrellSpring {
  double stiffness = 0.0;  ///< K [N m/rad]
  double offset = 3.3;     ///< q0 [rad]
};

/// Validated input of run_farrell_study.
struct FarrellStudyOptions {
  std::string scenario = "farrell";
  double speed = 1.25;  ///< average walking speed of Tables II-III [m/s]
  /// Speeds of the q_a ranges of Sec. VI (no spring) [m/s].
  std::vector<double> range_speeds{0.75, 1.0, 1.25, 1.5};
  /// Table II's springs (Case 1 adds them to the nominal motion, Case 2 re-optimizes).
  std::vector<FarrellSpring> springs{{25, 3.3}, {50, 3.3}, {75, 3.3}, {50, 3.2}, {50, 3.4}};
  /// Case 1's extra springs for the trends in q0 (K ∈ {25, 50, 75} × q0 ∈ {3.2, 3.3, 3.4}).
  bool case1_grid = true;
  /// Table III's maximum foot sizes [m].
  std::vector<double> foot_sizes{0.05, 0.10, 0.15, 0.20, 0.25, 0.30};
  int n_samples = 101;  ///< samples of s per step (gait_problem.hpp)
  analysis::NlpOptions nlp = default_nlp();
  bool verify = true;  ///< full-model verification of every gait
  /// Full-model settings; Newton to 1e-8 (the map's noise floor at rtol 1e-10 is ~1e-10-1e-9).
  FarrellVerificationOptions verification = default_verification();
  static FarrellVerificationOptions default_verification() {
    FarrellVerificationOptions v;
    v.newton_tolerance = 1e-8;
    return v;
  }
  /// The reading of the cost of walking, optimized and reported as C_w (gait_problem.hpp,
  /// WalkingCost): 0 = eq. (31) as printed, (1/d)∫|Γᵀq̇|dt; 1 = (1/d)∫Σ|Γ_i q̇_i|dt; 2 (default) =
  /// the Joule reading (V_m/K_t)(1/d)∫ΓᵀΓdt with the V_m/K_t calibrated on standing. Sec. V-B
  /// says the cost is "proportional to" the motors' Joule loss and Sec. V-C prices standing as
  /// (V_m/K_t)Γ_sᵀΓ_s; eq. (31) as printed lets the joints trade energy for free (its optimum is
  /// ~5-9 J/m, near the impact loss). The printed reading is reported beside it for every gait.
  int objective = 2;
  /// ω of the smooth PD-law cross-check of every gait [rad/s] (0: none).
  double smooth_omega = 40.0;
  /// Table II's no-spring standing cost, the calibration of V_m/K_t [J/s].
  double standing_calibration = 563.0;

  static analysis::NlpOptions default_nlp() {
    analysis::NlpOptions o;
    o.max_evaluations = 400;
    o.ftol_rel = 1e-10;
    o.xtol_rel = 1e-10;
    o.constraint_tolerance = 1e-7;
    return o;
  }
  /// \throws std::invalid_argument naming the offending option.
  void validate() const;
  void validate_settings() const { validate(); }
};

/// One gait of the study and what it gives.
struct FarrellGait {
  std::string id;     ///< claim-id part: "nominal", "case2.k50_q3p3", "case3.l15", "speed.v1p25"
  std::string label;  ///< for people
  FarrellSpring spring;
  std::optional<double> foot_limit;  ///< l_max [m] (Case 3)
  bool optimized = false;            ///< false: Case 1 (the nominal motion, a new spring)
  std::string start;                 ///< where the solve started
  analysis::NlpResult nlp;           ///< (optimized gaits)
  bool feasible = false;             ///< the gait exists and meets every constraint
  std::string failure;               ///< why not, when not
  Eigen::VectorXd parameters;        ///< the 15 (or 17) parameters
  models::rabbit::ReferenceMotion reference;
  models::rabbit::GaitProfile<double> profile;  ///< closed form along the step
  double cw = 0;          ///< C_w in the study's reading (FarrellStudyOptions::objective) [J/m]
  double cw_printed = 0;  ///< eq. (31) as printed, (1/d)∫|Γᵀq̇|dt [J/m]
  double cs = 0;          ///< C_s = (V_m/K_t) Γ_sᵀΓ_s [J/s]
  double delta_sq = 0;    ///< δ² (eq. (23) squared)
  double zeta_star = 0;   ///< ζ*(0), eq. (26) [J]
  double foot_size = 0;   ///< required foot size max |l| (eq. (7)) [m]
  double fri_mean = 0;    ///< time average of l over the step [m]
  std::optional<FarrellVerification> verification;  ///< with the paper's finite-time law
  /// The same reference under a smooth PD law (K_P = ω² I, K_D = 2ω I, ω = smooth_omega), where
  /// the variational monodromy applies: both methods, and the zero-dynamics multiplier (which does
  /// not depend on the law) from the variational equations.
  std::optional<FarrellVerification> smooth_verification;
  double seconds = 0;  ///< wall time of its solve and verification [s]
};

/// Everything the study computed.
struct FarrellStudyResult {
  double standing_factor = 0;  ///< V_m/K_t [J/s per (N m)²], calibrated on Table II (file comment)
  FarrellGait nominal;         ///< no spring, 1.25 m/s
  std::vector<FarrellGait> case1, case2, case3, speeds;
  /// ζ map of the nominal gait with the K = 50, q0 = 3.3 spring (Case 2): ζ_k(0), the closed-form
  /// φ(ζ) (eq. (25)) and the full model's return.
  std::vector<double> zeta0, zeta_closed, zeta_full;
  std::vector<Claim> claims;
  std::vector<SolverUse> solver_uses;
  double seconds = 0;
  [[nodiscard]] const FarrellGait* find(const std::string& id) const;
};

/// Runs the study. \throws std::invalid_argument for invalid options.
FarrellStudyResult run_farrell_study(const FarrellStudyOptions& options);

/// A number as a claim-id token with `decimals` decimals, trailing zeros dropped and '.' as 'p'
/// (25 → "25", 3.3 → "3p3", 1.25 → "1p25").
std::string farrell_token(double value, int decimals);

/// The claims of a computed study (farrell_claims.cpp).
std::vector<Claim> farrell_claims(const FarrellStudyResult& result, const FarrellStudyOptions& options);

}  // namespace stride::studies
