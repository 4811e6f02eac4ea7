#include "stride/models/slip/passive_slip.hpp"

#include <algorithm>
#include <boost/math/tools/roots.hpp>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace stride::models::slip {

namespace {

using hybrid::MatOut;
using hybrid::VecOut;
using hybrid::VecRef;

/// Spring force on the hip of one leg with foot at horizontal offset r = (q1 − c, q2):
/// F = k (L0/L − 1) r (pushes the hip away from the foot while L < L0), added to `force`.
void add_leg_force(double k, double l0, double rx, double ry, double& fx, double& fy) {
  const double l = std::hypot(rx, ry);
  const double s = k * (l0 / l - 1.0);
  fx += s * rx;
  fy += s * ry;
}

/// ∂F/∂r of the leg force, F = k (L0/L − 1) r: k (L0/L − 1) I − k L0 r rᵀ / L³.
Eigen::Matrix2d leg_force_jacobian(double k, double l0, double rx, double ry) {
  const double l = std::hypot(rx, ry);
  const Eigen::Vector2d r(rx, ry);
  return k * (l0 / l - 1.0) * Eigen::Matrix2d::Identity() - k * l0 / (l * l * l) * r * r.transpose();
}

hybrid::Guard fall_guard(const SlipParams& p) {
  hybrid::Guard g;
  g.name = "fall";
  g.direction = hybrid::Crossing::kFalling;
  g.terminal = true;
  const double h = 0.5 * p.rest_length;
  g.function = [h](double, VecRef x) { return x[1] - h; };
  g.gradient = [](double, VecRef, VecOut grad) {
    grad.setZero();
    grad[1] = 1.0;
  };
  return g;
}

hybrid::Guard backwards_guard() {
  hybrid::Guard g;
  g.name = "backwards";
  g.direction = hybrid::Crossing::kFalling;
  g.terminal = true;
  g.function = [](double, VecRef x) { return x[2]; };
  g.gradient = [](double, VecRef, VecOut grad) {
    grad.setZero();
    grad[2] = 1.0;
  };
  return g;
}

/// Stance leg reaching its rest length in single support: the walker would take off (run).
hybrid::Guard flight_guard(const SlipParams& p) {
  hybrid::Guard g;
  g.name = "flight";
  g.direction = hybrid::Crossing::kRising;
  g.terminal = true;
  const double l0 = p.rest_length;
  g.function = [l0](double, VecRef x) { return std::hypot(x[0], x[1]) - l0; };
  g.gradient = [](double, VecRef x, VecOut grad) {
    const double l = std::hypot(x[0], x[1]);
    grad << x[0] / l, x[1] / l, 0.0, 0.0;
  };
  return g;
}

/// Thrown by a root-finder functor when its function has no finite value there (a shot that is
/// not a step, an energy without a gait): ends that solve, reported by the caller.
struct NoValue {};

/// Termination of the TOMS 748 solves below: a bracket no wider than `absolute` or than 2⁻⁴⁹ of
/// its smaller end (≈ 50 significant bits, Boost.Math eps_tolerance), whichever comes first.
struct BracketTolerance {
  double absolute = 0.0;
  boost::math::tools::eps_tolerance<double> relative{50};
  bool operator()(double a, double b) { return std::abs(b - a) <= absolute || relative(a, b); }
};

/// Root of the shooting function on one scan cell, see refine_height().
struct HeightRoot {
  double height = std::numeric_limits<double>::quiet_NaN();  ///< NaN: a shot in the cell was no step
  bool at_iteration_limit = false;
};

/// TOMS 748 function evaluations allowed per scan cell. Every TOMS 748 iteration (at most four
/// evaluations) at least halves the bracket, so a scan cell (narrower than L0/3) reaches 1e-13 m
/// within 4·42 evaluations: the limit is not what ends the solve (it is reported if it is).
constexpr std::uintmax_t kHeightIterations = 200;

/// The root of F on the scan cell [a, b] (fa·fb < 0) by TOMS 748 (Alefeld, Potra & Shi 1995,
/// ACM TOMS 21:327; Boost.Math toms748_solve) to a bracket of width ≤ `tol` [m] (the tolerance of
/// the hand-written Brent it replaces) or 50 bits, returned as the bracket's midpoint.
HeightRoot refine_height(const std::function<double(double)>& f, double a, double b, double fa, double fb,
                         double tol) {
  auto finite_f = [&](double y) {
    const double v = f(y);
    if (!std::isfinite(v)) throw NoValue{};
    return v;
  };
  HeightRoot out;
  std::uintmax_t iterations = kHeightIterations;
  try {
    const auto [lo, hi] =
        boost::math::tools::toms748_solve(finite_f, a, b, fa, fb, BracketTolerance{tol}, iterations);
    out.height = 0.5 * (lo + hi);
    out.at_iteration_limit = iterations >= kHeightIterations && !BracketTolerance{tol}(lo, hi);
  } catch (const NoValue&) {
  }
  return out;
}

}  // namespace

hybrid::HybridSystem make_passive_slip(const SlipParams& params) {
  params.validate();
  const double m = params.hip_mass, l0 = params.rest_length, k = params.stiffness, g0 = params.gravity;
  const double y_td = l0 * std::sin(params.attack_angle), x_td = l0 * std::cos(params.attack_angle);

  hybrid::Mode single;
  single.name = kSingleSupport;
  single.dimension = 4;
  single.flow.rhs = [=](double, VecRef x, VecOut dx) {
    double fx = 0.0, fy = -m * g0;
    add_leg_force(k, l0, x[0], x[1], fx, fy);
    dx << x[2] / m, x[3] / m, fx, fy;
  };
  single.flow.jacobian = [=](double, VecRef x, MatOut j) {
    j(0, 2) = 1.0 / m;
    j(1, 3) = 1.0 / m;
    j.block<2, 2>(2, 0) = leg_force_jacobian(k, l0, x[0], x[1]);
  };
  hybrid::Guard touchdown;
  touchdown.name = "touchdown";
  touchdown.direction = hybrid::Crossing::kFalling;
  touchdown.target_mode = kDoubleSupport;
  touchdown.function = [y_td](double, VecRef x) { return x[1] - y_td; };
  touchdown.gradient = [](double, VecRef, VecOut grad) { grad << 0.0, 1.0, 0.0, 0.0; };
  touchdown.reset = [x_td](double, VecRef x) {
    Vector y(5);
    y << x[0], x[1], x[2], x[3], x[0] + x_td;
    return y;
  };
  touchdown.reset_jacobian = [](double, VecRef, MatOut j) {
    j.topRows<4>().setIdentity();
    j(4, 0) = 1.0;
  };
  single.guards = {touchdown, fall_guard(params), backwards_guard(), flight_guard(params)};

  hybrid::Mode dbl;
  dbl.name = kDoubleSupport;
  dbl.dimension = 5;
  dbl.flow.rhs = [=](double, VecRef x, VecOut dx) {
    double fx = 0.0, fy = -m * g0;
    add_leg_force(k, l0, x[0], x[1], fx, fy);
    add_leg_force(k, l0, x[0] - x[4], x[1], fx, fy);
    dx << x[2] / m, x[3] / m, fx, fy, 0.0;
  };
  dbl.flow.jacobian = [=](double, VecRef x, MatOut j) {
    j(0, 2) = 1.0 / m;
    j(1, 3) = 1.0 / m;
    const Eigen::Matrix2d j1 = leg_force_jacobian(k, l0, x[0], x[1]);
    const Eigen::Matrix2d j2 = leg_force_jacobian(k, l0, x[0] - x[4], x[1]);
    j.block<2, 2>(2, 0) = j1 + j2;
    j.block<2, 1>(2, 4) = -j2.col(0);  // ∂r2/∂d = (−1, 0)
  };
  hybrid::Guard liftoff;
  liftoff.name = "liftoff";
  liftoff.direction = hybrid::Crossing::kRising;
  liftoff.target_mode = kSingleSupport;
  liftoff.function = [l0](double, VecRef x) { return std::hypot(x[0], x[1]) - l0; };
  liftoff.gradient = [](double, VecRef x, VecOut grad) {
    const double l = std::hypot(x[0], x[1]);
    grad << x[0] / l, x[1] / l, 0.0, 0.0, 0.0;
  };
  liftoff.reset = [](double, VecRef x) {
    Vector y(4);
    y << x[0] - x[4], x[1], x[2], x[3];
    return y;
  };
  liftoff.reset_jacobian = [](double, VecRef, MatOut j) {
    j.leftCols<4>().setIdentity();
    j(0, 4) = -1.0;
  };
  hybrid::Guard leading;
  leading.name = "leading_liftoff";
  leading.direction = hybrid::Crossing::kRising;
  leading.terminal = true;
  leading.function = [l0](double, VecRef x) { return std::hypot(x[0] - x[4], x[1]) - l0; };
  leading.gradient = [](double, VecRef x, VecOut grad) {
    const double rx = x[0] - x[4];
    const double l = std::hypot(rx, x[1]);
    grad << rx / l, x[1] / l, 0.0, 0.0, -rx / l;
  };
  dbl.guards = {liftoff, leading, fall_guard(params), backwards_guard()};
  return hybrid::HybridSystem({single, dbl});
}

std::vector<std::string> passive_slip_failure_guards() {
  return {"fall", "backwards", "leading_liftoff", "flight"};
}

double passive_slip_energy(const SlipParams& p, VecRef x) {
  if (x.size() != 4 && x.size() != 5) {
    throw std::invalid_argument("passive_slip_energy: expected a state of size 4 or 5, got " +
                                std::to_string(x.size()));
  }
  const double m = p.hip_mass, l0 = p.rest_length, k = p.stiffness;
  const double l1 = std::hypot(x[0], x[1]);
  double h = (x[2] * x[2] + x[3] * x[3]) / (2.0 * m) + m * p.gravity * x[1] + 0.5 * k * (l0 - l1) * (l0 - l1);
  if (x.size() == 5) {
    const double l2 = std::hypot(x[0] - x[4], x[1]);
    h += 0.5 * k * (l0 - l2) * (l0 - l2);
  }
  return h;
}

hybrid::HybridSystem make_passive_slip_with_midstance(const SlipParams& params) {
  std::vector<hybrid::Mode> modes = make_passive_slip(params).modes();
  hybrid::Guard mid;
  mid.name = "midstance";
  mid.direction = hybrid::Crossing::kRising;
  mid.terminal = true;
  mid.function = [](double, VecRef x) { return x[0]; };
  mid.gradient = [](double, VecRef, VecOut grad) { grad << 1.0, 0.0, 0.0, 0.0; };
  modes[0].guards.push_back(mid);
  hybrid::Guard mid_double;  // pass-through: logged, no reset, no restart
  mid_double.name = "mid_double";
  mid_double.direction = hybrid::Crossing::kRising;
  mid_double.function = [](double, VecRef x) { return 2.0 * x[0] - x[4]; };
  mid_double.gradient = [](double, VecRef, VecOut grad) { grad << 2.0, 0.0, 0.0, 0.0, -1.0; };
  modes[1].guards.push_back(mid_double);
  return hybrid::HybridSystem(std::move(modes));
}

hybrid::SimulatorOptions GaitSearchOptions::default_simulator() {
  hybrid::SimulatorOptions s;
  s.backend = hybrid::Backend::kCvode;
  s.rtol = 1e-11;
  s.atol = 1e-12;
  s.record_dense_output = false;
  return s;
}

void GaitSearchOptions::validate() const {
  simulator.validate();
  if (scan_points < 3) throw std::invalid_argument("GaitSearchOptions: scan_points must be >= 3");
  if (!(height_tolerance > 0.0))
    throw std::invalid_argument("GaitSearchOptions: height_tolerance must be > 0");
  if (!(max_time > 0.0)) throw std::invalid_argument("GaitSearchOptions: max_time must be > 0");
}

namespace {

/// p1 at mid-stance for height y and energy E, or NaN when E is too small.
double midstance_momentum(const SlipParams& p, double y, double energy) {
  const double m = p.hip_mass;
  const double spring = 0.5 * p.stiffness * (p.rest_length - y) * (p.rest_length - y);
  const double kinetic = energy - m * p.gravity * y - spring;
  if (!(kinetic > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return std::sqrt(2.0 * m * kinetic);
}

PassiveGait shoot(hybrid::Simulator& sim, const SlipParams& p, double y, double energy, double max_time) {
  PassiveGait gait;
  gait.energy = energy;
  gait.midstance_height = y;
  const double p1 = midstance_momentum(p, y, energy);
  if (!std::isfinite(p1)) {
    gait.message = "energy too small for this mid-stance height";
    return gait;
  }
  gait.midstance_state = Vector{{0.0, y, p1, 0.0}};
  const hybrid::SimulationResult r = sim.run(0, 0.0, gait.midstance_state, max_time);
  const auto& ev = r.trajectory.events;
  const bool normal = r.status.reason == hybrid::StopReason::kTerminalEvent && ev.size() == 4 &&
                      ev[0].guard_name == "touchdown" && ev[1].guard_name == "mid_double" &&
                      ev[2].guard_name == "liftoff" && ev[3].guard_name == "midstance";
  if (!normal) {
    std::ostringstream msg;
    msg << "no walking step: stopped with " << hybrid::to_string(r.status.reason) << " after " << ev.size()
        << " events";
    if (!ev.empty()) msg << " (last: " << ev.back().guard_name << ")";
    gait.message = msg.str();
    return gait;
  }
  gait.touchdown_state = ev[0].state_before;
  gait.liftoff_state = ev[2].state_before;
  gait.step_length = ev[2].state_before[4];
  gait.step_time = ev[3].time;
  gait.speed = gait.step_length / gait.step_time;
  gait.double_support_time = ev[2].time - ev[0].time;
  gait.single_support_time = gait.step_time - gait.double_support_time;
  gait.shooting_residual = ev[1].state_before[3];  // signed p2 at mid double support
  gait.return_height_error = std::abs(ev[3].state_before[1] - y);
  gait.found = true;
  gait.message = "step";
  return gait;
}

}  // namespace

PassiveGait passive_step_from_midstance(const SlipParams& params, double height, double energy,
                                        const GaitSearchOptions& options) {
  options.validate();
  hybrid::Simulator sim(make_passive_slip_with_midstance(params), options.simulator);
  PassiveGait g = shoot(sim, params, height, energy, options.max_time);
  g.shooting_residual = std::abs(g.shooting_residual);
  return g;
}

std::vector<PassiveGait> passive_gaits_at_energy(const SlipParams& params, double energy,
                                                 const GaitSearchOptions& options) {
  options.validate();
  params.validate();
  hybrid::Simulator sim(make_passive_slip_with_midstance(params), options.simulator);
  const double y_lo = params.rest_length * std::sin(params.attack_angle);
  const double y_hi = params.rest_length;
  const int n = options.scan_points;
  std::vector<double> ys(n), fs(n);
  auto f = [&](double y) {
    const PassiveGait g = shoot(sim, params, y, energy, options.max_time);
    return g.found ? g.shooting_residual : std::numeric_limits<double>::quiet_NaN();
  };
  for (int i = 0; i < n; ++i) {
    ys[i] = y_lo + (y_hi - y_lo) * (i + 0.5) / n;
    fs[i] = f(ys[i]);
  }
  std::vector<PassiveGait> gaits;
  for (int i = 0; i + 1 < n; ++i) {
    if (!std::isfinite(fs[i]) || !std::isfinite(fs[i + 1])) continue;
    if ((fs[i] > 0.0) == (fs[i + 1] > 0.0)) continue;
    const HeightRoot root = refine_height(f, ys[i], ys[i + 1], fs[i], fs[i + 1], options.height_tolerance);
    if (!std::isfinite(root.height)) continue;
    PassiveGait g = shoot(sim, params, root.height, energy, options.max_time);
    // A symmetric period-one gait returns to its mid-stance height (a consistency check).
    if (!g.found || g.return_height_error > 1e-6 * params.rest_length) continue;
    g.shooting_residual = std::abs(g.shooting_residual);
    g.message = root.at_iteration_limit ? "symmetric gait (height solve stopped at its iteration limit)"
                                        : "symmetric gait";
    gaits.push_back(std::move(g));
  }
  return gaits;
}

PassiveGait find_passive_gait(const SlipParams& params, double energy, const GaitSearchOptions& options) {
  std::vector<PassiveGait> gaits = passive_gaits_at_energy(params, energy, options);
  if (gaits.empty()) {
    PassiveGait none;
    none.energy = energy;
    std::ostringstream msg;
    msg << "no symmetric gait at E = " << energy << " J";
    none.message = msg.str();
    return none;
  }
  return gaits.back();
}

PassiveGait find_passive_gait_at_speed(const SlipParams& params, double speed, double energy_lo,
                                       double energy_hi, const GaitSearchOptions& options) {
  PassiveGait a = find_passive_gait(params, energy_lo, options);
  PassiveGait b = find_passive_gait(params, energy_hi, options);
  if (!a.found || !b.found) {
    PassiveGait none;
    none.message = "find_passive_gait_at_speed: no gait at an end of the energy bracket";
    return none;
  }
  const double fa = a.speed - speed, fb = b.speed - speed;
  if (fa == 0.0) return a;
  if (fb == 0.0) return b;
  if ((fa > 0.0) == (fb > 0.0)) {
    std::ostringstream msg;
    msg << "find_passive_gait_at_speed: the speed " << speed
        << " m/s is not bracketed by the energy bracket (" << a.speed << " m/s at " << energy_lo << " J, "
        << b.speed << " m/s at " << energy_hi << " J)";
    b.found = false;
    b.message = msg.str();
    return b;
  }
  // TOMS 748 (Alefeld, Potra & Shi 1995; Boost.Math toms748_solve) on E to 50 bits; the answer is
  // the evaluated gait closest in speed (on the final bracket, within ~1e-13 J of the root).
  PassiveGait best = std::abs(fa) < std::abs(fb) ? std::move(a) : std::move(b);
  double best_error = std::abs(best.speed - speed);
  int evaluations = 0;
  double failed_energy = std::numeric_limits<double>::quiet_NaN();
  auto speed_error = [&](double e) {
    ++evaluations;
    PassiveGait c = find_passive_gait(params, e, options);
    if (!c.found) {
      failed_energy = e;
      throw NoValue{};
    }
    const double r = c.speed - speed;
    if (std::abs(r) < best_error) {
      best_error = std::abs(r);
      best = std::move(c);
    }
    return r;
  };
  constexpr std::uintmax_t kMaxIterations = 40;
  std::uintmax_t iterations = kMaxIterations;
  const bool ordered = energy_lo < energy_hi;  // toms748_solve wants a < b
  bool bracket_closed = false;
  try {
    const auto [e_lo, e_hi] = boost::math::tools::toms748_solve(
        speed_error, ordered ? energy_lo : energy_hi, ordered ? energy_hi : energy_lo, ordered ? fa : fb,
        ordered ? fb : fa, BracketTolerance{}, iterations);
    bracket_closed = e_lo == e_hi || BracketTolerance{}(e_lo, e_hi);
  } catch (const NoValue&) {
  }
  // A closed bracket around a jump of the speed (a change of gait family) is no solution.
  if (bracket_closed && best_error < 1e-9) return best;
  std::ostringstream msg;
  msg << "find_passive_gait_at_speed: the solve on E did not reach the speed (";
  if (std::isfinite(failed_energy))
    msg << "no gait at E = " << failed_energy << " J inside the bracket";
  else
    msg << evaluations << " of " << kMaxIterations << " evaluations, |v - v*| = " << best_error << " m/s";
  msg << ")";
  best.found = false;
  best.message = msg.str();
  return best;
}

}  // namespace stride::models::slip
