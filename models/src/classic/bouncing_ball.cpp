#include "stride/models/classic/bouncing_ball.hpp"

#include <cmath>
#include <stdexcept>

namespace stride::models {

const ParameterSchema<BouncingBallParams>& bouncing_ball_schema() {
  using P = BouncingBallParams;
  static const ParameterSchema<P> schema =
      ParameterSchema<P>("bouncing ball")
          .real("gravity", &P::gravity, "m/s^2", "g, gravitational acceleration", kPositive, kInfinity)
          .real("restitution", &P::restitution, "", "e: rebound speed / impact speed", 0.0, 1.0)
          .real("height", &P::height, "m", "initial height above the floor", 0.0, kInfinity)
          .real("velocity", &P::velocity, "m/s", "initial vertical velocity (up positive)", -kInfinity,
                kInfinity);
  return schema;
}

void BouncingBallParams::validate() const { bouncing_ball_schema().check(*this); }

hybrid::HybridSystem make_bouncing_ball(const BouncingBallParams& params) {
  params.validate();
  const double g = params.gravity;
  const double e = params.restitution;
  hybrid::Mode flight;
  flight.name = kBallFlightMode;
  flight.dimension = 2;
  flight.flow.rhs = [g](double, hybrid::VecRef x, hybrid::VecOut dx) {
    dx[0] = x[1];
    dx[1] = -g;
  };
  flight.flow.jacobian = [](double, hybrid::VecRef, hybrid::MatOut jac) { jac(0, 1) = 1.0; };
  hybrid::Guard impact;
  impact.name = kBallImpactGuard;
  impact.function = [](double, hybrid::VecRef x) { return x[0]; };
  impact.direction = hybrid::Crossing::kFalling;
  impact.reset = [e](double, hybrid::VecRef x) {
    hybrid::Vector xp(2);
    xp << x[0], -e * x[1];
    return xp;
  };
  impact.gradient = [](double, hybrid::VecRef, hybrid::VecOut grad) { grad << 1.0, 0.0; };
  impact.reset_jacobian = [e](double, hybrid::VecRef, hybrid::MatOut jac) {
    jac(0, 0) = 1.0;
    jac(1, 1) = -e;
  };
  flight.guards.push_back(std::move(impact));
  return hybrid::HybridSystem({std::move(flight)});
}

hybrid::Vector bouncing_ball_initial_state(const BouncingBallParams& params) {
  hybrid::Vector x(2);
  x << params.height, params.velocity;
  return x;
}

namespace {
double first_impact_speed(const BouncingBallParams& p) {
  return std::sqrt(p.velocity * p.velocity + 2.0 * p.gravity * p.height);
}
}  // namespace

double bouncing_ball_impact_time(const BouncingBallParams& p, int k) {
  if (k < 1) throw std::invalid_argument("bouncing_ball_impact_time: k must be >= 1");
  const double v1 = first_impact_speed(p);
  const double t1 = (p.velocity + v1) / p.gravity;
  double sum = 0.0;
  double ej = 1.0;
  for (int j = 1; j < k; ++j) {
    ej *= p.restitution;
    sum += ej;
  }
  return t1 + 2.0 * v1 / p.gravity * sum;
}

double bouncing_ball_zeno_time(const BouncingBallParams& p) {
  if (p.restitution >= 1.0) throw std::invalid_argument("bouncing_ball_zeno_time: needs e < 1");
  const double v1 = first_impact_speed(p);
  return (p.velocity + v1) / p.gravity + 2.0 * v1 / p.gravity * p.restitution / (1.0 - p.restitution);
}

}  // namespace stride::models
