#pragma once
/// \file visser_study.hpp
/// The Visser study: the SLIP walkers of Visser, Stramigioli & Carloni simulated by Stride.
/// - run_vslip_study: the passive bipedal SLIP (Sec. II) and the V-SLIP (Sec. III) — the passive
///   gait family with its Floquet multipliers and stability boundary, the reference gait, the
///   closed-loop speed and cost of transport (eq. (20)), the closed-loop periodic orbit with its
///   multipliers by both monodromy methods (Proposition 1 claims asymptotic convergence), the
///   energy audit of every run, basin slices (passive vs V-SLIP), single steps in the ground;
/// - run_swing_study: the V-SLIP with feet (Sec. IV) or with knees (Sec. V) — speed and cost of
///   transport on the closed-loop orbit, the orbit on the lift-off section with both monodromy
///   methods (Propositions 2, 3), the energy audit, a basin slice at lift-off, rough terrain, and
///   the sweeps over T_swing and over the swing leg's velocity after lift-off.
///
/// Claims (tolerances fixed here, before any comparison; "paper" is Visser et al. Sec. VI):
///   visser.slip.reference_speed    speed D/T of the passive gait used as the reference (1.18 m/s;
///                                  fixed by construction: the gait's energy is solved for it)
///   visser.<model>.speed           average forward speed on the closed loop (1.18/1.01/0.64 m/s)
///   visser.<model>.cot             cost of transport eq. (20) over that walk (3e-3/0.32/0.34)
///   visser.<model>.max_multiplier  max |λ| of the closed-loop orbit (paper: none; the verdict is
///                                  the propositions' claim |λ| < 1)

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "stride/analysis/basin.hpp"
#include "stride/analysis/periodic_orbit.hpp"
#include "stride/hybrid/simulator.hpp"
#include "stride/models/slip/passive_slip.hpp"
#include "stride/models/slip/reference_gait.hpp"
#include "stride/models/slip/vslip.hpp"
#include "stride/models/slip/vslip_feet.hpp"
#include "stride/models/slip/vslip_knees.hpp"
#include "stride/studies/claim.hpp"
#include "stride/studies/slip_analysis.hpp"
#include "stride/studies/solver.hpp"

namespace stride::studies {

/// The study's options (the [study] table of the scenarios visser_*.toml), shared by the V-SLIP
/// and the swing-leg sections. Tolerance overrides of 0 take the scenario's [solver] settings.
struct VisserOptions {
  hybrid::SimulatorOptions solver;  ///< the scenario's [solver]
  // Passive gait family (V-SLIP section).
  double family_energy_lo = 146.0, family_energy_hi = 157.0;  ///< [J]
  int family_points = 12;
  int boundary_iterations = 10;       ///< bisection halvings of the stability boundary
  ToleranceOverride gait_tolerances;  ///< passive gaits: family, multipliers, energy conservation
  // Walks.
  int cot_steps = 10;         ///< steps of the speed / cost-of-transport walks
  int compare_harmonics = 6;  ///< the coarser reference fit compared with
  int figure_steps = 8;       ///< V-SLIP steps from the scenario's start for the figure
  int figure_samples = 200;   ///< samples per step in the figures
  int passive_steps = 20;     ///< steps of the passive energy-conservation run
  // Rough terrain.
  int terrain_steps = 12;
  double terrain_tolerance = 1e-5;        ///< V-SLIP: recovered when max |h1| < this [m]
  double swing_terrain_tolerance = 1e-4;  ///< swing-leg models: lift-off deviation [m, m/s]
  // Basin slices at mid-stance (V-SLIP section).
  int basin_resolution = 11;
  double basin_height_lo = 0.888, basin_height_hi = 0.999;  ///< [m]
  double basin_speed_lo = 0.2, basin_speed_hi = 2.0;        ///< [m/s]
  int basin_steps_passive = 20, basin_steps = 30;
  double basin_tolerance = 1e-5;
  ToleranceOverride basin_passive_tolerances, basin_tolerances;
  // Basin slice at lift-off (swing-leg section).
  int swing_basin_resolution = 7;
  double swing_basin_height = 0.02;                               ///< ± around the orbit [m]
  double swing_basin_speed_lo = 0.8, swing_basin_speed_hi = 1.2;  ///< factors on the orbit's speed
  int swing_basin_steps = 20;
  ToleranceOverride swing_basin_tolerances;
  // Sweeps of the swing-leg section (issue 9 item 7).
  std::vector<double> swing_time_sweep{0.30, 0.35, 0.407, 0.45, 0.50, 0.55, 0.60};  ///< T_swing [s]
  std::vector<double> swing_velocity_sweep{-1.0, -0.5, 0.0, 0.5, 1.0};  ///< factors on q̇3 after lift-off
  int threads = 0;                                                      ///< 0: all cores
  /// \throws std::invalid_argument naming the offending option.
  void validate() const;
  /// The same checks (every option is a setting), for symmetry with HzdStudyOptions.
  void validate_settings() const { validate(); }
};

/// The scenario-side input of run_vslip_study.
struct VslipStudyInput {
  std::string scenario;
  models::slip::SlipParams params;
  models::slip::PassiveGait gait;  ///< the reference's passive gait (the model's own)
  int harmonics = 16;              ///< of the reference fit
  double target_speed = 1.18;      ///< the speed the gait's energy was solved for [m/s]
  hybrid::Vector start;            ///< the scenario's start (single support, 5 entries)
  /// The scenario's audited run (its final mode and state), for its energy audit; may be null.
  const hybrid::SimulationResult* run = nullptr;
  hybrid::Vector run_start;  ///< the run's initial state (audited)
};

/// One symmetric gait of the passive family with its stability on the energy level set.
struct FamilyRow {
  double energy = 0.0;
  bool found = false;
  models::slip::PassiveGait gait;
  PassiveGaitStability stability;
  [[nodiscard]] bool stable() const { return stability.ok && stability.nontrivial_radius_variational < 1.0; }
};

/// Energy conservation of the passive SLIP over some steps from its gait's mid-stance state.
struct PassiveRun {
  bool ok = false;
  int liftoffs = 0;
  double relative_error = 0.0;
  std::string status;
};

/// A basin slice at a section: hip height × horizontal speed (chart axes 0 and 1).
struct Slice {
  analysis::BasinResult result;
  double speed_star = 0.0;   ///< forward speed of the orbit on the section [m/s]
  double height_star = 0.0;  ///< hip height of the orbit on the section [m]
  double hip_mass = 0.0;     ///< to turn chart momenta into speeds [kg]
  [[nodiscard]] double fraction(analysis::SampleClass c) const;
};

/// What run_vslip_study computed.
struct VslipStudyResult {
  std::shared_ptr<const models::slip::ReferenceGait> reference;
  PassiveGaitStability gait_stability;  ///< of the reference's passive gait
  std::vector<FamilyRow> family;
  std::optional<double> boundary;  ///< energy where the family turns stable [J]
  std::optional<FamilyRow> boundary_row;
  models::slip::VslipRun nominal;    ///< from the reference's touchdown (the claims)
  models::slip::VslipRun compare;    ///< the same on the compare_harmonics reference
  models::slip::VslipRun perturbed;  ///< from the scenario's start, with samples (figures)
  VslipOrbit orbit;
  std::optional<double> scenario_audit;
  PassiveRun passive;
  std::vector<models::slip::VslipStepResponse> terrain;
  Slice passive_basin, vslip_basin;
  std::vector<Claim> claims;
  std::vector<SolverUse> solver_uses;
};

/// Runs the V-SLIP section. \throws std::invalid_argument for invalid options,
/// std::runtime_error when a required orbit is not found.
VslipStudyResult run_vslip_study(const VslipStudyInput& input, const VisserOptions& options);

/// Which swing-leg model.
enum class SwingKind { kFeet, kKnees };

/// The scenario-side input of run_swing_study.
struct SwingStudyInput {
  std::string scenario;
  SwingKind kind = SwingKind::kFeet;
  models::slip::VslipKneesParams params;  ///< for kFeet only `params.base` is used
  models::slip::HipReference reference;
  std::string initial_mode;  ///< the scenario's start (audited system)
  hybrid::Vector initial_state;
  double t_end = 5.0;  ///< [s]
};

/// One walk of a sweep: a changed setting and what the walk on the new closed-loop orbit (or, if
/// none is found, from the reference's lift-off) gave.
struct SweepRow {
  double setting = 0.0;         ///< T_swing [s] or the lift-off swing-velocity factor
  double swing_velocity = 0.0;  ///< q̇3 just after the lift-off of the orbit's walk [rad/s]
  bool on_orbit = false;        ///< the walk starts on the closed-loop orbit
  models::slip::WalkResult walk;
  std::optional<double> max_multiplier;
};

/// The scenario's run sampled uniformly for the figures (the paper's Figs. 7/10-14).
struct SwingFigure {
  hybrid::Vector t, q1, q2, q2_ref;  ///< q1 with the lift-off shifts undone [s, m]
  std::vector<hybrid::Vector> h;     ///< the error functions h1..h4 (NaN where a mode has fewer)
  hybrid::Vector k1, k2;             ///< leg stiffnesses [N/m] (k2 NaN in single support)
  hybrid::Vector energy_change;      ///< H(t) − H(0) [J]
  hybrid::Vector port_work;          ///< port work − touchdown loss + lift-off gain [J]
};

/// What run_swing_study computed.
struct SwingStudyResult {
  std::string key, title, proposition;  ///< "feet"/"knees", for ids and headings
  double single_support_time = 0.0;     ///< T_swing used [s]
  double step_length = 0.0;             ///< D [m]
  double reference_step_time = 0.0;     ///< the passive gait's T [s]
  double hip_mass = 0.0, total_mass = 0.0, foot_mass = 0.0;
  analysis::PeriodicOrbit orbit;  ///< lift-off section, both methods
  Eigen::VectorXcd fd_multipliers;
  std::optional<double> radius_variational, radius_fd;
  models::slip::WalkResult on_orbit, from_reference;
  double cot_one_foot = 0.0;            ///< cost of transport with m = m_h + m_f (the paper's wording)
  hybrid::SimulationResult figure_run;  ///< the scenario's start, audited, dense output
  SwingFigure figure;
  std::optional<double> scenario_audit;
  std::optional<Slice> basin;
  std::vector<models::slip::SwingStepResponse> terrain;
  std::vector<SweepRow> swing_time_sweep, swing_velocity_sweep;
  double liftoff_swing_velocity = 0.0;  ///< q̇3 after the printed lift-off map, on the orbit [rad/s]
  /// The literal touchdown rule of footnote 3 (fire as the foot emerges from the floor): how the
  /// walk from the reference's lift-off ends under it.
  std::string literal_touchdown_outcome;
  bool literal_touchdown_falls = false;
  double max_h2_late = 0.0;  ///< max |h2| over the second half of the figure run [m/s]
  std::vector<Claim> claims;
  std::vector<SolverUse> solver_uses;
};

/// Runs the swing-leg section. \throws std::invalid_argument for invalid options,
/// std::runtime_error when the reference does not walk six steps.
SwingStudyResult run_swing_study(const SwingStudyInput& input, const VisserOptions& options);

}  // namespace stride::studies
