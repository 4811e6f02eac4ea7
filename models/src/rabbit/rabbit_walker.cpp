// RABBIT under time-scaling control as a hybrid system (see rabbit_walker.hpp).
#include "stride/models/rabbit/rabbit_walker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "stride/hybrid/autodiff.hpp"

namespace stride::models::rabbit {

using hybrid::AutoDiff;
using VecAd = Eigen::Matrix<AutoDiff, Eigen::Dynamic, 1>;

namespace {

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument("RabbitWalker: " + what); }

void check_state(const Eigen::Ref<const Eigen::VectorXd>& x, const char* what) {
  if (x.size() != kTimeScalingStates)
    fail(std::string(what) + ": state size: expected 12, got " + std::to_string(x.size()));
}

VecAd seeded(const Eigen::Ref<const Eigen::VectorXd>& x) {
  VecAd v(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) v[i] = AutoDiff(x[i], x.size(), i);
  return v;
}

// Keeps the worst (most negative margin) violation per name.
void record(std::vector<multibody::ContactViolation>& out, const std::string& name, double t, double value,
            bool smaller_is_worse) {
  for (auto& v : out)
    if (v.name == name) {
      if (smaller_is_worse ? value < v.value : value > v.value) {
        v.value = value;
        v.time = t;
      }
      return;
    }
  out.push_back({name, t, value});
}

}  // namespace

void RabbitWalkerOptions::validate() const {
  controller.validate();
  auto bad = [](const std::string& what, const std::string& expected, double got) {
    fail("options: " + what + ": expected " + expected + ", got " + std::to_string(got));
  };
  if (!(min_inertia > 0.0) || !std::isfinite(min_inertia)) bad("min_inertia", "> 0", min_inertia);
  if (!(max_phase > 1.0) || !std::isfinite(max_phase)) bad("max_phase", "> 1", max_phase);
  if (!(friction_coefficient >= 0.0)) bad("friction_coefficient", ">= 0", friction_coefficient);
  if (!(ground_tolerance >= 0.0)) bad("ground_tolerance", ">= 0", ground_tolerance);
  if (samples < 3) bad("samples", ">= 3", samples);
  if (!(max_step_time > 0.0) || !std::isfinite(max_step_time)) bad("max_step_time", "> 0", max_step_time);
}

RabbitWalker::RabbitWalker(std::shared_ptr<const RabbitModel> model, ReferenceMotion reference,
                           std::shared_ptr<const control::FeedbackLaw> law, RabbitWalkerOptions options)
    : controller_(std::move(model), reference, std::move(law), options.controller),
      options_(std::move(options)) {
  options_.validate();
  build_system();
}

std::vector<std::string> RabbitWalker::failure_guards() {
  return {kRabbitSingularGuard, kRabbitReverseGuard, kRabbitOvershootGuard};
}

void RabbitWalker::flow(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> dx) const {
  check_state(x, "flow");
  if (dx.size() != kTimeScalingStates) fail("flow: dx size: expected 12, got " + std::to_string(dx.size()));
  Eigen::VectorXd out;
  (void)controller_.accelerations<double>(Eigen::VectorXd(x), out);
  dx = out;
}

void RabbitWalker::flow_jacobian(const Eigen::Ref<const Eigen::VectorXd>& x,
                                 Eigen::Ref<Eigen::MatrixXd> jac) const {
  check_state(x, "flow_jacobian");
  if (jac.rows() != kTimeScalingStates || jac.cols() != kTimeScalingStates)
    fail("flow_jacobian: expected a 12 x 12 matrix, got " + std::to_string(jac.rows()) + " x " +
         std::to_string(jac.cols()));
  VecAd out;
  (void)controller_.accelerations<AutoDiff>(seeded(x), out);
  jac.setZero();
  for (int i = 0; i < kTimeScalingStates; ++i)
    if (out[i].derivatives().size() == kTimeScalingStates) jac.row(i) = out[i].derivatives().transpose();
}

double RabbitWalker::swing_height(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  check_state(x, "swing_height");
  const Eigen::VectorXd q = x.head(5);
  return model().swing_ankle(q).y();
}

Eigen::VectorXd RabbitWalker::swing_height_gradient(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  check_state(x, "swing_height_gradient");
  const VecAd q = seeded(x).head(5);
  const AutoDiff z = model().swing_ankle(q).y();
  Eigen::VectorXd g = Eigen::VectorXd::Zero(kTimeScalingStates);
  if (z.derivatives().size() == kTimeScalingStates) g = z.derivatives();
  return g;
}

template <class S>
Eigen::Matrix<S, Eigen::Dynamic, 1> RabbitWalker::reset_impl(
    const Eigen::Matrix<S, Eigen::Dynamic, 1>& x) const {
  const VectorS<S> q = x.head(5), qd = x.segment(5, 5);
  const MatrixS<S> map = model().impact_velocity_map<S>(q);  // E Δ(q⁻), eq. (9)
  const VectorS<S> q_plus = RabbitModel::swap_matrix().template cast<S>() * q;
  const VectorS<S> qd_plus = map * qd;
  const RowVectorS<S> d5 = model().momentum_row(q_plus);
  const VectorS<S> dqds0 = reference().derivative(0.0).template cast<S>();
  VectorS<S> out(kTimeScalingStates);
  out.head(5) = q_plus;
  out.segment(5, 5) = qd_plus;
  out[kPhaseIndex] = x[kPhaseIndex] * 0.0;
  out[kPhaseRateIndex] = d5.dot(qd_plus) / d5.dot(dqds0);  // σ_A⁺ / I(0; q⁺)
  return out;
}

Eigen::VectorXd RabbitWalker::reset(const Eigen::Ref<const Eigen::VectorXd>& x,
                                    Eigen::MatrixXd* jacobian) const {
  check_state(x, "reset");
  if (!x.allFinite()) fail("reset: expected a finite state, got a non-finite one");
  if (jacobian == nullptr) return reset_impl<double>(Eigen::VectorXd(x));
  const VecAd out = reset_impl<AutoDiff>(seeded(x));
  jacobian->setZero(kTimeScalingStates, kTimeScalingStates);
  Eigen::VectorXd plus(kTimeScalingStates);
  for (int i = 0; i < kTimeScalingStates; ++i) {
    plus[i] = out[i].value();
    if (out[i].derivatives().size() == kTimeScalingStates)
      jacobian->row(i) = out[i].derivatives().transpose();
  }
  return plus;
}

RabbitImpactCheck RabbitWalker::impact_check(const Eigen::Ref<const Eigen::VectorXd>& x, double t) const {
  check_state(x, "impact_check");
  RabbitImpactCheck c;
  c.impact = model().impact(x.head(5), x.segment(5, 5));
  const double fz = c.impact.impulse.y(), fx = c.impact.impulse.x();
  if (!(c.impact.liftoff_velocity > 0.0))
    c.violations.push_back({"impact_no_liftoff", t, c.impact.liftoff_velocity});
  if (!(fz > 0.0)) c.violations.push_back({"impact_unilateral", t, fz});
  if (std::abs(fx) > options_.friction_coefficient * fz)
    c.violations.push_back({"impact_friction", t, std::abs(fx) / std::max(fz, 1e-300)});
  return c;
}

Eigen::VectorXd RabbitWalker::state_on_reference(double sdot0) const {
  if (!std::isfinite(sdot0)) fail("state_on_reference: expected a finite rate, got " + std::to_string(sdot0));
  Eigen::VectorXd x(kTimeScalingStates);
  x << reference().position(0.0), reference().derivative(0.0) * sdot0, 0.0, sdot0;
  return x;
}

double RabbitWalker::sdot_for_zeta(double zeta0) const {
  if (!(zeta0 >= 0.0)) fail("sdot_for_zeta: expected zeta0 >= 0, got " + std::to_string(zeta0));
  const Eigen::VectorXd q0 = reference().position(0.0);
  const double i0 = model().momentum_row(q0).dot(reference().derivative(0.0));
  return std::sqrt(2.0 * zeta0) / i0;
}

double RabbitWalker::zeta(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  check_state(x, "zeta");
  const Eigen::VectorXd q = x.head(5);
  const double sigma = model().momentum_row(q).dot(x.segment(5, 5));
  return 0.5 * sigma * sigma;
}

void RabbitWalker::build_system() {
  const RabbitWalker* self = this;
  hybrid::Mode stance;
  stance.name = kRabbitStanceMode;
  stance.dimension = kTimeScalingStates;
  stance.flow.rhs = [self](double, hybrid::VecRef x, hybrid::VecOut dx) { self->flow(x, dx); };
  stance.flow.jacobian = [self](double, hybrid::VecRef x, hybrid::MatOut jac) {
    self->flow_jacobian(x, jac);
  };

  hybrid::Guard impact;
  impact.name = kRabbitImpactGuard;
  impact.target_mode = kRabbitStanceMode;
  impact.direction = hybrid::Crossing::kFalling;
  impact.function = [self](double, hybrid::VecRef x) { return self->swing_height(x); };
  impact.gradient = [self](double, hybrid::VecRef x, hybrid::VecOut g) {
    g = self->swing_height_gradient(x);
  };
  // No argument checks inside the run: a non-finite x⁻ gives a non-finite x⁺, which the simulator
  // reports as StopReason::kNonFinite instead of an exception.
  impact.reset = [self](double, hybrid::VecRef x) {
    return hybrid::Vector(self->reset_impl<double>(Eigen::VectorXd(x)));
  };
  impact.reset_jacobian = [self](double, hybrid::VecRef x, hybrid::MatOut jac) {
    Eigen::MatrixXd j;
    (void)self->reset(x, &j);
    jac = j;
  };
  stance.guards.push_back(std::move(impact));

  auto failure = [](const char* name, hybrid::Crossing direction) {
    hybrid::Guard g;
    g.name = name;
    g.direction = direction;
    g.terminal = true;
    g.constraint = true;
    return g;
  };
  hybrid::Guard singular = failure(kRabbitSingularGuard, hybrid::Crossing::kFalling);
  singular.function = [self](double, hybrid::VecRef x) {
    return self->controller_.denominator<double>(Eigen::VectorXd(x)) - self->options_.min_inertia;
  };
  stance.guards.push_back(std::move(singular));
  hybrid::Guard reverse = failure(kRabbitReverseGuard, hybrid::Crossing::kFalling);
  reverse.function = [](double, hybrid::VecRef x) { return x[kPhaseRateIndex]; };
  stance.guards.push_back(std::move(reverse));
  hybrid::Guard overshoot = failure(kRabbitOvershootGuard, hybrid::Crossing::kRising);
  overshoot.function = [self](double, hybrid::VecRef x) { return x[kPhaseIndex] - self->options_.max_phase; };
  stance.guards.push_back(std::move(overshoot));

  std::vector<hybrid::Mode> modes;
  modes.push_back(std::move(stance));
  system_ = std::make_shared<hybrid::HybridSystem>(std::move(modes));
}

RabbitStep RabbitWalker::sample_step(const Eigen::VectorXd& x0,
                                     const hybrid::SimulatorOptions& solver) const {
  check_state(x0, "sample_step");
  hybrid::SimulatorOptions so = solver;
  so.record_dense_output = true;
  hybrid::Simulator sim(system_, so);
  hybrid::SimulationObserver stop_at_first_event;
  stop_at_first_event.on_event = [](const hybrid::EventRecord&) { return hybrid::ObserverAction::kStop; };
  const hybrid::SimulationResult res = sim.run(0, 0.0, x0, options_.max_step_time, stop_at_first_event);
  RabbitStep step;
  step.status = res.status;
  if (res.trajectory.segments.empty()) return step;
  const hybrid::Segment& seg = res.trajectory.segments.front();
  const bool impacted =
      !res.trajectory.events.empty() && res.trajectory.events.front().guard_name == kRabbitImpactGuard;
  const double t_end = impacted ? res.trajectory.events.front().time : seg.t_end;
  const int n = options_.samples;
  const RabbitModel& m = model();
  for (int k = 0; k <= n; ++k) {
    const double t = (k == n) ? t_end : t_end * k / n;
    const Eigen::VectorXd x =
        (k == n && impacted) ? res.trajectory.events.front().state_before : seg.sample(t);
    const TimeScalingEvaluation e = controller_.evaluate(x);
    RabbitStepSample p;
    p.t = t;
    p.s = x[kPhaseIndex];
    p.sdot = x[kPhaseRateIndex];
    p.q = x.head(5);
    p.qd = x.segment(5, 5);
    p.torques = e.torques;
    p.reaction = e.reaction;
    p.fri = e.fri;
    p.y = e.y;
    p.ydot = e.ydot;
    const Eigen::VectorXd q = p.q, qd = p.qd;
    p.swing_height = m.swing_ankle(q).y();
    p.power = e.torques.dot(p.qd.head(4));
    p.energy = 0.5 * qd.dot(m.mass_matrix(q) * qd) + m.total_mass() * m.gravity() * m.com(q).y() +
               m.spring_energy(q);
    step.samples.push_back(p);
  }
  // Integrals (trapezoid) and extremes.
  step.min_normal_force = std::numeric_limits<double>::infinity();
  step.fri_min = std::numeric_limits<double>::infinity();
  step.fri_max = -std::numeric_limits<double>::infinity();
  step.min_clearance = std::numeric_limits<double>::infinity();
  double abs_work = 0.0;
  for (std::size_t k = 0; k < step.samples.size(); ++k) {
    const RabbitStepSample& p = step.samples[k];
    if (k > 0) {
      const RabbitStepSample& a = step.samples[k - 1];
      const double dt = p.t - a.t;
      abs_work += 0.5 * dt * (std::abs(a.power) + std::abs(p.power));
      step.actuator_work += 0.5 * dt * (a.power + p.power);
      auto spring_power = [&](const RabbitStepSample& r) {
        const Eigen::VectorXd q = r.q;
        return -m.spring_torque(q) * (r.qd[0] + r.qd[1] + r.qd[4]);
      };
      step.spring_work += 0.5 * dt * (spring_power(a) + spring_power(p));
    }
    const double rz = p.reaction.y(), rx = p.reaction.x();
    step.min_normal_force = std::min(step.min_normal_force, rz);
    step.max_friction_ratio = std::max(step.max_friction_ratio, std::abs(rx / rz));
    if (std::isfinite(p.fri)) {
      step.fri_min = std::min(step.fri_min, p.fri);
      step.fri_max = std::max(step.fri_max, p.fri);
    }
    if (!(rz > 0.0)) record(step.violations, "stance_unilateral", p.t, rz, true);
    if (std::abs(rx) > options_.friction_coefficient * rz)
      record(step.violations, "stance_friction", p.t, std::abs(rx / rz), false);
    if (k > 0 && k + 1 < step.samples.size()) {
      step.min_clearance = std::min(step.min_clearance, p.swing_height);
      if (p.swing_height < -options_.ground_tolerance)
        record(step.violations, "swing_foot_below_ground", p.t, p.swing_height, true);
    }
  }
  if (!impacted) return step;
  step.completed = true;
  step.pre_impact = res.trajectory.events.front().state_before;
  step.post_impact = res.trajectory.events.front().state_after;
  step.impact = impact_check(step.pre_impact, t_end);
  for (const auto& v : step.impact->violations) step.violations.push_back(v);
  step.step_time = t_end;
  step.step_length = m.swing_ankle(Eigen::VectorXd(step.pre_impact.head(5))).x();
  step.speed = step.step_length / step.step_time;
  step.cost_of_walking = abs_work / step.step_length;
  return step;
}

std::optional<double> RabbitWalker::convergence_time(const Eigen::VectorXd& x0, double threshold,
                                                     const hybrid::SimulatorOptions& solver) const {
  check_state(x0, "convergence_time");
  if (!(threshold > 0.0)) fail("convergence_time: expected threshold > 0, got " + std::to_string(threshold));
  hybrid::SimulatorOptions so = solver;
  so.record_dense_output = false;
  hybrid::Simulator sim(system_, so);
  std::optional<double> since;  // start of the current run of steps below the threshold
  auto below = [&](hybrid::VecRef x) {
    const Eigen::VectorXd y = x.head(5) - reference().position(x[kPhaseIndex]);
    return y.cwiseAbs().maxCoeff() < threshold;
  };
  if (below(x0)) since = 0.0;
  bool impacted = false;
  hybrid::SimulationObserver obs;
  obs.on_step = [&](double t, hybrid::VecRef x, int) {
    if (below(x)) {
      if (!since) since = t;
    } else {
      since.reset();
    }
    return hybrid::ObserverAction::kContinue;
  };
  obs.on_event = [&](const hybrid::EventRecord& e) {
    impacted = e.guard_name == kRabbitImpactGuard;
    return hybrid::ObserverAction::kStop;
  };
  (void)sim.run(0, 0.0, x0, options_.max_step_time, obs);
  if (!impacted) return std::nullopt;
  return since;
}

}  // namespace stride::models::rabbit
