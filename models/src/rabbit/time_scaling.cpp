// Farrell's time-scaling control law (see time_scaling.hpp).
#include "stride/models/rabbit/time_scaling.hpp"

#include <cmath>
#include <limits>
#include <sstream>

namespace stride::models::rabbit {

void TimeScalingOptions::validate() const {
  if (!(singular_tolerance >= 0.0 && singular_tolerance < 1.0))
    throw std::invalid_argument("TimeScalingOptions: singular_tolerance: expected 0 <= tol < 1, got " +
                                std::to_string(singular_tolerance));
}

std::shared_ptr<const control::FeedbackLaw> default_time_scaling_law() {
  return std::make_shared<const control::FiniteTimeLaw>(5, 0.015, 0.9);
}

TimeScalingController::TimeScalingController(std::shared_ptr<const RabbitModel> model,
                                             ReferenceMotion reference,
                                             std::shared_ptr<const control::FeedbackLaw> law,
                                             TimeScalingOptions options)
    : model_(std::move(model)), reference_(reference), law_(std::move(law)), options_(options) {
  if (!model_) throw std::invalid_argument("TimeScalingController: model: expected a model, got null");
  if (!law_) throw std::invalid_argument("TimeScalingController: law: expected a feedback law, got null");
  if (law_->dimension() != 5)
    throw std::invalid_argument("TimeScalingController: law dimension: expected 5, got " +
                                std::to_string(law_->dimension()));
  if (!reference_.a.allFinite())
    throw std::invalid_argument(
        "TimeScalingController: reference: expected finite coefficients, got a non-finite one");
  options_.validate();
}

TimeScalingEvaluation TimeScalingController::evaluate(const Eigen::VectorXd& x) const {
  check_state(x.size());
  TimeScalingEvaluation e;
  Eigen::VectorXd xdot;
  e.status = accelerations<double>(x, xdot);
  const Eigen::VectorXd q = x.head(5), qd = x.segment(5, 5);
  const double s = x[kPhaseIndex], sd = x[kPhaseRateIndex];
  const Eigen::VectorXd dqds = reference_.derivative(s);
  e.y = q - reference_.position(s);
  e.ydot = qd - dqds * sd;
  e.denominator = model_->momentum_row(q).dot(dqds);
  if (!e.ok()) {
    std::ostringstream os;
    os << "time scaling singular at s = " << s << ": d5(q) dq^d/ds = " << e.denominator
       << " (eq. (16) needs it nonzero)";
    e.message = os.str();
    const double nan = std::numeric_limits<double>::quiet_NaN();
    e.qdd.setConstant(nan);
    e.sdd = nan;
    e.torques.setConstant(nan);
    e.v.setConstant(nan);
    e.reaction.setConstant(nan);
    e.fri = nan;
    e.unactuated_residual = nan;
    return e;
  }
  e.qdd = xdot.segment(5, 5);
  e.sdd = xdot[kPhaseRateIndex];
  e.v = e.qdd - dqds * e.sdd;
  const Eigen::VectorXd qdd = e.qdd;
  const Eigen::VectorXd lhs = model_->mass_matrix(q) * qdd + model_->bias(q, qd) + model_->spring_force(q);
  e.torques = lhs.head(4);  // eq. (17)
  e.unactuated_residual = lhs[4];
  e.reaction = model_->ground_reaction(q, qd, qdd);
  e.fri = e.reaction.y() != 0.0 ? model_->foot_rotation_indicator(q, e.reaction.y())
                                : std::numeric_limits<double>::quiet_NaN();
  return e;
}

}  // namespace stride::models::rabbit
