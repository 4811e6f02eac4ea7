#include "stride/models/bauer/gait_problem.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "gait_sample.hpp"
#include "gait_step.hpp"
#include "stride/hybrid/dual.hpp"

namespace stride::models::bauer {

using hybrid::Dual;
using multibody::FiveLinkBiped;

void GaitProblemSpec::validate() const {
  if (degree < 3)
    throw std::invalid_argument("gait problem: expected degree >= 3, got " + std::to_string(degree));
  if (degree > 32)
    throw std::invalid_argument("gait problem: expected degree <= 32, got " + std::to_string(degree));
  if (n_theta < 3)
    throw std::invalid_argument("gait problem: expected n_theta >= 3, got " + std::to_string(n_theta));
  if (!(target_speed > 0) || !std::isfinite(target_speed))
    throw std::invalid_argument("gait problem: expected a positive target_speed, got " +
                                std::to_string(target_speed));
  if (!(friction >= 0) || !std::isfinite(friction))
    throw std::invalid_argument("gait problem: expected friction >= 0, got " + std::to_string(friction));
  if (!(momentum_margin > 0 && momentum_margin < 1))
    throw std::invalid_argument("gait problem: expected momentum_margin in (0, 1), got " +
                                std::to_string(momentum_margin));
  if (!(min_phase_span > 0)) throw std::invalid_argument("gait problem: expected min_phase_span > 0");
  if (!(max_impact_factor > 0 && max_impact_factor < 1))
    throw std::invalid_argument("gait problem: expected max_impact_factor in (0, 1), got " +
                                std::to_string(max_impact_factor));
  if (!(normal_force_margin >= 0 && normal_force_margin < 1) ||
      !(friction_margin >= 0 && friction_margin < friction + 1e-300) ||
      !(liftoff_margin >= 0 && std::isfinite(liftoff_margin)) ||
      !(clearance_margin >= 0 && clearance_margin < 1))
    throw std::invalid_argument(
        "gait problem: expected margins normal_force in [0, 1), friction in [0, mu), liftoff >= 0, clearance "
        "in [0, 1) m");
  couplings.validate();
  actuator.validate();
}

std::string GaitConstraintLayout::name(int row) const {
  struct Block {
    const char* name;
    int first;
  };
  const Block blocks[] = {{"unilateral", unilateral},
                          {"friction", friction},
                          {"clearance", clearance},
                          {"knees", knees},
                          {"impulse", impulse},
                          {"liftoff", liftoff},
                          {"impact_factor", impact_factor},
                          {"potential", potential},
                          {"momentum", momentum},
                          {"phase_rate", phase_rate},
                          {"phase_span", phase_span}};
  if (row < 0 || row >= num_inequality) return "row " + std::to_string(row) + " (out of range)";
  const Block* hit = &blocks[0];
  for (const Block& b : blocks)
    if (b.first <= row) hit = &b;
  return std::string(hit->name) + "[" + std::to_string(row - hit->first) + "]";
}

double GaitValues::max_violation() const {
  double v = 0.0;
  if (inequality.size() > 0) v = std::max(v, inequality.maxCoeff());
  if (equality.size() > 0) v = std::max(v, equality.cwiseAbs().maxCoeff());
  return v;
}

Eigen::MatrixXd elevate_bezier(const Eigen::MatrixXd& alpha, int degree) {
  const int m = static_cast<int>(alpha.cols()) - 1;
  if (m < 1) throw std::invalid_argument("elevate_bezier: expected at least 2 coefficients");
  if (degree < m)
    throw std::invalid_argument("elevate_bezier: cannot lower the degree from " + std::to_string(m) + " to " +
                                std::to_string(degree));
  Eigen::MatrixXd a = alpha;
  for (int d = m; d < degree; ++d) {
    // Degree d → d + 1: b_j = (j/(d+1)) a_{j−1} + (1 − j/(d+1)) a_j.
    Eigen::MatrixXd b(a.rows(), d + 2);
    b.col(0) = a.col(0);
    b.col(d + 1) = a.col(d);
    for (int j = 1; j <= d; ++j) {
      const double w = static_cast<double>(j) / (d + 1);
      b.col(j) = w * a.col(j - 1) + (1.0 - w) * a.col(j);
    }
    a = b;
  }
  return a;
}

GaitProblem::GaitProblem(GaitProblemSpec spec) : spec_(std::move(spec)) {
  if (!spec_.biped) spec_.biped = std::make_shared<const FiveLinkBiped>();
  spec_.validate();
  const int n = spec_.n_theta;
  GaitConstraintLayout& l = layout_;
  int row = 0;
  auto block = [&row](int& first, int size) {
    first = row;
    row += size;
  };
  block(l.unilateral, n);
  block(l.friction, 2 * n);
  block(l.clearance, n - 2);
  block(l.knees, 2 * n);
  block(l.impulse, 3);
  block(l.liftoff, 1);
  block(l.impact_factor, 2);
  block(l.potential, 1);
  block(l.momentum, n);
  block(l.phase_rate, n);
  block(l.phase_span, 1);
  l.num_inequality = row;
  l.num_equality = 2;
  step_ = std::make_shared<const detail::StepEvaluator>(spec_, layout_);
}

Eigen::VectorXd GaitProblem::parameters(const hzd::HzdGait& gait) const {
  if (gait.alpha.rows() != 4 || gait.alpha.cols() < 4)
    throw std::invalid_argument("GaitProblem::parameters: expected 4 x (M+1) coefficients with M >= 3");
  const Eigen::MatrixXd a = elevate_bezier(gait.alpha, spec_.degree);
  Eigen::VectorXd p(num_parameters());
  for (int j = 2; j <= spec_.degree; ++j) p.segment(4 * (j - 2), 4) = a.col(j);
  p(p.size() - 1) = gait.theta_minus;
  return p;
}

hzd::HzdGait GaitProblem::gait(const Eigen::VectorXd& p) const {
  if (p.size() != num_parameters())
    throw std::invalid_argument("GaitProblem::gait: expected " + std::to_string(num_parameters()) +
                                " parameters, got " + std::to_string(p.size()));
  const int m = spec_.degree;
  Eigen::MatrixXd free(4, m - 1);
  for (int j = 2; j <= m; ++j) free.col(j - 2) = p.segment(4 * (j - 2), 4);
  return hzd::make_impact_invariant_gait(*spec_.biped, free, p(p.size() - 1));
}

GaitValues GaitProblem::evaluate(const Eigen::VectorXd& p) const {
  GaitValues v;
  step_->values(p, v);
  return v;
}

void GaitProblem::evaluate(const Eigen::VectorXd& p, bool derivatives, GaitProblemOutput& out) const {
  if (derivatives)
    step_->with_derivatives(p, out);
  else
    step_->objective_and_constraints(p, out);
}

}  // namespace stride::models::bauer
