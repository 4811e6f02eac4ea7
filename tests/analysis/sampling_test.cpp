// Sampling a trajectory into rows: uniform grid plus pre/post rows at each event.
#include "stride/analysis/sampling.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "stride/hybrid/simulator.hpp"
#include "stride/models/classic/bouncing_ball.hpp"

namespace stride::testing {
namespace {

TEST(SampleTrajectory, UniformGridPlusEventRows) {
  models::BouncingBallParams p;
  hybrid::SimulatorOptions o;
  o.rtol = 1e-12;
  o.atol = 1e-12;
  hybrid::Simulator sim(models::make_bouncing_ball(p), o);
  const auto r = sim.run("flight", 0.0, models::bouncing_ball_initial_state(p), 1.0);
  const auto rows = analysis::sample_trajectory(r.trajectory, 0.1);
  int event_rows = 0;
  int grid_rows = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    if (i > 0) {
      EXPECT_GE(rows[i].time, rows[i - 1].time);
    }
    if (rows[i].at_event) {
      ++event_rows;
    } else {
      ++grid_rows;
      const double k = rows[i].time / 0.1;
      EXPECT_NEAR(k, std::round(k), 1e-9);
    }
  }
  EXPECT_EQ(event_rows, 2 * static_cast<int>(r.trajectory.events.size()));
  EXPECT_EQ(grid_rows, 11);  // 0.0, 0.1, ..., 1.0
  // Free fall before the first impact at sqrt(2/g) ≈ 0.4515 s.
  EXPECT_NEAR(rows[3].state[0], 1.0 - 0.5 * p.gravity * 0.09, 1e-10);
  EXPECT_THROW((void)analysis::sample_trajectory(r.trajectory, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace stride::testing
