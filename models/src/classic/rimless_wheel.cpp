#include "stride/models/classic/rimless_wheel.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace stride::models {

const ParameterSchema<RimlessWheelParams>& rimless_wheel_schema() {
  using P = RimlessWheelParams;
  static const ParameterSchema<P> schema =
      ParameterSchema<P>("rimless wheel")
          .real("gravity", &P::gravity, "m/s^2", "g", kPositive, kInfinity)
          .real("length", &P::length, "m", "l, spoke length", kPositive, kInfinity)
          .count("spokes", &P::spokes, "", "n; half the angle between spokes alpha = pi/n", 3, 1000)
          .real("slope", &P::slope, "rad", "gamma, downhill; < pi/n", kPositive, kInfinity);
  return schema;
}

void RimlessWheelParams::validate() const {
  rimless_wheel_schema().check(*this);
  if (!(slope < half_angle())) {
    throw std::invalid_argument("rimless wheel: slope must lie in (0, π/n), got " + std::to_string(slope));
  }
}

const ParameterSchema<RimlessWheelStart>& rimless_wheel_start_schema() {
  static const ParameterSchema<RimlessWheelStart> schema =
      ParameterSchema<RimlessWheelStart>("rimless wheel start")
          .real("angular_velocity", &RimlessWheelStart::angular_velocity, "rad/s",
                "theta_dot just after an impact (the start of a simulated run)", -kInfinity, kInfinity);
  return schema;
}

hybrid::Vector rimless_wheel_start_state(const RimlessWheelParams& params, const RimlessWheelStart& start) {
  return hybrid::Vector{{params.slope - params.half_angle(), start.angular_velocity}};
}

double RimlessWheelParams::half_angle() const { return std::numbers::pi / spokes; }

hybrid::HybridSystem make_rimless_wheel(const RimlessWheelParams& p) {
  p.validate();
  const double w2 = p.gravity / p.length;
  const double a = p.half_angle();
  const double gamma = p.slope;
  hybrid::Mode stance;
  stance.name = "stance";
  stance.dimension = 2;
  stance.flow.rhs = [w2](double, hybrid::VecRef x, hybrid::VecOut dx) { dx << x[1], w2 * std::sin(x[0]); };
  stance.flow.jacobian = [w2](double, hybrid::VecRef x, hybrid::MatOut j) {
    j(0, 1) = 1.0;
    j(1, 0) = w2 * std::cos(x[0]);
  };
  hybrid::Guard impact;
  impact.name = "impact";
  impact.direction = hybrid::Crossing::kRising;
  impact.function = [a, gamma](double, hybrid::VecRef x) { return x[0] - (gamma + a); };
  impact.gradient = [](double, hybrid::VecRef, hybrid::VecOut g) { g << 1.0, 0.0; };
  const double c2a = std::cos(2.0 * a);
  impact.reset = [a, c2a](double, hybrid::VecRef x) { return hybrid::Vector{{x[0] - 2.0 * a, c2a * x[1]}}; };
  impact.reset_jacobian = [c2a](double, hybrid::VecRef, hybrid::MatOut j) {
    j(0, 0) = 1.0;
    j(1, 1) = c2a;
  };
  hybrid::Guard roll_back;
  roll_back.name = "roll_back";
  roll_back.direction = hybrid::Crossing::kFalling;
  roll_back.terminal = true;
  roll_back.function = [a, gamma](double, hybrid::VecRef x) { return x[0] - (gamma - a); };
  roll_back.gradient = [](double, hybrid::VecRef, hybrid::VecOut g) { g << 1.0, 0.0; };
  stance.guards = {impact, roll_back};
  return hybrid::HybridSystem({stance});
}

namespace {
double energy_gain(const RimlessWheelParams& p) {
  return 4.0 * p.gravity / p.length * std::sin(p.half_angle()) * std::sin(p.slope);
}
}  // namespace

double rimless_wheel_step(const RimlessWheelParams& p, double w) {
  const double c = std::cos(2.0 * p.half_angle());
  return std::sqrt(c * c * w * w + energy_gain(p));
}

double rimless_wheel_fixed_point(const RimlessWheelParams& p) {
  return std::sqrt(energy_gain(p)) / std::sin(2.0 * p.half_angle());
}

double rimless_wheel_multiplier(const RimlessWheelParams& p) {
  const double c = std::cos(2.0 * p.half_angle());
  return c * c;
}

double rimless_wheel_basin_lower_speed(const RimlessWheelParams& p) {
  const double alpha = p.half_angle();
  return std::sqrt(2.0 * (p.gravity / p.length) * (1.0 - std::cos(p.slope - alpha))) / std::cos(2.0 * alpha);
}

}  // namespace stride::models
