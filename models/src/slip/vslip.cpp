#include "stride/models/slip/vslip.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace stride::models::slip {

namespace {

using hybrid::MatOut;
using hybrid::VecOut;
using hybrid::VecRef;

int mech_size(VslipPhase phase) { return phase == VslipPhase::kSingle ? 5 : 6; }

double ground_at(const GroundProfile& ground, double x) { return ground ? ground(x) : 0.0; }

/// Geometry of one leg: r = hip − foot, L = |r|.
struct Leg {
  Eigen::Vector2d r;
  double length;
};

Leg leg(VecRef x, double c, const GroundProfile& ground) {
  Leg l;
  l.r = Eigen::Vector2d(x[0] - c, x[1] - ground_at(ground, c));
  l.length = l.r.norm();
  return l;
}

}  // namespace

void VslipOptions::validate() const {
  if (wrap && audit) throw std::invalid_argument("VslipOptions: wrap requires audit = false");
  if (wrap && ground)
    throw std::invalid_argument("VslipOptions: wrap requires flat ground (no ground profile)");
}

VslipPhase vslip_phase(int mode) {
  if (mode < 0 || mode > 3) {
    throw std::invalid_argument("vslip_phase: expected a mode index in [0, 3], got " + std::to_string(mode));
  }
  return static_cast<VslipPhase>(mode);
}

double vslip_energy(const SlipParams& p, VslipPhase phase, VecRef x, const GroundProfile& ground) {
  const int n = mech_size(phase);
  if (x.size() < n) {
    throw std::invalid_argument("vslip_energy: expected a state of size " + std::to_string(n) + ", got " +
                                std::to_string(x.size()));
  }
  const double m = p.hip_mass, l0 = p.rest_length, k = p.stiffness;
  const Leg l1 = leg(x, x[4], ground);
  double h = (x[2] * x[2] + x[3] * x[3]) / (2.0 * m) + m * p.gravity * x[1] +
             0.5 * k * (l0 - l1.length) * (l0 - l1.length);
  if (phase != VslipPhase::kSingle) {
    const Leg l2 = leg(x, x[5], ground);
    h += 0.5 * k * (l0 - l2.length) * (l0 - l2.length);
  }
  return h;
}

VslipControl vslip_control(const SlipParams& p, const ReferenceGait& ref, VslipPhase phase, VecRef x,
                           const GroundProfile& ground) {
  const int n = mech_size(phase);
  if (x.size() < n) {
    throw std::invalid_argument("vslip_control: expected a state of size " + std::to_string(n) + ", got " +
                                std::to_string(x.size()));
  }
  const double m = p.hip_mass, l0 = p.rest_length, k0 = p.stiffness;
  const bool dbl = phase != VslipPhase::kSingle;
  const double q1 = x[0], q2 = x[1], v1 = x[2] / m, v2 = x[3] / m;
  const Leg l1 = leg(x, x[4], ground);
  const Leg l2 = dbl ? leg(x, x[5], ground) : Leg{Eigen::Vector2d::Zero(), l0};
  // Drift force F = −∂H/∂q and input columns B_i = ∂φ_i/∂q.
  Eigen::Vector2d force(0.0, -m * p.gravity);
  force += k0 * (l0 - l1.length) / l1.length * l1.r;
  Eigen::Vector2d b1 = (l0 - l1.length) / l1.length * l1.r, b2 = Eigen::Vector2d::Zero();
  if (dbl) {
    force += k0 * (l0 - l2.length) / l2.length * l2.r;
    b2 = (l0 - l2.length) / l2.length * l2.r;
  }
  const double s = ref.height_slope(q1), kappa = ref.height_curvature(q1);
  VslipControl c;
  c.h1 = ref.height(q1) + ground_at(ground, x[4]) - q2;  // height above the stance (trailing) foot
  c.h2 = ref.speed(q1) - v1;
  c.lf_h1 = s * v1 - v2;
  c.lf2_h1 = kappa * v1 * v1 + (s * force[0] - force[1]) / m;
  c.lf_h2 = ref.speed_slope(q1) * v1 - force[0] / m;
  c.lg_lf_h1 << (s * b1[0] - b1[1]) / m, (s * b2[0] - b2[1]) / m;
  c.lg_h2 << -b1[0] / m, -b2[0] / m;
  const double w = c.lf2_h1 + p.kappa_d * c.lf_h1 + p.kappa_p * c.h1;
  switch (phase) {
    case VslipPhase::kSingle:
      c.law = 8;
      c.u_unsaturated << -w / c.lg_lf_h1[0], 0.0;
      break;
    case VslipPhase::kDoubleTouchdown:
    case VslipPhase::kDoubleLiftoff: {
      c.law = 9;
      const double aat = c.lg_lf_h1.squaredNorm();
      c.u_unsaturated = aat > 0.0 ? Eigen::Vector2d(-c.lg_lf_h1 * w / aat) : Eigen::Vector2d::Zero();
      break;
    }
    case VslipPhase::kDouble: {
      c.law = 10;
      Eigen::Matrix2d a;
      a.row(0) = c.lg_lf_h1.transpose();
      a.row(1) = c.lg_h2.transpose();
      const Eigen::Vector2d rhs(w, c.lf_h2 + p.kappa_v * c.h2);
      c.u_unsaturated = -a.partialPivLu().solve(rhs);
      break;
    }
  }
  const Eigen::Vector2d raw = Eigen::Vector2d::Constant(k0) + c.u_unsaturated;
  c.stiffness = raw.cwiseMax(p.stiffness_min).cwiseMin(p.stiffness_max);
  if (!dbl) c.stiffness[1] = k0;
  c.saturated = (raw[0] != c.stiffness[0]) || (dbl && raw[1] != c.stiffness[1]);
  c.u = c.saturated ? Eigen::Vector2d(c.stiffness - Eigen::Vector2d::Constant(k0)) : c.u_unsaturated;
  if (!dbl) c.u[1] = 0.0;
  c.output << b1.dot(Eigen::Vector2d(v1, v2)), b2.dot(Eigen::Vector2d(v1, v2));
  c.port_power = c.output.dot(c.u);
  return c;
}

hybrid::PortHamiltonianFlow make_vslip_port_hamiltonian(const SlipParams& params,
                                                        std::shared_ptr<const ReferenceGait> reference,
                                                        VslipPhase phase, GroundProfile ground) {
  params.validate();
  if (!reference) throw std::invalid_argument("make_vslip_port_hamiltonian: null reference");
  const int n = mech_size(phase);
  const bool dbl = phase != VslipPhase::kSingle;
  const SlipParams p = params;
  hybrid::PortHamiltonianSpec spec;
  spec.dimension = n;
  spec.inputs = 2;
  spec.hamiltonian = [p, phase, ground](double, VecRef x) { return vslip_energy(p, phase, x, ground); };
  spec.gradient = [p, dbl, ground](double, VecRef x, VecOut g) {
    const double m = p.hip_mass, l0 = p.rest_length, k = p.stiffness;
    g.setZero();
    g[1] = m * p.gravity;
    g[2] = x[2] / m;
    g[3] = x[3] / m;
    // ∂/∂q of ½ k (L0 − L)² = −k (L0 − L) r / L; ∂/∂c = +k (L0 − L) r_x / L (flat foot height).
    const int legs = dbl ? 2 : 1;
    for (int i = 0; i < legs; ++i) {
      const Leg l = leg(x, x[4 + i], ground);
      const Eigen::Vector2d dq = -k * (l0 - l.length) / l.length * l.r;
      g[0] += dq[0];
      g[1] += dq[1];
      g[4 + i] = -dq[0];
    }
  };
  spec.interconnection = [](double, VecRef, MatOut j) {
    j(0, 2) = 1.0;
    j(1, 3) = 1.0;
    j(2, 0) = -1.0;
    j(3, 1) = -1.0;
  };
  spec.input_matrix = [p, dbl, ground](double, VecRef x, MatOut b) {
    const double l0 = p.rest_length;
    const Leg l1 = leg(x, x[4], ground);
    b.block<2, 1>(2, 0) = (l0 - l1.length) / l1.length * l1.r;
    if (dbl) {
      const Leg l2 = leg(x, x[5], ground);
      b.block<2, 1>(2, 1) = (l0 - l2.length) / l2.length * l2.r;
    }
  };
  spec.input = [p, reference, phase, ground](double, VecRef x, VecOut u) {
    u = vslip_control(p, *reference, phase, x, ground).u;
  };
  return hybrid::PortHamiltonianFlow(std::move(spec));
}

std::vector<std::string> vslip_failure_guards() { return {"fall", "backwards", "flight", "leading_liftoff"}; }

namespace {

/// Guard on the length of leg i (foot coordinate x[4 + i]) minus `offset`.
hybrid::Guard leg_guard(std::string name, int i, double offset, hybrid::Crossing dir, std::string target,
                        const GroundProfile& ground) {
  hybrid::Guard g;
  g.name = std::move(name);
  g.direction = dir;
  g.target_mode = std::move(target);
  g.function = [i, offset, ground](double, VecRef x) { return leg(x, x[4 + i], ground).length - offset; };
  g.gradient = [i, ground](double, VecRef x, VecOut grad) {
    const Leg l = leg(x, x[4 + i], ground);
    grad.setZero();
    grad[0] = l.r[0] / l.length;
    grad[1] = l.r[1] / l.length;
    grad[4 + i] = -l.r[0] / l.length;
  };
  return g;
}

hybrid::Guard terminal(hybrid::Guard g) {
  g.terminal = true;
  g.target_mode.clear();
  return g;
}

hybrid::Guard simple_guard(std::string name, int index, double offset, hybrid::Crossing dir) {
  hybrid::Guard g;
  g.name = std::move(name);
  g.direction = dir;
  g.terminal = true;
  g.function = [index, offset](double, VecRef x) { return x[index] - offset; };
  g.gradient = [index](double, VecRef, VecOut grad) {
    grad.setZero();
    grad[index] = 1.0;
  };
  return g;
}

}  // namespace

hybrid::HybridSystem make_vslip(const SlipParams& params, std::shared_ptr<const ReferenceGait> reference,
                                const VslipOptions& options) {
  params.validate();
  options.validate();
  if (!reference) throw std::invalid_argument("make_vslip: null reference");
  const int extra = options.audit ? 2 : 0;
  const double l0 = params.rest_length, le = params.transition_margin;
  const double y_td = l0 * std::sin(params.attack_angle), x_td = l0 * std::cos(params.attack_angle);
  const double shift = options.wrap ? reference->step_length() : 0.0;
  const GroundProfile ground = options.ground;
  const bool audit = options.audit;

  std::vector<hybrid::Mode> modes(4);
  for (int i = 0; i < 4; ++i) {
    const VslipPhase phase = static_cast<VslipPhase>(i);
    const int n = mech_size(phase);
    modes[i].name = kVslipModeNames[i];
    modes[i].dimension = n + extra;
    const hybrid::PortHamiltonianFlow phf = make_vslip_port_hamiltonian(params, reference, phase, ground);
    if (audit) {
      modes[i].flow.rhs = [p = params, reference, phf, phase, ground, n](double t, VecRef x, VecOut dx) {
        const auto xs = x.head(n);
        phf.evaluate(t, xs, dx.head(n));
        const double power = vslip_control(p, *reference, phase, xs, ground).port_power;
        dx[n] = power;
        dx[n + 1] = std::abs(power);
      };
    } else {
      modes[i].flow = phf.flow();
    }
  }
  const auto fall = simple_guard("fall", 1, 0.5 * l0, hybrid::Crossing::kFalling);
  const auto backwards = simple_guard("backwards", 2, 0.0, hybrid::Crossing::kFalling);

  // single
  hybrid::Guard touchdown;
  touchdown.name = "touchdown";
  touchdown.direction = hybrid::Crossing::kFalling;
  touchdown.target_mode = kVslipModeNames[1];
  touchdown.function = [y_td, x_td, ground](double, VecRef x) {
    return x[1] - y_td - ground_at(ground, x[0] + x_td);
  };
  touchdown.gradient = [](double, VecRef, VecOut grad) {
    grad.setZero();
    grad[1] = 1.0;
  };
  touchdown.reset = [x_td, audit](double, VecRef x) {
    Vector y(audit ? 8 : 6);
    y.head(5) = x.head(5);
    y[5] = x[0] + x_td;
    if (audit) y.tail(2) = x.tail(2);
    return y;
  };
  touchdown.reset_jacobian = [audit](double, VecRef, MatOut j) {
    j.topLeftCorner(5, 5).setIdentity();
    j(5, 0) = 1.0;
    if (audit) j.bottomRightCorner(2, 2).setIdentity();
  };
  modes[0].guards = {touchdown, fall, backwards,
                     terminal(leg_guard("flight", 0, l0, hybrid::Crossing::kRising, "", ground))};

  hybrid::Guard liftoff = leg_guard("liftoff", 0, l0, hybrid::Crossing::kRising, kVslipModeNames[0], ground);
  liftoff.reset = [shift, audit](double, VecRef x) {
    Vector y(audit ? 7 : 5);
    y << x[0] - shift, x[1], x[2], x[3], x[5] - shift;
    if (audit) y.tail(2) = x.tail(2);
    return y;
  };
  liftoff.reset_jacobian = [audit](double, VecRef, MatOut j) {
    j.topLeftCorner(4, 4).setIdentity();
    j(4, 5) = 1.0;
    if (audit) j.bottomRightCorner(2, 2).setIdentity();
  };
  const auto leading_liftoff =
      terminal(leg_guard("leading_liftoff", 1, l0, hybrid::Crossing::kRising, "", ground));

  modes[1].guards = {
      leg_guard("leading_band_exit", 1, l0 - le, hybrid::Crossing::kFalling, kVslipModeNames[2], ground),
      liftoff, fall, backwards, leading_liftoff};
  modes[2].guards = {
      leg_guard("trailing_band", 0, l0 - le, hybrid::Crossing::kRising, kVslipModeNames[3], ground),
      leg_guard("leading_band", 1, l0 - le, hybrid::Crossing::kRising, kVslipModeNames[1], ground),
      fall,
      backwards,
      liftoff,
      leading_liftoff};
  modes[3].guards = {
      liftoff,
      leg_guard("trailing_band_exit", 0, l0 - le, hybrid::Crossing::kFalling, kVslipModeNames[2], ground),
      fall, backwards, leading_liftoff};
  return hybrid::HybridSystem(std::move(modes));
}

hybrid::SimulatorOptions vslip_simulator_options() {
  hybrid::SimulatorOptions s;
  s.backend = hybrid::Backend::kCvode;
  s.rtol = 1e-10;
  s.atol = 1e-11;
  return s;
}

VslipRun simulate_vslip(const SlipParams& params, std::shared_ptr<const ReferenceGait> reference,
                        const Vector& x0, int steps, const VslipOptions& options, int samples_per_step,
                        bool keep_samples, const hybrid::SimulatorOptions& simulator) {
  if (x0.size() != 5) {
    throw std::invalid_argument("simulate_vslip: x0: expected 5, got " + std::to_string(x0.size()));
  }
  if (steps < 1) throw std::invalid_argument("simulate_vslip: steps must be >= 1");
  VslipOptions opt = options;
  opt.audit = true;
  opt.wrap = false;
  hybrid::SimulatorOptions so = simulator;
  so.record_dense_output = true;
  std::vector<hybrid::Mode> modes = make_vslip(params, reference, opt).modes();
  // Stop at the `steps`-th touchdown: a counter cannot live in the immutable system, so run one
  // step at a time with the touchdown made terminal.
  for (auto& g : modes[0].guards) {
    if (g.name == "touchdown") g.terminal = true;
  }
  hybrid::Simulator sim(hybrid::HybridSystem(std::move(modes)), so);
  VslipRun run;
  Vector x(7);
  x << x0, 0.0, 0.0;
  run.energy_start = vslip_energy(params, VslipPhase::kSingle, x, opt.ground);
  const double q1_start = x0[0];
  double t = 0.0;
  int mode = 0;
  {
    // A start on the touchdown surface (e.g. a touchdown-section state, g = 0 with q2 falling)
    // would be re-armed, not fired, by the simulator: take that touchdown here.
    const hybrid::Mode& single = sim.system().mode(0);
    const hybrid::Guard& td = single.guards[0];
    Vector dx(7);
    single.flow.rhs(0.0, x, dx);
    if (std::abs(td.function(0.0, x)) <= so.rearm_tolerance && dx[1] < 0.0) {
      x = td.reset(0.0, x);
      mode = 1;
    }
  }
  run.min_stiffness = params.stiffness;
  run.max_stiffness = params.stiffness;
  for (int s = 0; s < steps; ++s) {
    hybrid::SimulationResult r = sim.run(mode, t, x, t + 20.0);
    run.status = r.status;
    const auto& ev = r.trajectory.events;
    const bool touched = r.status.reason == hybrid::StopReason::kTerminalEvent && !ev.empty() &&
                         ev.back().guard_name == "touchdown";
    // samples of this step
    double mh1 = 0.0, mh2 = 0.0;
    const double t0 = r.trajectory.t_begin(), t1 = r.trajectory.t_end();
    for (int i = 0; i <= samples_per_step; ++i) {
      // t0 + (t1 − t0)·i/n can round past t1 at i = n (segment_at would throw): clamp.
      const double ts = std::min(t1, t0 + (t1 - t0) * i / samples_per_step);
      const int seg = r.trajectory.segment_at(ts);
      const hybrid::Segment& sg = r.trajectory.segments[seg];
      const Vector xs = sg.sample(ts);
      const VslipPhase ph = vslip_phase(sg.mode);
      const VslipControl c = vslip_control(params, *reference, ph, xs, opt.ground);
      mh1 = std::max(mh1, std::abs(c.h1));
      mh2 = std::max(mh2, std::abs(c.h2));
      run.saturated = run.saturated || c.saturated;
      const int legs = ph == VslipPhase::kSingle ? 1 : 2;
      for (int l = 0; l < legs; ++l) {
        run.min_stiffness = std::min(run.min_stiffness, c.stiffness[l]);
        run.max_stiffness = std::max(run.max_stiffness, c.stiffness[l]);
      }
      if (keep_samples) {
        VslipSample smp;
        smp.t = ts;
        smp.mode = sg.mode;
        smp.x = xs;
        smp.control = c;
        smp.energy = vslip_energy(params, ph, xs, opt.ground);
        run.samples.push_back(std::move(smp));
      }
    }
    run.max_h1.push_back(mh1);
    run.max_h2.push_back(mh2);
    if (keep_samples) {
      for (auto& seg : r.trajectory.segments) run.trajectory.segments.push_back(std::move(seg));
      for (auto& e : r.trajectory.events) run.trajectory.events.push_back(e);
    }
    if (!touched) break;
    const Vector& xm = ev.back().state_before;  // single-support state at touchdown (size 7)
    run.steps = s + 1;
    run.touchdown_states.push_back(xm.head(5));
    run.touchdown_times.push_back(ev.back().time);
    run.time = ev.back().time;
    run.distance = xm[0] - q1_start;
    run.port_work = xm[5];
    run.abs_port_work = xm[6];
    run.energy_end = vslip_energy(params, VslipPhase::kSingle, xm, opt.ground);
    t = r.final_time;
    x = r.final_state;  // after the touchdown reset (a terminal guard still applies its reset)
    mode = r.final_mode;
  }
  run.completed = run.steps == steps;
  if (run.steps > 0) {
    run.speed = run.distance / run.time;
    run.cost_of_transport = run.abs_port_work / (params.hip_mass * params.gravity * run.distance);
    run.audit_error = std::abs(run.energy_end - run.energy_start - run.port_work) /
                      std::max(1.0, std::abs(run.energy_start));
  }
  return run;
}

GroundProfile ground_step(double edge, double height) {
  return [edge, height](double x) { return x >= edge ? height : 0.0; };
}

VslipStepResponse vslip_step_response(const SlipParams& params,
                                      std::shared_ptr<const ReferenceGait> reference, double height,
                                      int steps, double edge_steps, double tolerance,
                                      const hybrid::SimulatorOptions& simulator) {
  if (!reference) throw std::invalid_argument("vslip_step_response: null reference");
  VslipStepResponse r;
  r.height = height;
  r.tolerance = tolerance;
  const Vector x0 = reference->touchdown_state();
  VslipOptions o;
  o.ground = ground_step(x0[0] + edge_steps * reference->step_length(), height);
  r.run = simulate_vslip(params, reference, x0, steps, o, 100, false, simulator);
  r.survived = r.run.completed;
  if (!r.survived) r.failure = r.run.status.message;
  const int n = static_cast<int>(r.run.max_h1.size());
  for (int i = 0; i < n; ++i) {
    if (r.run.max_h1[i] > tolerance) {
      r.disturbed_step = i;
      break;
    }
  }
  if (r.disturbed_step >= 0) {
    for (int i = r.disturbed_step + 1; i < n; ++i) {
      if (r.run.max_h1[i] < tolerance) {
        r.steps_to_recover = i - r.disturbed_step;
        break;
      }
    }
  }
  return r;
}

}  // namespace stride::models::slip
