#pragma once
/// \file hzd_verification.hpp
/// Full-model verification of one HZD gait of any `FiveLinkWalker` (with or without passive
/// couplings, WalkerOptions::passive): the hybrid zero dynamics in closed form (Bauer2016 eqs.
/// (53)-(65), trapezoidal and adaptive quadrature) against the full 10-state closed loop simulated
/// by Stride — the fixed point of the Poincaré map at the impact with both monodromy methods, the
/// contact and posture conditions (eqs. (21)-(24)) along one period, and the edges of the basin
/// along L1⁻ on the zero-dynamics manifold at θ⁻, by scan and bisection (Stride issue 10 item 14).
/// `run_hzd_study` (hzd_study.hpp) is built on it; the gait optimizations verify their optima
/// with it.
///
/// Basin edges. A sample L1⁻ starts on the manifold at θ⁻ with momentum L1⁻ and iterates the
/// full model's Poincaré map at most `basin_steps` times: converged when |L1 − L1*| ≤
/// basin_tolerance·|L1*| after a return, fell (a failure guard), failed (an integrator failure),
/// or not converged. From L1* outwards each side of the search interval [basin_lower·L1*,
/// basin_upper·L1*] is scanned at `basin_scan_points` equally spaced samples; the first sample
/// that does not converge and the converged one before it bracket the edge, which is then
/// bisected until the bracket is at most edge_tolerance·|L1*| wide; the edge reported is the
/// bracket's midpoint. Assumption: the converged set is an interval around L1* as seen at the
/// scan resolution (a converged scan sample beyond the first failure is ignored and named in
/// the note). A side whose scan converges throughout reports the search interval's end and says
/// so; an edge whose outside sample ran out of returns (neither converged nor fell) is named in
/// the note too (raise basin_steps: the edge then reflects the step budget, not the dynamics).
/// Samples are independent: the scan runs on `threads` workers, the two bisections on one
/// worker each; each worker has its own Poincaré map, so the results do not depend on timing or
/// on the number of threads.
///
/// Accuracy. The reported edge is within edge_tolerance/2 · |L1*| of the full model's edge (under
/// the interval assumption). Near L1^max the walker nearly stalls and the step time diverges, so
/// a sample whose return takes longer than max_return_time counts as failed and the upper edge
/// moves inwards: by 7e-5 |L1*| (Bauer) and 3e-5 |L1*| (RABBIT) for the shipped test gaits at
/// 3 s. With 6 s and edge_tolerance 1e-6 all four edges of the shipped gaits agree with the
/// closed form (eqs. (63)-(65)) to 5e-7 |L1*| (hzd_verification_test.cpp).

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "stride/analysis/periodic_orbit.hpp"
#include "stride/analysis/poincare.hpp"
#include "stride/hybrid/simulator.hpp"
#include "stride/models/hzd/five_link_walker.hpp"
#include "stride/studies/solver.hpp"

namespace stride::studies {

/// Outcome of one basin sample.
enum class HzdBasinOutcome { kConverged, kFell, kFailed, kNotConverged };

/// One basin sample: L1⁻ on the manifold at θ⁻ and what the full model made of it.
struct HzdBasinSample {
  double l1 = 0.0;  ///< L1⁻ [kg m²/s]
  HzdBasinOutcome outcome = HzdBasinOutcome::kNotConverged;
  std::string detail;  ///< the failure guard (kFell) or the failure message (kFailed)
  int steps = 0;       ///< returns taken
  /// "converged", "fell: <guard>", "failed: <message>", "not converged".
  [[nodiscard]] std::string label() const;
};

/// Validated input of verify_hzd_gait.
struct HzdVerificationOptions {
  hybrid::SimulatorOptions solver;  ///< orbit, monodromy, contact check and basin integration settings
  /// Deviations from `solver` (0: solver's) of the orbit with its monodromy and contact check, and
  /// of the basin samples (see solver.hpp).
  ToleranceOverride orbit_tolerances, basin_tolerances;
  double orbit_newton_tolerance = 1e-10;  ///< Newton's tolerance on the chart residual
  /// Newton starts on the manifold at θ⁻ with L1⁻ = orbit_guess · L1* (closed form): 1.05 tests
  /// that the full model finds the orbit from off it; optimized gaits whose contact constraints
  /// are active on the orbit need a start on it (1.0), or the first step leaves the friction cone.
  double orbit_guess = 1.05;
  bool basin = true;              ///< compute the full-model basin edges
  double basin_tolerance = 1e-4;  ///< converged when |L1 − L1*| ≤ this · |L1*|
  int basin_steps = 60;           ///< returns per sample at most
  /// > 0: a sample also counts as converged once, after ≥ 2 returns without a failure, its
  /// |L1 − L1*| has shrunk to this fraction of the start's (label "converged", detail
  /// "contracted"). For gaits with δ0² near 1, whose samples need hundreds of returns to reach
  /// basin_tolerance; valid where the map is monotone and a sample outside the basin falls within
  /// its first returns (the HZD walkers: the guards end it). 0: off.
  double basin_contraction = 0.0;
  /// Search interval [basin_lower · L1*, basin_upper · L1*] (L1* < 0, so basin_lower > 1 >
  /// basin_upper > 0 puts L1* inside).
  double basin_lower = 1.5, basin_upper = 0.45;
  int basin_scan_points = 8;     ///< scan samples per side (between L1* and the interval's end)
  double edge_tolerance = 1e-3;  ///< width of each bisected edge bracket relative to |L1*|
  /// Longest return of the Poincaré map [s]; a sample whose step takes longer counts as failed.
  /// Near L1^max the step time diverges (the walker nearly stalls), so this biases the upper edge
  /// inwards (see the file comment).
  double max_return_time = 3.0;
  bool contact_check = true;  ///< contact violations along one full-model period
  int threads = 0;            ///< workers of the basin scan (0: all cores)
  /// \throws std::invalid_argument naming the offending option ("what: expected X, got Y").
  void validate() const;
};

/// Everything verify_hzd_gait computed.
struct HzdVerification {
  models::hzd::HzdSummary trapezoidal;    ///< closed form, n_θ = 401 trapezoid (Bauer2016 Table 2)
  models::hzd::HzdSummary adaptive;       ///< closed form, adaptive Gauss–Kronrod
  std::optional<double> l1_star;          ///< adaptive closed-form fixed point (eq. (60)) [kg m²/s]
  analysis::PeriodicOrbit orbit;          ///< full model, both monodromy methods
  std::optional<double> full_l1;          ///< L1 at the full model's fixed point [kg m²/s]
  std::optional<double> full_multiplier;  ///< dominant multiplier, variational monodromy
  std::optional<double> fd_multiplier;    ///< dominant multiplier, finite-difference monodromy
  Eigen::VectorXcd fd_eigenvalues;        ///< of the finite-difference monodromy, by |λ| descending
  /// Contact and posture violations along one period from the fixed point and at its impact;
  /// empty optional: not checked (no orbit, or contact_check off).
  std::optional<std::vector<models::multibody::ContactViolation>> orbit_violations;
  /// Basin edges along L1⁻ [kg m²/s] (bracket midpoints) and basin_rel = (hi − lo)/|L1*|.
  std::optional<double> basin_lo, basin_hi, basin_rel;
  /// The final brackets {converged, not converged} of each edge; empty where the edge is the
  /// search interval's end.
  std::optional<std::array<double, 2>> lo_bracket, hi_bracket;
  /// What ends the basin at each edge: the label of the bracket's non-converged sample (e.g.
  /// "fell: stance_friction" below L1^min, "fell: reverse" above L1^max); empty without a bracket.
  std::string lo_cause, hi_cause;
  int basin_evaluations = 0;                  ///< full-model samples used
  std::vector<HzdBasinSample> basin_samples;  ///< every sample, by L1⁻ ascending
  std::string basin_note;  ///< which edge hit the search interval, non-interval scans, or why none
  std::vector<SolverUse> solver_uses;  ///< "orbit", "contact check along the orbit", "basin edges"
};

/// Verifies the gait of `walker` (see the file comment). Never throws for a gait without a
/// closed-form orbit: l1_star stays empty and the full-model parts say why in orbit.reason and
/// basin_note. \throws std::invalid_argument for invalid options.
HzdVerification verify_hzd_gait(const models::hzd::FiveLinkWalker& walker,
                                const HzdVerificationOptions& options);

// ---- building blocks (also used by run_hzd_study)

/// The Poincaré section of the walkers: the impact guard of the stance mode.
analysis::Section hzd_impact_section();
/// Poincaré-map settings: `simulator`, `max_time` [s] per return, the walker's failure guards.
analysis::PoincareOptions hzd_map_options(const hybrid::SimulatorOptions& simulator, double max_time = 3.0);

/// Classifies one basin sample (file comment): from walker.surface_state(θ⁻, l1), at most
/// `max_steps` returns of `map`, converged when |L1 − l1_star| ≤ tolerance·|l1_star|.
HzdBasinSample classify_hzd_sample(const models::hzd::FiveLinkWalker& walker, analysis::PoincareMap& map,
                                   double l1, double l1_star, int max_steps, double tolerance,
                                   double contraction = 0.0);

/// Contact and posture violations (Bauer2016 eqs. (21)-(24)) along a run of `walker`, sampled
/// every `dt` [s] between the events, plus every impact of the run.
/// \throws std::invalid_argument for dt ≤ 0.
std::vector<models::multibody::ContactViolation> hzd_contact_violations(
    const models::hzd::FiveLinkWalker& walker, const hybrid::SimulationResult& run, double dt);

}  // namespace stride::studies
