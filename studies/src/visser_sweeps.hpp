#pragma once
// Sweeps of the swing-leg section of the Visser study (issue 9 item 7), not installed:
// what governs the walking speed of the V-SLIP with feet / knees.
#include <string>
#include <vector>

#include "stride/studies/visser_study.hpp"
#include "visser_swing_model.hpp"

namespace stride::studies {

/// The swing leg's absolute angular velocity q̇3 [rad/s] in the single-support state `x`
/// (just after a lift-off) of model `m`.
double swing_leg_velocity(const SwingModel& m, const hybrid::Vector& x);

/// For each T_swing of options.swing_time_sweep: the model of `in` with that single-support
/// time, its closed-loop orbit on the lift-off section and the walk of options.cot_steps steps on
/// it (from the reference's lift-off when no orbit is found): speed, CoT, max |λ|.
std::vector<SweepRow> sweep_swing_time(const SwingStudyInput& in, const VisserOptions& options, SolverLog& solvers);

/// For each factor of options.swing_velocity_sweep: the lift-off map with the swing leg's
/// velocity just after lift-off replaced by factor × the printed map's value (factor 1 is the
/// printed map), the closed-loop orbit of that modified system and the walk on it.
std::vector<SweepRow> sweep_liftoff_velocity(const SwingModel& m, const VisserOptions& options, SolverLog& solvers);

/// The walk from the reference's lift-off under the literal touchdown rule of footnote 3.
struct LiteralTouchdown {
  bool falls = false;
  std::string outcome;  ///< e.g. "falls at step 1: guard 'fall' at t = 0.41 s"
};
LiteralTouchdown literal_touchdown_walk(const SwingStudyInput& in, const VisserOptions& options, SolverLog& solvers);

}  // namespace stride::studies
