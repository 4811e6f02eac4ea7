/// \file swing_walks.cpp
/// Walking the swing-leg models (V-SLIP with feet and with knees) for a number of steps: average
/// speed, cost of transport and energy audit (walk_steps), and the response to a single step in
/// the ground (swing_step_response); split from vslip_feet.cpp, which holds the model itself.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "size_check.hpp"
#include "stride/models/slip/vslip_feet.hpp"

namespace stride::models::slip {

using Vec = Eigen::VectorXd;

namespace {

using detail::check_size;

}  // namespace

WalkResult walk_steps(const hybrid::HybridSystem& system, const Eigen::VectorXd& x0, int steps,
                      const hybrid::SimulatorOptions& options,
                      const std::function<double(const Eigen::VectorXd&)>& single_support_energy,
                      double total_mass, double gravity) {
  const int ss = system.mode_index("single_support");
  const int dim = system.mode(ss).dimension;
  const int base = dim - kAuditStates;
  if (x0.size() != base) {
    std::ostringstream msg;
    msg << "walk_steps: expected " << base << " entries, got " << x0.size();
    throw std::invalid_argument(msg.str());
  }
  if (steps < 1) throw std::invalid_argument("walk_steps: expected steps >= 1, got " + std::to_string(steps));
  WalkResult result;
  hybrid::SimulatorOptions opts = options;
  opts.record_dense_output = false;
  hybrid::Simulator sim(system, opts);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(dim);
  x.head(base) = x0;
  const double h0 = single_support_energy(x0);
  double t = 0.0;
  for (int k = 0; k < steps; ++k) {
    const hybrid::SimulationResult r = sim.run(ss, t, x, t + 20.0);
    if (r.status.reason != hybrid::StopReason::kTerminalEvent || r.trajectory.events.empty() ||
        r.trajectory.events.back().guard_name != "lift_off") {
      result.message =
          "step " + std::to_string(k) + ": " + std::string(hybrid::to_string(r.status.reason)) +
          (r.trajectory.events.empty() ? std::string() : " after " + r.trajectory.events.back().guard_name) +
          " " + r.status.message;
      break;
    }
    t = r.final_time;
    x = r.final_state;
    result.lift_off_times.push_back(t);
    result.steps = k + 1;
  }
  result.ok = result.steps == steps;
  result.time = t;
  result.final_state = x.head(base);
  const Eigen::VectorXd a = x.tail(kAuditStates);
  result.abs_port_work = a[0];
  result.port_work = a[1];
  result.touchdown_loss = a[2];
  result.lift_off_gain = a[3];
  result.distance = x[0] + a[4] - x0[0];
  result.average_speed = t > 0.0 ? result.distance / t : 0.0;
  result.cost_of_transport = result.distance > 0.0 ? a[0] / (total_mass * gravity * result.distance) : 0.0;
  result.energy_change = single_support_energy(result.final_state) - h0;
  const double exchanged = a[0] + a[2] + a[3];
  result.audit_residual =
      exchanged > 0.0 ? std::abs(result.energy_change - (a[1] - a[2] + a[3])) / exchanged : 0.0;
  return result;
}

WalkResult walk_vslip_feet(const VslipFeetParams& p, const HipReference& ref, const Eigen::VectorXd& x0,
                           int steps, const hybrid::SimulatorOptions& options) {
  const hybrid::HybridSystem system = make_vslip_feet(p, ref, {.audit = true, .terminal_lift_off = true});
  return walk_steps(
      system, x0, steps, options, [p](const Eigen::VectorXd& x) { return feet_single_support_energy(p, x); },
      p.total_mass(), p.gravity);
}

hybrid::SimulatorOptions swing_step_simulator_options() {
  hybrid::SimulatorOptions s;
  s.backend = hybrid::Backend::kCvode;
  s.rtol = 1e-10;
  s.atol = 1e-12;
  s.record_dense_output = false;
  return s;
}

namespace {
/// The double-support states just before each lift-off of a walk of `steps` lift-offs; stops at a
/// failure and reports it in `failure`.
std::vector<Vec> lift_off_states(const hybrid::HybridSystem& system, const Vec& x0, int steps,
                                 const hybrid::SimulatorOptions& options, std::string& failure) {
  const int ss = system.mode_index("single_support");
  if (x0.size() != system.mode(ss).dimension) {
    std::ostringstream msg;
    msg << "swing_step_response: x0: expected " << system.mode(ss).dimension << ", got " << x0.size();
    throw std::invalid_argument(msg.str());
  }
  hybrid::SimulatorOptions opts = options;
  opts.record_dense_output = false;
  hybrid::Simulator sim(system, opts);
  std::vector<Vec> out;
  Vec x = x0;
  double t = 0.0;
  for (int k = 0; k < steps; ++k) {
    const hybrid::SimulationResult r = sim.run(ss, t, x, t + 20.0);
    const auto& ev = r.trajectory.events;
    if (r.status.reason != hybrid::StopReason::kTerminalEvent || ev.empty() ||
        ev.back().guard_name != "lift_off") {
      failure = "step " + std::to_string(k) + ": " +
                (ev.empty() ? std::string(hybrid::to_string(r.status.reason)) : ev.back().guard_name) + " " +
                r.status.message;
      break;
    }
    out.push_back(ev.back().state_before.head(kDoubleSupportDim));
    t = r.final_time;
    x = r.final_state;
  }
  return out;
}
}  // namespace

SwingStepResponse swing_step_response(const hybrid::HybridSystem& flat, const hybrid::HybridSystem& rough,
                                      const GroundProfile& ground, double edge, double height,
                                      double step_length, double hip_mass, const Vec& x0, int steps,
                                      double tolerance, const hybrid::SimulatorOptions& options) {
  if (steps < 1)
    throw std::invalid_argument("swing_step_response: expected steps >= 1, got " + std::to_string(steps));
  SwingStepResponse r;
  r.height = height;
  r.edge = edge;
  r.tolerance = tolerance;
  std::string flat_failure;
  const std::vector<Vec> ref = lift_off_states(flat, x0, steps, options, flat_failure);
  const std::vector<Vec> got = lift_off_states(rough, x0, steps, options, r.failure);
  r.steps = static_cast<int>(got.size());
  r.survived = r.steps == steps;
  const std::size_t n = std::min(ref.size(), got.size());
  for (std::size_t k = 0; k < n; ++k) {
    const Vec& a = got[k];
    const Vec& b = ref[k];
    const double shift = static_cast<double>(k) * step_length;  // the flat run's shifts so far
    double d = std::abs(a[0] - shift - b[0]);
    d = std::max(d, std::abs(a[1] - detail::ground_height(ground, a[4]) - b[1]));
    d = std::max(d, std::abs(a[2] - b[2]) / hip_mass);
    d = std::max(d, std::abs(a[3] - b[3]) / hip_mass);
    d = std::max(d, std::abs(a[4] - shift - b[4]));
    d = std::max(d, std::abs(a[5] - shift - b[5]));
    r.deviation.push_back(d);
    r.max_deviation = std::max(r.max_deviation, d);
  }
  if (!flat_failure.empty() && r.failure.empty()) r.failure = "flat-ground walk: " + flat_failure;
  for (std::size_t k = 0; k < r.deviation.size(); ++k) {
    if (r.deviation[k] > tolerance) {
      r.disturbed_step = static_cast<int>(k);
      break;
    }
  }
  if (r.disturbed_step >= 0) {
    for (std::size_t k = static_cast<std::size_t>(r.disturbed_step) + 1; k < r.deviation.size(); ++k) {
      if (r.deviation[k] < tolerance) {
        r.steps_to_recover = static_cast<int>(k) - r.disturbed_step;
        break;
      }
    }
  }
  return r;
}

SwingStepResponse vslip_feet_step_response(const VslipFeetParams& p, const HipReference& ref, const Vec& x0,
                                           double height, int steps, double edge_steps, double tolerance,
                                           const hybrid::SimulatorOptions& simulator) {
  check_size("vslip_feet_step_response: x0", x0.size(), kFeetSingleSupportDim, kFeetSingleSupportDim);
  SwingModelOptions o{.audit = false, .terminal_lift_off = true};
  const hybrid::HybridSystem flat = make_vslip_feet(p, ref, o);
  const double edge = x0[6] + edge_steps * ref.step_length;
  o.ground = ground_step(edge, height);
  const hybrid::HybridSystem rough = make_vslip_feet(p, ref, o);
  return swing_step_response(flat, rough, o.ground, edge, height, ref.step_length, p.hip_mass, x0, steps,
                             tolerance, simulator);
}

}  // namespace stride::models::slip
