#include "stride/analysis/sampling.hpp"

#include <cmath>
#include <stdexcept>

namespace stride::analysis {

std::vector<TrajectorySample> sample_trajectory(const hybrid::HybridTrajectory& trajectory, double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw std::invalid_argument("sample_trajectory: dt must be positive");
  if (trajectory.segments.empty()) throw std::invalid_argument("sample_trajectory: empty trajectory");
  std::vector<TrajectorySample> rows;
  const double t0 = trajectory.t_begin();
  size_t next_event = 0;
  for (const hybrid::Segment& seg : trajectory.segments) {
    // Uniform grid points inside [seg.t_begin, seg.t_end).
    auto k = static_cast<long>(std::ceil((seg.t_begin - t0) / dt - 1e-9));
    for (double t = t0 + k * dt; t < seg.t_end || (t <= seg.t_end && &seg == &trajectory.segments.back());
         t = t0 + (++k) * dt) {
      if (t < seg.t_begin) continue;
      rows.push_back({t, seg.mode, false, seg.sample(t)});
    }
    // The event that ends this segment, if any.
    if (next_event < trajectory.events.size() && trajectory.events[next_event].time == seg.t_end) {
      const hybrid::EventRecord& ev = trajectory.events[next_event++];
      rows.push_back({ev.time, ev.mode_before, true, ev.state_before});
      rows.push_back({ev.time, ev.mode_after, true, ev.state_after});
    }
  }
  return rows;
}

}  // namespace stride::analysis
