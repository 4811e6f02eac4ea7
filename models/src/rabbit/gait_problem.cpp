#include "stride/models/rabbit/gait_problem.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace stride::models::rabbit {

using hybrid::value_of;
using std::numbers::pi;

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("FarrellGaitOptions: " + what);
}

template <class S>
S walking_cost(const GaitProfile<S>& g, WalkingCost c) {
  switch (c) {
    case WalkingCost::kJointPowers:
      return g.cost_joint_powers;
    case WalkingCost::kTorqueSquared:
      return g.cost_torque_squared;
    case WalkingCost::kTotalPower:
      break;
  }
  return g.cost_of_walking;
}

}  // namespace

Eigen::VectorXd FarrellGaitOptions::default_lower() {
  Eigen::VectorXd v(kMaxGaitParameters);
  v << pi - 1.2, 0.0, pi - 1.2, 0.0, -0.5,  // q_int
      0.1, -0.2, 0.6, 0.0,                  // step, x_hf, z_hf, q_5f (Sec. V-B)
      -8, -8, -8, -8, -8,                   // dq_f/ds
      0.3,                                  // α
      0.0, 3.0;                             // K, q0 (Sec. VI-C)
  return v;
}

Eigen::VectorXd FarrellGaitOptions::default_upper() {
  Eigen::VectorXd v(kMaxGaitParameters);
  v << pi + 1.2, 2.0, pi + 1.2, 2.0, 0.5,  // q_int
      0.8, 0.8, 0.78, 15.0 * pi / 180.0,   // step, x_hf, z_hf, q_5f (Sec. V-B)
      8, 8, 8, 8, 8,                       // dq_f/ds
      3.0,                                 // α
      100.0, 5.0;                          // K, q0 (Sec. VI-C)
  return v;
}

void FarrellGaitOptions::validate() const {
  require(std::isfinite(target_speed) && target_speed > 0.0,
          "target_speed: expected > 0 m/s, got " + std::to_string(target_speed));
  require(n_samples >= 5, "n_samples: expected >= 5, got " + std::to_string(n_samples));
  require(std::isfinite(foot_size) && foot_size >= 0.0,
          "foot_size: expected >= 0 m, got " + std::to_string(foot_size));
  const double margins[] = {min_normal_force, max_friction,       min_inertia,      potential_margin,
                            min_zeta,         min_potential_drop, stability_margin, clearance,
                            reach_margin,     objective_scale};
  for (double m : margins)
    require(std::isfinite(m) && m >= 0.0, "margins: expected finite values >= 0, got " + std::to_string(m));
  require(min_inertia > 0.0 && objective_scale > 0.0, "min_inertia and objective_scale: expected > 0");
  require(std::isfinite(knee_min), "knee_min: expected a finite angle");
  require(lower.size() == kMaxGaitParameters && upper.size() == kMaxGaitParameters,
          "bounds: expected 17 entries each, got " + std::to_string(lower.size()) + " and " +
              std::to_string(upper.size()));
  require((lower.array() <= upper.array()).all(), "bounds: expected lower <= upper");
}

std::string FarrellConstraintLayout::name(int row) const {
  if (row < 0) return "speed";
  const struct {
    int first, count;
    const char* label;
  } blocks[] = {{normal, n, "normal"},
                {friction, 2 * n, "friction"},
                {inertia, n, "inertia"},
                {zeta, n, "zeta"},
                {potential, 1, "potential"},
                {stability, 1, "stability"},
                {clearance, n - 2, "clearance"},
                {knees, 2 * n, "knees"},
                {reach, 2, "reach"},
                {fri, num_inequality - fri, "fri"}};
  for (const auto& b : blocks)
    if (row >= b.first && row < b.first + b.count)
      return b.count == 1 ? std::string(b.label)
                          : std::string(b.label) + "[" + std::to_string(row - b.first) + "]";
  return "unknown[" + std::to_string(row) + "]";
}

FarrellGaitProblem::FarrellGaitProblem(RabbitModel model, FarrellGaitOptions options)
    : model_(std::move(model)), options_(std::move(options)) {
  options_.validate();
  const int n = options_.n_samples;
  FarrellConstraintLayout& l = layout_;
  l.n = n;
  int row = 0;
  l.normal = row, row += n;
  l.friction = row, row += 2 * n;
  l.inertia = row, row += n;
  l.zeta = row, row += n;
  l.potential = row, row += 1;
  l.stability = row, row += 1;
  l.clearance = row, row += n - 2;
  l.knees = row, row += 2 * n;
  l.reach = row, row += 2;
  l.fri = row;
  if (options_.foot_size > 0.0) row += 2 * n;
  l.num_inequality = row;
}

template <class S>
void FarrellGaitProblem::constraints(const VectorS<S>& p, const GaitProfile<S>& g, std::vector<S>& c,
                                     std::vector<S>& e) const {
  const FarrellGaitOptions& o = options_;
  const int n = o.n_samples;
  const double mg = model_.total_mass() * model_.gravity();
  c.assign(layout_.num_inequality, p[0] * 0.0);
  for (int i = 0; i < n; ++i) {
    const S rx = g.reaction(0, i), rz = g.reaction(1, i);
    c[layout_.normal + i] = (o.min_normal_force - rz) / mg;
    c[layout_.friction + 2 * i] = (rx - rz * o.max_friction) / mg;
    c[layout_.friction + 2 * i + 1] = (-rx - rz * o.max_friction) / mg;
    c[layout_.inertia + i] = (o.min_inertia - g.inertia[i]) / o.min_inertia;
    c[layout_.zeta + i] = (g.potential[i] * (1.0 + o.potential_margin) + o.min_zeta - g.zeta_star) / 100.0;
    c[layout_.knees + 2 * i] = o.knee_min - g.q(1, i);
    c[layout_.knees + 2 * i + 1] = o.knee_min - g.q(3, i);
    if (i > 0 && i < n - 1)
      c[layout_.clearance + i - 1] = (o.clearance * std::sin(pi * g.s[i]) - g.swing_height[i]) / 0.01;
    if (o.foot_size > 0.0) {
      const S tau = g.fri[i] * rz;  // K (q_a − q0), eq. (6)
      c[layout_.fri + 2 * i] = (tau - rz * o.foot_size) / (0.1 * mg);
      c[layout_.fri + 2 * i + 1] = (-tau - rz * o.foot_size) / (0.1 * mg);
    }
  }
  c[layout_.potential] = (g.potential_end + o.min_potential_drop) / 100.0;
  c[layout_.stability] = g.delta * g.delta - (1.0 - o.stability_margin);
  using namespace gait_index;
  const double reach = model_.thigh_length() + model_.shank_length() - o.reach_margin;
  const S xh = p[kHipX], zh = p[kHipZ], back = p[kStepLength] - p[kHipX];
  c[layout_.reach] = xh * xh + zh * zh - reach * reach;
  c[layout_.reach + 1] = back * back + zh * zh - reach * reach;
  e.assign(1, g.speed - o.target_speed);
}

Eigen::VectorXd FarrellGaitProblem::extend(const Eigen::VectorXd& p) const {
  if (p.size() == num_parameters()) return p;
  if (p.size() != kNumGaitParameters)
    throw std::invalid_argument("FarrellGaitProblem: expected " + std::to_string(num_parameters()) +
                                " (or 15) parameters, got " + std::to_string(p.size()));
  Eigen::VectorXd x(kMaxGaitParameters);
  x.head(kNumGaitParameters) = p;
  x[gait_index::kStiffness] = std::clamp(model_.params().stiffness, options_.lower[gait_index::kStiffness],
                                         options_.upper[gait_index::kStiffness]);
  x[gait_index::kOffset] = std::clamp(model_.params().offset, options_.lower[gait_index::kOffset],
                                      options_.upper[gait_index::kOffset]);
  return x;
}

void FarrellGaitProblem::evaluate(const Eigen::VectorXd& p, bool derivatives,
                                  FarrellGaitEvaluation& out) const {
  const int np = num_parameters();
  if (p.size() != np || !p.allFinite())
    throw std::invalid_argument("FarrellGaitProblem::evaluate: expected " + std::to_string(np) +
                                " finite parameters, got " + std::to_string(p.size()));
  GaitOptions go;
  go.n_samples = options_.n_samples;
  go.standing = false;
  if (!derivatives) {
    const GaitProfile<double> g = evaluate_parameters<double>(model_, p, go, true);
    std::vector<double> c, e;
    constraints<double>(p, g, c, e);
    out.objective = walking_cost(g, options_.cost) * options_.objective_scale;
    out.inequality = Eigen::Map<const Eigen::VectorXd>(c.data(), c.size());
    out.equality = Eigen::Map<const Eigen::VectorXd>(e.data(), e.size());
    return;
  }
  VectorS<GaitAutoDiff> pa(np);
  for (int i = 0; i < np; ++i) pa[i] = GaitAutoDiff(p[i], kMaxGaitParameters, i);
  const GaitProfile<GaitAutoDiff> g = evaluate_parameters<GaitAutoDiff>(model_, pa, go, true);
  std::vector<GaitAutoDiff> c, e;
  constraints<GaitAutoDiff>(pa, g, c, e);
  const GaitAutoDiff f = walking_cost(g, options_.cost) * options_.objective_scale;
  out.objective = f.value();
  out.gradient = f.derivatives().head(np);
  out.inequality.resize(c.size());
  out.inequality_jacobian.resize(c.size(), np);
  for (std::size_t r = 0; r < c.size(); ++r) {
    out.inequality[r] = c[r].value();
    out.inequality_jacobian.row(r) = c[r].derivatives().head(np).transpose();
  }
  out.equality.resize(e.size());
  out.equality_jacobian.resize(e.size(), np);
  for (std::size_t r = 0; r < e.size(); ++r) {
    out.equality[r] = e[r].value();
    out.equality_jacobian.row(r) = e[r].derivatives().head(np).transpose();
  }
}

FarrellGaitValues FarrellGaitProblem::values(const Eigen::VectorXd& p_in) const {
  const Eigen::VectorXd p = extend(p_in);
  GaitOptions go;
  go.n_samples = options_.n_samples;
  FarrellGaitValues v;
  v.profile = evaluate_parameters<double>(model_, p, go, true);
  std::vector<double> c, e;
  constraints<double>(p, v.profile, c, e);
  v.cost = walking_cost(v.profile, options_.cost);
  v.inequality = Eigen::Map<const Eigen::VectorXd>(c.data(), c.size());
  v.equality = Eigen::Map<const Eigen::VectorXd>(e.data(), e.size());
  v.max_violation = std::abs(v.equality[0]);
  for (int r = 0; r < v.inequality.size(); ++r)
    if (v.inequality[r] > v.max_violation) {
      v.max_violation = v.inequality[r];
      v.worst_row = r;
    }
  return v;
}

}  // namespace stride::models::rabbit
