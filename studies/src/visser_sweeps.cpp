// TEMPORARY placeholder while the sweeps are written (issue 9 item 7); replaced before landing.
#include "visser_sweeps.hpp"

#include <cmath>

namespace stride::studies {

double swing_leg_velocity(const SwingModel&, const hybrid::Vector&) { return std::nan(""); }
std::vector<SweepRow> sweep_swing_time(const SwingStudyInput&, const VisserOptions&, SolverLog&) { return {}; }
std::vector<SweepRow> sweep_liftoff_velocity(const SwingModel&, const VisserOptions&, SolverLog&) { return {}; }
LiteralTouchdown literal_touchdown_walk(const SwingStudyInput&, const VisserOptions&, SolverLog&) { return {}; }

}  // namespace stride::studies
