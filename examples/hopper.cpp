// Worked example: define a new hybrid system from scratch and analyse its gait.
//
// A vertical hopper: a mass m on a damped spring leg (stiffness k, damping c, rest length l0).
// In flight it falls freely; at touchdown (height y = l0, falling) the leg compresses; at
// lift-off (y = l0, rising) an actuator adds a velocity kick dv. The kick replaces what the
// damper took, so the hop height settles on a periodic orbit. We find it from touchdown to
// touchdown, get its Floquet multiplier by finite differences and by variational equations
// with saltation matrices, and measure its basin along the touchdown speed.
#include <cmath>
#include <cstdio>

#include "stride/analysis/basin.hpp"
#include "stride/analysis/periodic_orbit.hpp"
#include "stride/hybrid/hybrid.hpp"

using namespace stride;
using hybrid::VecOut;
using hybrid::VecRef;
using hybrid::Vector;

int main() {
  const double m = 1.0, k = 400.0, c = 2.0, l0 = 1.0, g = 9.81, dv = 0.4;

  hybrid::Mode flight;  // state (y, v)
  flight.name = "flight";
  flight.dimension = 2;
  flight.flow.rhs = [g](double, VecRef x, VecOut dx) { dx << x[1], -g; };
  hybrid::Guard touchdown;
  touchdown.name = "touchdown";
  touchdown.function = [l0](double, VecRef x) { return x[0] - l0; };
  touchdown.direction = hybrid::Crossing::kFalling;
  touchdown.target_mode = "stance";
  flight.guards = {touchdown};

  hybrid::Mode stance;
  stance.name = "stance";
  stance.dimension = 2;
  stance.flow.rhs = [=](double, VecRef x, VecOut dx) { dx << x[1], k / m * (l0 - x[0]) - c / m * x[1] - g; };
  hybrid::Guard liftoff;
  liftoff.name = "liftoff";
  liftoff.function = [l0](double, VecRef x) { return x[0] - l0; };
  liftoff.direction = hybrid::Crossing::kRising;
  liftoff.target_mode = "flight";
  liftoff.reset = [dv](double, VecRef x) { return Vector{{x[0], x[1] + dv}}; };
  hybrid::Guard fall;  // the leg bottoms out: a failure
  fall.name = "bottom_out";
  fall.function = [l0](double, VecRef x) { return x[0] - 0.2 * l0; };
  fall.direction = hybrid::Crossing::kFalling;
  stance.guards = {liftoff, fall};

  auto system = std::make_shared<const hybrid::HybridSystem>(hybrid::HybridSystem({flight, stance}));

  analysis::PoincareOptions options;  // touchdown to touchdown, full simulation
  options.simulator.rtol = 1e-11;
  options.simulator.atol = 1e-12;
  options.failure_guards = {"bottom_out"};
  const auto map_section = [] { return analysis::Section::event("flight", "touchdown"); };
  analysis::PoincareMap map(system, map_section(), options);

  analysis::OrbitOptions orbit_options;
  orbit_options.both_methods = true;  // variational, and finite differences to cross-check
  const auto orbit = analysis::find_periodic_orbit(map, Vector{{l0, -2.0}}, orbit_options);
  if (!orbit.converged) {
    std::printf("no gait: %s\n", orbit.reason.c_str());
    return 1;
  }
  const double variational = orbit.monodromy(0, 0);
  const double differences = orbit.monodromy_other(0, 0);
  std::printf("gait: touchdown speed %.9f m/s, hop period %.6f s, %d Newton iterations\n", orbit.state[1],
              orbit.period, orbit.iterations);
  std::printf("Floquet multiplier: %.9f (variational), %.9f (finite differences), |diff| = %.1e\n",
              variational, differences, std::abs(variational - differences));
  std::printf("stable: %s\n", orbit.floquet.stable ? "yes" : "no");

  // Basin slice along the touchdown speed (the only section coordinate), 2 threads.
  analysis::BasinOptions basin;
  basin.lower = {-12.0};
  basin.upper = {-0.2};
  basin.resolution = {60};
  basin.max_steps = 150;
  basin.tolerance = 1e-6;
  basin.threads = 2;
  const auto result =
      analysis::basin_of_attraction(analysis::make_map_factory(system, map_section(), options), orbit, basin);
  std::printf("basin: %.0f%% of the slice converges; along the speed line [%.3f, %.3f] m/s, s_B = %.2f\n",
              100.0 * result.basin_fraction, result.extent.lo, result.extent.hi, result.extent.relative_size);
  return orbit.floquet.stable && std::abs(variational - differences) < 1e-6 * std::abs(variational) &&
                 result.extent.valid
             ? 0
             : 1;
}
