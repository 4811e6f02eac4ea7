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
///
/// Basin slice (Stride issue 14, Bauer2016 Sec. 4.4). `classify_hzd_slice` classifies a grid on
/// the impact section spanned by L1⁻ (as above) and one transverse direction the closed form
/// cannot see: an offset [rad/s] of one actuated joint's velocity at touchdown (by default the
/// swing hip's, a pure tracking-rate error ẏ2), by the same classifier as the basin edges.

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

/// One basin sample: L1⁻ on the manifold at θ⁻ (plus, in a slice, a joint-velocity offset) and
/// what the full model made of it.
struct HzdBasinSample {
  double l1 = 0.0;      ///< L1⁻ of the manifold state the sample starts from [kg m²/s]
  double offset = 0.0;  ///< slices: the joint-velocity offset on top of it [rad/s] (0: on the manifold)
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
/// `max_steps` returns of `map`, converged when |L1 − l1_star| ≤ tolerance·|l1_star| (or, with
/// contraction > 0, once |L1 − l1_star| ≤ contraction·|l1 − l1_star| after ≥ 2 returns).
HzdBasinSample classify_hzd_sample(const models::hzd::FiveLinkWalker& walker, analysis::PoincareMap& map,
                                   double l1, double l1_star, int max_steps, double tolerance,
                                   double contraction = 0.0);

/// The transverse direction of a basin slice (classify_hzd_slice): the state change of a unit
/// velocity of Bauer2016 actuated coordinate `joint` (q_J index 0 stance hip, 1 swing hip, 2
/// stance knee, 3 swing knee, eq. (3)), v = [0; H e_joint] in tree coordinates (H =
/// FiveLinkBiped::bauer_to_tree_matrix()): positions and the other Bauer velocities unchanged, so
/// a state on the impact section stays on it (the touchdown guard depends on q only).
/// \throws std::invalid_argument for joint outside 0..3.
Eigen::VectorXd hzd_joint_velocity_direction(int joint);

/// Classifies one off-manifold sample by the rules of classify_hzd_sample (the same code): from
/// x0 = walker.surface_state(θ⁻, l1) + offset · hzd_joint_velocity_direction(joint), with the
/// contraction rule measured against the start's |L1(x0) − l1_star| = |l1 + offset·c − l1_star|
/// (c = L1 of the direction, L1 being linear in q̇). offset = 0 gives classify_hzd_sample's
/// result exactly. `offset` in rad/s. \throws std::invalid_argument for joint outside 0..3.
HzdBasinSample classify_hzd_offset_sample(const models::hzd::FiveLinkWalker& walker,
                                          analysis::PoincareMap& map, double l1, int joint, double offset,
                                          double l1_star, int max_steps, double tolerance,
                                          double contraction = 0.0);

// ---- two-dimensional basin slice (Bauer2016 Sec. 4.4; Stride issue 14)

/// Validated input of classify_hzd_slice.
struct HzdSliceOptions {
  hybrid::SimulatorOptions simulator;  ///< integration settings of every sample (tolerances resolved)
  /// Axis (a), columns: L1⁻ = f · L1* for n_l1 factors f equally spaced on [l1_factor_lo,
  /// l1_factor_hi] (0 < lo < hi; L1* < 0, so a larger factor is a faster step).
  double l1_factor_lo = 0.5, l1_factor_hi = 1.5;
  int l1_points = 11;
  /// Axis (b), rows: offsets [rad/s] of the velocity of Bauer2016 actuated coordinate `joint`
  /// (hzd_joint_velocity_direction; counter-clockwise positive, eq. (3)), equally spaced on
  /// [offset_lo, offset_hi] (lo < hi). Odd offset_points with offset_lo = −offset_hi put 0 on a row.
  /// Default 1, the swing hip: the swing leg touches down still rotating relative to the trunk,
  /// a pure output-rate error ẏ2 = −offset (y = h_r − q_J) that the PD law corrects with large
  /// torques right after the impact. The swing knee (3) is the other pure one, but it barely
  /// matters: on the shipped Bauer test gait ∂L1/∂q̇4 = −0.025 kg m²/s per rad/s and the slice is
  /// unchanged to ±10 rad/s, while the swing hip (−0.91) closes the basin within ±3 rad/s.
  int joint = 1;
  double offset_lo = -3.0, offset_hi = 3.0;
  int offset_points = 11;
  int max_steps = 60;            ///< returns per sample at most
  double tolerance = 1e-4;       ///< converged when |L1 − L1*| ≤ this · |L1*| after a return
  double contraction = 0.0;      ///< the contraction rule of HzdVerificationOptions::basin_contraction
  double max_return_time = 3.0;  ///< longest return [s]; longer counts as failed
  int threads = 0;               ///< workers (0: all cores); the result does not depend on it
  /// \throws std::invalid_argument naming the offending option ("what: expected X, got Y").
  void validate() const;
};

/// A basin slice: the outcome of every grid sample (off the manifold by a joint-velocity offset).
struct HzdBasinSlice {
  double l1_star = 0.0;            ///< the reference L1* [kg m²/s]
  int joint = 1;                   ///< the offset joint (Bauer2016 q_J index)
  std::string joint_name;          ///< "stance hip", "swing hip", "stance knee", "swing knee"
  std::vector<double> l1_factors;  ///< columns: L1⁻/L1*, ascending
  std::vector<double> offsets;     ///< rows: q̇_joint offsets [rad/s], ascending
  /// Row-major: samples[r · l1_factors.size() + c] at offsets[r], L1⁻ = l1_factors[c] · L1*.
  std::vector<HzdBasinSample> samples;
  HzdBasinSample fixed_point;  ///< the sample at (L1*, offset 0)
  /// ∂L1/∂q̇_joint on the section at θ⁻ [kg m²/s per rad/s]: a sample's start has
  /// L1 = L1⁻ + offset · l1_per_offset (L1 is linear in q̇ at fixed q).
  double l1_per_offset = 0.0;
  int converged = 0, fell = 0, failed = 0, not_converged = 0;  ///< counts over `samples`
  /// Extent of the converged samples along each axis: [min, max] of their L1⁻/L1* and of their
  /// offsets [rad/s]; empty when none converged.
  std::optional<std::array<double, 2>> l1_factor_extent, offset_extent;
  double seconds = 0.0;  ///< wall time [s]
  [[nodiscard]] const HzdBasinSample& at(std::size_t row, std::size_t column) const {
    return samples[row * l1_factors.size() + column];
  }
  /// converged / samples.size() (0 for an empty grid).
  [[nodiscard]] double converged_fraction() const;
};

/// A two-dimensional slice of the full model's basin on the impact section (Bauer2016 Sec. 4.4
/// gives the closed form's basin only along L1⁻, eqs. (62)-(65); off the zero-dynamics manifold
/// only the full model has an answer). Every grid sample starts at the manifold state at θ⁻ with
/// momentum L1⁻ = f · l1_star plus a velocity offset of one actuated joint (options.joint),
/// positions unchanged: a touchdown with a tracking error ẏ (for the swing joints ẏ = −offset ·
/// e_joint with y = 0 and θ̇ unchanged; the stance joints change θ̇ too). Each is classified by
/// classify_hzd_offset_sample (the 1-D basin's rules: the same section, failure guards, tolerance
/// and contraction rule, on one PoincareMap per worker); the row at offset 0 is the 1-D basin's
/// classification of those L1⁻. \throws std::invalid_argument for invalid options or an l1_star
/// that is not finite and negative.
HzdBasinSlice classify_hzd_slice(const models::hzd::FiveLinkWalker& walker, double l1_star,
                                 const HzdSliceOptions& options);

/// Contact and posture violations (Bauer2016 eqs. (21)-(24)) along a run of `walker`, sampled
/// every `dt` [s] between the events, plus every impact of the run.
/// \throws std::invalid_argument for dt ≤ 0.
std::vector<models::multibody::ContactViolation> hzd_contact_violations(
    const models::hzd::FiveLinkWalker& walker, const hybrid::SimulationResult& run, double dt);

}  // namespace stride::studies
