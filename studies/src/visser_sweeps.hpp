#pragma once
// Sweeps of the swing-leg section of the Visser study (issue 9 item 7), not installed:
// what governs the walking speed of the V-SLIP with feet / knees.
#include <cmath>
#include <string>
#include <vector>

#include "stride/studies/visser_study.hpp"
#include "visser_swing_model.hpp"

namespace stride::studies {

/// The swing leg's absolute angular velocity q̇3 [rad/s] in the single-support state `x`
/// (just after a lift-off) of model `m`. Both models give q̇3 = ∂H/∂p3:
/// - feet (x = (q1, q2, q3, p1, p2, p3, c, σ, q3_lo)): p = M_ss S(q) q̇ of eqs. (11)–(12), the
///   third row of S is (0, 0, 1), so q̇3 = p3 / J_com, J_com = L0² m_h m_f / (m_h + m_f);
/// - knees (x = (q1, q2, q3, q4, p1..p4, ...)): p = M(q) q̇ with M = Zᵀ M0 Z of eq. (17), so
///   q̇3 = (M⁻¹ p)_3.
/// SwingModel does not carry L0; for the feet model it is recovered from the model's own
/// lift-off state `m.reference_start` (rear foot on the flat floor at leg length L0:
/// L0 = q2 / sin q3), exact to rounding.
/// \throws std::invalid_argument when x has neither the model's size nor that plus the audit states.
double swing_leg_velocity(const SwingModel& m, const hybrid::Vector& x);

/// For each T_swing of options.swing_time_sweep: the model of `in` with that single-support
/// time, its closed-loop orbit on the lift-off section and the walk of options.cot_steps steps on
/// it (from the reference's lift-off when no orbit is found): speed, CoT, max |λ|.
std::vector<SweepRow> sweep_swing_time(const SwingStudyInput& in, const VisserOptions& options,
                                       SolverLog& solvers);

/// For each factor of options.swing_velocity_sweep: the lift-off map with the swing leg's
/// velocity just after lift-off replaced by factor × the printed map's value (factor 1 is the
/// printed map), the closed-loop orbit of that modified system and the walk on it.
///
/// The modified map is Φ_f ∘ R, R the printed lift-off reset of guard "lift_off" of mode
/// "double_support_band" and Φ_f: keep the positions and (q̇1, q̇2) (and q̇4 for knees), set
/// q̇3 → f q̇3, i.e. p → p + M_gen e3 Δ with Δ = (f − 1) q̇3 in the model's own momenta, and, in
/// audited states, E_lo += ΔK = Δ π3 + ½ Δ² M_gen,33 (π3 the momentum conjugate to q3), so the
/// energy audit still closes. The reset Jacobian is the chain rule DΦ_f(R(x)) · ∂R/∂x (DΦ_f by
/// forward AD), so the variational monodromy stays exact. f = 1 gives Δ = 0 and DΦ = I exactly,
/// i.e. the printed model bit for bit.
std::vector<SweepRow> sweep_liftoff_velocity(const SwingModel& m, const VisserOptions& options,
                                             SolverLog& solvers);

/// `m` with its lift-off map replaced by Φ_f ∘ (printed map) as described at
/// sweep_liftoff_velocity: `plain` and `audited` systems, `lift_off`, `reference_start` and
/// `walk` (walk_steps on the audited system with a terminal lift-off, as walk_vslip_feet /
/// walk_vslip_knees do); `step_response` is left empty (it would build the printed systems).
/// Factor 1 returns the printed model bit for bit.
/// \throws std::invalid_argument for a non-finite factor or a model without the lift-off guard.
SwingModel with_liftoff_swing_velocity(const SwingModel& m, double factor);

/// The walk from the reference's lift-off under the literal touchdown rule of footnote 3.
///
/// Footnote 3 with Sec. IV-B: touchdown when the swing foot is in front of the hip and at floor
/// height (q2 = L0 sin q3) — whichever way it gets there. The rigid foot swings through the floor,
/// so under this rule the touchdown fires as the foot *emerges* in front of the hip. The model
/// counts only the foot coming down (guard "touchdown" with Crossing::kFalling); the variant is the
/// same system with that guard's crossing direction set to Crossing::kEither (same function,
/// gradient and reset; in every single-support mode, so for knees also "single_support_hold").
struct LiteralTouchdown {
  bool falls = false;          ///< the walk ended at a failure guard (fall, flight, front_lift_off)
  std::string outcome;         ///< e.g. "falls at step 1: guard 'fall' at t = 0.41 s"
  int steps = 0;               ///< lift-off to lift-off steps completed
  int step = -1;               ///< index of the step that ended the walk (-1: all steps walked)
  std::string guard;           ///< the guard that ended it (empty: not a terminal guard)
  double time = std::nan("");  ///< when [s]
  /// The first touchdown of the walk: time since the lift-off [s], swing angle q3 [rad] and the
  /// swing foot's vertical velocity [m/s] (> 0: emerging from the floor).
  double first_touchdown_time = std::nan("");
  double first_touchdown_angle = std::nan("");
  double first_touchdown_foot_velocity = std::nan("");
};
LiteralTouchdown literal_touchdown_walk(const SwingStudyInput& in, const VisserOptions& options,
                                        SolverLog& solvers);

}  // namespace stride::studies
