#include "stride/analysis/poincare.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "differences.hpp"

namespace stride::analysis {

using hybrid::Vector;

std::string_view to_string(ReturnFailure failure) {
  switch (failure) {
    case ReturnFailure::kNone:
      return "none";
    case ReturnFailure::kFell:
      return "fell";
    case ReturnFailure::kNoReturn:
      return "no_return";
    case ReturnFailure::kZeno:
      return "zeno";
    case ReturnFailure::kNonFinite:
      return "non_finite";
    case ReturnFailure::kSolverFailure:
      return "solver_failure";
  }
  return "unknown";
}

void PoincareOptions::validate() const {
  if (crossings < 1) throw std::invalid_argument("PoincareOptions: crossings must be >= 1");
  if (!(max_time > 0.0) || !std::isfinite(max_time)) {
    throw std::invalid_argument("PoincareOptions: max_time must be positive and finite");
  }
  simulator.validate();
}

namespace {
constexpr const char* kSectionGuardName = "poincare_section";
}  // namespace

std::shared_ptr<const hybrid::HybridSystem> make_section_system(
    const hybrid::HybridSystem& system, const Section& section,
    const std::vector<std::string>& failure_guards, int& mode, int& guard) {
  mode = system.mode_index(section.mode);
  std::vector<hybrid::Mode> modes = system.modes();
  hybrid::Mode& m = modes[static_cast<size_t>(mode)];
  if (!section.guard.empty()) {
    guard = system.guard_index(mode, section.guard);
    if (guard < 0) {
      throw std::invalid_argument("Section: mode '" + section.mode + "' has no guard '" + section.guard +
                                  "'");
    }
  } else {
    if (!section.surface) throw std::invalid_argument("Section: give a guard name or a surface function");
    hybrid::Guard g;
    g.name = kSectionGuardName;
    g.function = section.surface;
    g.gradient = section.surface_gradient;
    g.direction = section.direction;
    m.guards.push_back(std::move(g));
    guard = static_cast<int>(m.guards.size()) - 1;
  }
  m.guards[static_cast<size_t>(guard)].terminal = true;
  for (const std::string& name : failure_guards) {
    bool found = false;
    for (hybrid::Mode& mm : modes) {
      for (hybrid::Guard& g : mm.guards) {
        if (g.name == name) {
          g.terminal = true;
          found = true;
        }
      }
    }
    if (!found)
      throw std::invalid_argument("PoincareOptions: no guard called '" + name + "' (failure_guards)");
  }
  return std::make_shared<const hybrid::HybridSystem>(std::move(modes));
}

PoincareMap::PoincareMap(std::shared_ptr<const hybrid::HybridSystem> system, Section section,
                         PoincareOptions options)
    : original_(std::move(system)), section_(std::move(section)), options_(std::move(options)) {
  if (!original_) throw std::invalid_argument("PoincareMap: the system is null");
  options_.validate();
  system_ = make_section_system(*original_, section_, options_.failure_guards, mode_, guard_);
  event_section_ = !section_.guard.empty();
  dimension_ = system_->mode(mode_).dimension;
  if (dimension_ < 2) throw std::invalid_argument("PoincareMap: the section's mode needs dimension >= 2");
  if (section_.chart_drop >= dimension_) {
    throw std::invalid_argument("Section::chart_drop: expected < " + std::to_string(dimension_) + ", got " +
                                std::to_string(section_.chart_drop));
  }
  hybrid::SimulatorOptions sim = options_.simulator;
  sim.record_dense_output = false;
  simulator_ = std::make_unique<hybrid::Simulator>(system_, sim);
}

PoincareReturn PoincareMap::evaluate(const Vector& x, double t0) {
  if (x.size() != dimension_) {
    std::ostringstream msg;
    msg << "PoincareMap::evaluate: expected a state of dimension " << dimension_ << ", got " << x.size();
    throw std::invalid_argument(msg.str());
  }
  if (!x.allFinite()) throw std::invalid_argument("PoincareMap::evaluate: the state is not finite");
  PoincareReturn out;
  double t = t0;
  Vector current = x;
  const hybrid::Guard& section_guard = system_->mode(mode_).guards[static_cast<size_t>(guard_)];
  for (int c = 0; c < options_.crossings; ++c) {
    int m = mode_;
    Vector start = current;
    if (event_section_) {
      if (section_guard.reset) start = section_guard.reset(t, current);
      m = system_->target_of(mode_, guard_);
    }
    const hybrid::SimulationResult r = simulator_->run(m, t, start, t + options_.max_time);
    out.events += static_cast<int>(r.trajectory.events.size());
    const auto fail = [&](ReturnFailure f, const std::string& why) {
      out.failure = f;
      std::ostringstream msg;
      msg << why << " (crossing " << c + 1 << " of " << options_.crossings << ")";
      out.message = msg.str();
      out.return_time = r.status.time - t0;
      out.state = r.final_state;
      out.guard = r.status.guard;
      out.guard_name = r.status.guard_name;
      out.guard_mode = r.status.guard_mode;
    };
    switch (r.status.reason) {
      case hybrid::StopReason::kTerminalEvent: {
        const hybrid::EventRecord& e = r.trajectory.events.back();
        if (e.mode_before == mode_ && e.guard == guard_) {
          current = e.state_before;
          t = e.time;
          continue;
        }
        fail(ReturnFailure::kFell, "guard '" + e.guard_name + "' of mode '" +
                                       system_->mode(e.mode_before).name +
                                       "' fired at t = " + std::to_string(e.time));
        return out;
      }
      case hybrid::StopReason::kEndTime:
        fail(ReturnFailure::kNoReturn,
             "no return to the section within max_time = " + std::to_string(options_.max_time));
        return out;
      case hybrid::StopReason::kEventLimit:
        fail(ReturnFailure::kNoReturn,
             "no return to the section within the event limit: " + r.status.message);
        return out;
      case hybrid::StopReason::kZeno:
        fail(ReturnFailure::kZeno, r.status.message);
        return out;
      case hybrid::StopReason::kNonFinite:
        fail(ReturnFailure::kNonFinite, r.status.message);
        return out;
      case hybrid::StopReason::kSolverFailure:
        fail(ReturnFailure::kSolverFailure, r.status.message);
        return out;
      case hybrid::StopReason::kObserverStop:  // not reached: the map passes no observer
        fail(ReturnFailure::kNoReturn, r.status.message);
        return out;
    }
  }
  out.state = current;
  out.return_time = t - t0;
  return out;
}

double PoincareMap::constraint(const Vector& x) const {
  return system_->mode(mode_).guards[static_cast<size_t>(guard_)].function(0.0, x);
}

Vector PoincareMap::constraint_gradient(const Vector& x) const {
  const hybrid::Guard& g = system_->mode(mode_).guards[static_cast<size_t>(guard_)];
  Vector grad = Vector::Zero(dimension_);
  if (g.gradient) {
    g.gradient(0.0, x, grad);
    return grad;
  }
  return detail::central_gradient([&](const Vector& y) { return g.function(0.0, y); }, x);
}

int PoincareMap::dropped_coordinate(const Vector& x) const {
  if (section_.chart_drop >= 0) return section_.chart_drop;
  const Vector grad = constraint_gradient(x);
  int best = 0;
  grad.cwiseAbs().maxCoeff(&best);
  return best;
}

void PoincareMap::set_reference(const Vector& x, int drop) {
  if (x.size() != dimension_) {
    throw std::invalid_argument("PoincareMap::set_reference: expected dimension " +
                                std::to_string(dimension_) + ", got " + std::to_string(x.size()));
  }
  if (drop >= dimension_) {
    throw std::invalid_argument("PoincareMap::set_reference: drop must be < " + std::to_string(dimension_));
  }
  reference_ = x;
  drop_ = drop >= 0 ? drop : dropped_coordinate(x);
}

Vector PoincareMap::to_chart(const Vector& x) const {
  if (reference_.size() == 0) throw std::invalid_argument("PoincareMap::to_chart: call set_reference first");
  Vector z(dimension_ - 1);
  for (int i = 0, j = 0; i < dimension_; ++i) {
    if (i != drop_) z[j++] = x[i];
  }
  return z;
}

Vector PoincareMap::from_chart(const Vector& z) const {
  if (reference_.size() == 0)
    throw std::invalid_argument("PoincareMap::from_chart: call set_reference first");
  if (z.size() != dimension_ - 1) {
    throw std::invalid_argument("PoincareMap::from_chart: expected " + std::to_string(dimension_ - 1) +
                                " section coordinates, got " + std::to_string(z.size()));
  }
  Vector x(dimension_);
  for (int i = 0, j = 0; i < dimension_; ++i) x[i] = i == drop_ ? reference_[i] : z[j++];
  for (int iter = 0; iter < 50; ++iter) {
    const double r = constraint(x);
    if (std::abs(r) <= 1e-14 * std::max(1.0, x.lpNorm<Eigen::Infinity>())) return x;
    const double d = constraint_gradient(x)[drop_];
    if (d == 0.0 || !std::isfinite(d)) break;
    x[drop_] -= r / d;
  }
  if (std::abs(constraint(x)) <= 1e-10 * std::max(1.0, x.lpNorm<Eigen::Infinity>())) return x;
  throw std::runtime_error("PoincareMap::from_chart: could not solve the section constraint for coordinate " +
                           std::to_string(drop_));
}

}  // namespace stride::analysis
