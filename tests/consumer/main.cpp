// Drops the shipped bouncing ball and checks the first impact against sqrt(2 h / g).
#include <cmath>
#include <cstdio>

#include "stride/hybrid/simulator.hpp"
#include "stride/models/classic/bouncing_ball.hpp"

int main() {
  stride::models::BouncingBallParams params;
  stride::hybrid::SimulatorOptions options;
  options.rtol = 1e-10;
  options.atol = 1e-12;
  stride::hybrid::Simulator sim(stride::models::make_bouncing_ball(params), options);
  const auto result = sim.run("flight", 0.0, stride::models::bouncing_ball_initial_state(params), 1.0);
  const double expected = std::sqrt(2.0 * params.height / params.gravity);
  if (result.trajectory.events.empty() || std::abs(result.trajectory.events[0].time - expected) > 1e-8) {
    std::puts("consumer: wrong first impact");
    return 1;
  }
  std::printf("consumer: first impact at %.10f s (expected %.10f)\n", result.trajectory.events[0].time,
              expected);
  return 0;
}
