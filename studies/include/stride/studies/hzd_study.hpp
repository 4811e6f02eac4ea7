#pragma once
/// \file hzd_study.hpp
/// The HZD cross-check study: for a 5-link walker's gait, the hybrid zero dynamics in closed form
/// (Bauer2016 eqs. (53)-(65)) against the full 10-state closed loop simulated by Stride — the
/// Poincaré map at the impact with both monodromy methods, the transverse multipliers against the
/// PD gains, the contact checks (eqs. (21)-(24)) along the orbit and along a given run, and the
/// basin along L1⁻ on the zero-dynamics manifold by full-model simulation.
///
/// Claims (tolerances fixed here, before any comparison; "paper" is the closed form):
///   hzd.<robot>.delta0_sq  δ0² (eq. (61)) vs the full model's dominant Floquet multiplier, 1e-6
///   hzd.<robot>.l1_star    L1* (eq. (60), adaptive quadrature) vs L1 of the full fixed point, 1e-8
///   hzd.<robot>.basin_rel  s_B (eqs. (62)-(65)) vs the full-model extent along L1⁻ between the
///                          bisected edges (verify_hzd_gait), tolerance 2 · edge_tolerance relative
///                          to s_B (each edge is a bracket midpoint, within edge_tolerance/2 · |L1*|);
///                          the basin line (basin_points) is the figure's

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "stride/analysis/periodic_orbit.hpp"
#include "stride/hybrid/simulator.hpp"
#include "stride/models/hzd/walker_model.hpp"
#include "stride/studies/claim.hpp"
#include "stride/studies/hzd_verification.hpp"
#include "stride/studies/solver.hpp"

namespace stride::studies {

/// Validated input of run_hzd_study.
struct HzdStudyOptions {
  std::string scenario;             ///< name of the scenario (for the claims)
  std::string robot;                ///< "bauer" or "rabbit" (claim ids hzd.<robot>.*)
  models::hzd::WalkerModel model;   ///< the walker and its gait design
  double omega = 20.0;              ///< PD gain parameter of the model [rad/s] (for the notes)
  double zeta = 1.0;                ///< damping ratio of the PD gains
  hybrid::SimulatorOptions solver;  ///< the scenario's [solver]
  /// Deviations from `solver` (0: the scenario's): the orbit, its monodromy, the gain sweep and
  /// the contact check along the orbit; and the basin samples.
  ToleranceOverride orbit_tolerances, basin_tolerances;
  double orbit_newton_tolerance = 1e-10;  ///< Newton's tolerance on the chart residual
  int basin_points = 81;                  ///< L1⁻ values on the line
  double basin_lower = 1.5;               ///< line from basin_lower · L1* ...
  double basin_upper = 0.45;              ///< ... to basin_upper · L1* (L1* < 0)
  int basin_steps = 60;                   ///< returns per sample at most
  double basin_tolerance = 1e-4;          ///< converged when |L1 − L1*| ≤ this · |L1*|
  int basin_scan_points = 8;              ///< scan samples per side before the edges are bisected
  double edge_tolerance = 1e-3;           ///< width of each bisected edge bracket relative to |L1*|
  std::vector<double> gain_omegas{10.0, 20.0, 40.0};  ///< ω of the transverse-multiplier sweep
  int threads = 0;                                    ///< 0: all cores
  /// A run of the walker to check for contact violations (the scenario's), sampled every
  /// `run_sample_dt` seconds; may be null.
  const hybrid::SimulationResult* run = nullptr;
  double run_sample_dt = 0.01;
  /// The checks of the scalar settings alone (at scenario load, before the walker exists).
  /// \throws std::invalid_argument naming the offending option.
  void validate_settings() const;
  /// validate_settings plus the walker and the robot name.
  void validate() const;
};

/// The dominant and largest transverse multiplier for one gain ω.
struct HzdGainRow {
  double omega = 0.0;
  std::optional<double> dominant;
  double transverse = 0.0;
};

/// Everything the study computed.
struct HzdStudyResult {
  models::hzd::HzdSummary trapezoidal;    ///< closed form, Bauer2016 Table 2's n_θ = 401 rule
  models::hzd::HzdSummary adaptive;       ///< closed form, adaptive Gauss–Kronrod
  double l1_star = 0.0;                   ///< adaptive L1* [kg m²/s]
  analysis::PeriodicOrbit orbit;          ///< full model, both monodromy methods
  std::optional<double> full_l1;          ///< L1 at the full model's fixed point
  std::optional<double> full_multiplier;  ///< dominant multiplier, variational
  std::optional<double> fd_multiplier;    ///< dominant multiplier, finite differences
  Eigen::VectorXcd fd_eigenvalues;        ///< of the finite-difference monodromy, by |λ| descending
  std::vector<HzdGainRow> gains;
  std::optional<std::vector<models::multibody::ContactViolation>>
      orbit_violations;  ///< empty optional: no orbit
  std::optional<std::vector<models::multibody::ContactViolation>> run_violations;  ///< empty optional: no run
  std::vector<HzdBasinSample> basin;         ///< the basin line (grid of basin_points samples)
  std::optional<double> basin_lo, basin_hi;  ///< the converged run of grid points around L1*
  std::optional<double> basin_rel;           ///< (basin_hi − basin_lo) / |L1*|
  double grid_step = 0.0;
  /// The basin edges by scan and bisection (verify_hzd_gait; the claim's full-model numbers):
  /// bracket midpoints, their brackets {converged, not converged}, (hi − lo)/|L1*|, the samples
  /// used and the note (an edge at the search interval, a non-interval scan).
  std::optional<double> edge_lo, edge_hi, edge_rel;
  std::optional<std::array<double, 2>> lo_bracket, hi_bracket;
  std::string lo_cause, hi_cause;  ///< what ends the basin at each edge (HzdVerification)
  int edge_evaluations = 0;
  std::string edge_note;
  hybrid::Vector theta, v0, l1_path;  ///< V0(θ) and L1(θ) on the orbit (figure data)
  std::vector<Claim> claims;
  std::vector<SolverUse> solver_uses;
};

/// Runs the study. \throws std::invalid_argument for invalid options, std::runtime_error when
/// the closed form has no stable orbit for the gait.
HzdStudyResult run_hzd_study(const HzdStudyOptions& options);

}  // namespace stride::studies
