#pragma once
/// \file bauer_study.hpp
/// The Bauer2016 reproduction (Secs. 3.1, 4.1, 4.4): optimal HZD gaits of the 80 kg 5-link robot
/// from 0.3 to 2.3 m/s without elastic coupling and with the linear shank–shank coupling ls_ls at
/// the paper's optimum (k = 2250 N m/rad, i = 0.364), each gait found by SLSQP with exact
/// gradients (models/bauer/gait_problem.hpp, analysis/nonlinear_program.hpp), warm-started from
/// the neighbouring speed, then verified on the full 10-state model (fixed point, all
/// multipliers, contact conditions along the orbit, basin edges by bisection), and at 0.3, 1.3
/// and 2.3 m/s a two-dimensional slice of the full model's basin (L1⁻ × swing-hip rate error).
///
/// Claims (ids bauer.<config>.*, tolerances fixed here before any comparison; Sec. 4.1 numbers
/// of the paper): the mean c̄_T and ē_stat over the 10 midpoints 0.4 … 2.2 m/s (eq. (74)), the
/// savings, step length, trunk inclination and sway, knee braking range, the energy shares at
/// 2.3 m/s, f_SM0 (eq. (81)) and f_DS/f_SM0, δ0² < 1 at every speed (full model), and the minimum
/// relative basin size with coupling.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "stride/analysis/nonlinear_program.hpp"
#include "stride/models/bauer/gait_problem.hpp"
#include "stride/studies/claim.hpp"
#include "stride/studies/hzd_verification.hpp"
#include "stride/studies/solver.hpp"

namespace stride::studies {

/// One robot of the study: a claim-id prefix and its couplings.
struct BauerConfiguration {
  std::string id;     ///< "noec", "lsls", ...
  std::string label;  ///< for people: "without coupling", "ls_ls k=2250 i=0.364"
  models::bauer::CouplingSet couplings;
};

/// The two robots of Bauer2016 Sec. 4.1.
std::vector<BauerConfiguration> bauer_paper_configurations();
/// 0.3, 0.4, 0.6, …, 2.2, 2.3 m/s: the 10 midpoints of eq. (74), the ends of the range, and
/// 1.3 m/s (the middle speed of the stick figures, Figs. 7 and 13).
std::vector<double> bauer_paper_speeds();

/// Validated input of run_bauer_study.
struct BauerStudyOptions {
  static analysis::NlpOptions default_nlp() {
    analysis::NlpOptions o;
    o.max_evaluations = 500;
    o.ftol_rel = 1e-9;
    o.xtol_rel = 1e-9;
    o.constraint_tolerance = 1e-6;
    return o;
  }
  static HzdVerificationOptions default_verification() {
    HzdVerificationOptions v;
    v.orbit_tolerances.rtol = 1e-11;
    v.basin_tolerances.rtol = 1e-8;
    v.orbit_newton_tolerance = 1e-8;  // the map's noise floor at rtol 1e-11 is ~1e-9
    v.orbit_guess = 1.0;  // on the orbit: the optimum's contact margins are small (gait_problem.hpp)
    // δ0² up to 0.995 with coupling: a sample needs ~1000 returns to reach 1e-4 of L1*; count it
    // as converged once its deviation has shrunk by 10 % without a fall (hzd_verification.hpp).
    v.basin_contraction = 0.9;
    // The closed-form basins reach from ~0.05 L1* to ~2 L1* (δ0² near 1, min V0 small): search
    // the full model's edges on [3 L1*, 0.02 L1*].
    v.basin_lower = 3.0;
    v.basin_upper = 0.02;
    return v;
  }
  std::string scenario = "bauer2016";
  std::vector<BauerConfiguration> configurations = bauer_paper_configurations();
  std::vector<double> speeds = bauer_paper_speeds();  ///< [m/s], increasing
  double start_speed = 1.0;  ///< the chain starts at the listed speed nearest this, from the test gait
  int degree = 21;           ///< n_α (Table 1)
  int n_theta = 401;         ///< n_θ (Table 2)
  /// SLSQP stopping rules: at most 500 evaluations per solve (SLSQP's BFGS converges linearly
  /// here; c_T then changes by < 0.1 % per 100 evaluations), constraints to 1e-6 in their scaled
  /// units (gait_problem.hpp: 0.8 mN per N of weight, µm, µrad, µm/s).
  analysis::NlpOptions nlp = default_nlp();
  /// When a warm start fails (no feasible point), retry through intermediate speeds: halve the
  /// speed step up to this many times (a continuation in v̄).
  int max_speed_halvings = 3;
  /// Multi-start: also re-solve every speed from the other configurations' optimum at that speed
  /// and keep the best feasible result (doubles the cost; off by default).
  bool cross_starts = false;
  bool verify = true;  ///< full-model verification of every optimized gait
  /// Its settings; the defaults deviate from the scenario's [solver] as the HZD scenarios do: the
  /// orbit and its monodromy at rtol 1e-11, the basin samples at 1e-8, Newton to 1e-8, and basin
  /// samples classified by contraction (0.9).
  HzdVerificationOptions verification = default_verification();
  /// PD gains of the full-model verification, K_P = ω² I, K_D = 2ω I (the paper gives none; the
  /// zero dynamics do not depend on them, the transverse multipliers do): ω = max(gain_omega,
  /// gain_periods / T) so that the tracking errors decay over ω T ≥ gain_periods before each
  /// impact, also for the short steps (T ≈ 0.11 s) of the coupled robot.
  double gain_omega = 20.0;  ///< [rad/s]
  double gain_periods = 5.0;
  /// Two-dimensional full-model basin slices (classify_hzd_slice, hzd_verification.hpp; Stride
  /// issue 14, Bauer2016 Sec. 4.4), computed after the verification at these speeds [m/s] for
  /// every configuration whose gait was verified and whose full-model orbit converged: L1⁻ ×
  /// swing-hip velocity offset on the impact section, by the verification's basin rules
  /// (basin_steps, basin_tolerance, basin_contraction, max_return_time, basin tolerances).
  std::vector<double> slice_speeds{0.3, 1.3, 2.3};
  /// Grid points per axis, odd so that offset 0 and the middle column are on the grid (0: no
  /// slices). The L1⁻ axis spans the full model's 1-D basin edges widened by a fifth of their
  /// width on each side (the verification's search interval without edges). The default 21 (6 ×
  /// 441 samples) adds 40 s to the study (measured on 2 shared cores: 304 s → 362 s in all).
  int slice_resolution = 21;
  double slice_offset = 5.0;  ///< the offset axis is [−slice_offset, slice_offset] [rad/s]
  int threads = 0;            ///< 0: all cores
  /// \throws std::invalid_argument naming the offending option.
  void validate() const;
  /// validate() (every option is a setting; kept for the study registry).
  void validate_settings() const { validate(); }
};

/// The optimized gait at one speed and everything derived from it.
struct BauerSpeedResult {
  double speed = 0;         ///< target v̄ [m/s]
  analysis::NlpResult nlp;  ///< the kept solve
  std::string start;        ///< where its start came from ("test gait", "warm 1.2 m/s", ...)
  int solves = 0;           ///< solves tried at this speed (multi-start)
  double seconds = 0;       ///< wall time of the solves [s]
  /// The kept point has a limit cycle and meets every constraint (to 10× the NLP tolerance);
  /// `nlp.status` says whether SLSQP converged or stopped at its evaluation cap.
  bool feasible = false;
  models::bauer::GaitValues gait;  ///< the limit cycle (n_θ samples)
  // Derived, Bauer2016 Sec. 4.1 (angles in degrees):
  double trunk_max_deg = 0;   ///< max forward trunk inclination −q5 over the step
  double trunk_sway_deg = 0;  ///< max q5 − min q5
  double knee_brake_deg = 0;  ///< q3(θ⁺) − min q3 (stance knee braking range)
  double f_sm0 = 0;           ///< swing-leg eigenfrequency, eq. (81) [Hz]
  double f_ds = 0;            ///< double-step frequency 1/(2 T) [Hz]
  double delta0_sq = 0;       ///< closed-form multiplier δ0² (eq. (61), n_θ trapezoid)
  /// Stick-figure frames at 7 equidistant times of the step (Figs. 7, 13): stance foot, stance
  /// knee, hip, head, swing knee, swing foot [m], stance foot at the origin.
  std::vector<std::array<Eigen::Vector2d, 6>> frames;
  std::optional<HzdVerification> verification;  ///< full model (when verify)
  /// Full model: the multiplier nearest the closed-form δ0² (the zero dynamics'; Bauer2016 Fig. 25
  /// compares this one) and the largest |λ| of all (the transverse ones under the PD gains,
  /// ω = 20 rad/s, ζ = 1: they decide whether the full closed loop is stable at all).
  std::optional<double> zd_multiplier, max_abs_multiplier;
  double gain_omega = 0;  ///< ω of the verification's PD gains [rad/s]
  /// The basin slice at this speed (BauerStudyOptions::slice_speeds); empty when not computed.
  std::optional<HzdBasinSlice> slice;
};

/// One robot over all speeds.
struct BauerConfigurationResult {
  BauerConfiguration configuration;
  std::vector<BauerSpeedResult> speeds;  ///< in the order of the options' speeds
  std::optional<double> ct_mean,
      estat_mean;  ///< over the midpoints 0.4 … 2.2 (eq. (74)); empty if one failed
  [[nodiscard]] const BauerSpeedResult* at(double speed) const;
};

/// Everything the study computed.
struct BauerStudyResult {
  std::vector<BauerConfigurationResult> configurations;
  std::vector<Claim> claims;
  std::vector<SolverUse> solver_uses;
  double seconds = 0;  ///< wall time of the whole study [s]
  [[nodiscard]] const BauerConfigurationResult* find(const std::string& id) const;
};

/// Optimizes one gait from p0 (SLSQP) and evaluates the result; `feasible` as in BauerSpeedResult.
struct BauerGaitSolve {
  analysis::NlpResult nlp;
  models::bauer::GaitValues gait;
  bool feasible = false;
};
BauerGaitSolve optimize_bauer_gait(const models::bauer::GaitProblem& problem, const Eigen::VectorXd& p0,
                                   const analysis::NlpOptions& options);

/// Runs the study. \throws std::invalid_argument for invalid options.
BauerStudyResult run_bauer_study(const BauerStudyOptions& options);

}  // namespace stride::studies
