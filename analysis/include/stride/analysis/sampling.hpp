#pragma once
/// \file sampling.hpp
/// Turning a HybridTrajectory into tables: uniform samples merged with the event instants.

#include <vector>

#include "stride/hybrid/trajectory.hpp"

namespace stride::analysis {

/// One row of a sampled trajectory.
struct TrajectorySample {
  double time = 0.0;
  int mode = 0;
  bool at_event = false;  ///< true for the pre- and post-event rows of an event
  hybrid::Vector state;
};

/// Samples `trajectory` every `dt` seconds from its start (dense output), and adds, at each
/// event, one row with the pre-event state and one with the post-event state, in time order.
/// \throws std::invalid_argument if dt is not positive or the trajectory is empty.
std::vector<TrajectorySample> sample_trajectory(const hybrid::HybridTrajectory& trajectory, double dt);

}  // namespace stride::analysis
