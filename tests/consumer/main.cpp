// Drops the shipped bouncing ball and checks the first impact against sqrt(2 h / g); runs the
// stability pipeline of Stride::studies on the rimless wheel and checks its multiplier cos²(2α).
#include <cmath>
#include <cstdio>

#include "stride/hybrid/simulator.hpp"
#include "stride/models/classic/bouncing_ball.hpp"
#include "stride/models/classic/rimless_wheel.hpp"
#include "stride/studies/stability.hpp"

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

  const stride::models::RimlessWheelParams wheel;
  stride::studies::StabilityOptions so;
  so.poincare.simulator.rtol = 1e-12;  // Newton stops at 1e-10: the map must be far more accurate
  so.poincare.simulator.atol = 1e-12;
  so.poincare.failure_guards = {"roll_back"};
  const auto st = stride::studies::analyse_stability(
      std::make_shared<const stride::hybrid::HybridSystem>(stride::models::make_rimless_wheel(wheel)),
      stride::analysis::Section::event("stance", "impact"),
      stride::hybrid::Vector{{wheel.slope + wheel.half_angle(), 1.9}}, so);
  const double multiplier = stride::models::rimless_wheel_multiplier(wheel);
  if (!st.ok() || std::abs(st.monodromy_variational(0, 0) - multiplier) > 1e-8) {
    std::puts("consumer: wrong rimless-wheel multiplier");
    return 1;
  }
  std::printf("consumer: rimless-wheel multiplier %.10f (cos²(2α) = %.10f)\n", st.monodromy_variational(0, 0),
              multiplier);
  return 0;
}
