#include "stride/models/control/phase_variable.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace stride::models::control {

PhaseVariable::PhaseVariable(Eigen::RowVectorXd c, double theta_plus, double theta_minus)
    : c_(std::move(c)), theta_plus_(theta_plus), theta_minus_(theta_minus) {
  if (c_.size() == 0) throw std::invalid_argument("PhaseVariable: expected a non-empty weight row c");
  if (!c_.allFinite()) throw std::invalid_argument("PhaseVariable: weights c must be finite");
  if (c_.cwiseAbs().maxCoeff() == 0.0)
    throw std::invalid_argument("PhaseVariable: weights c must not all be zero");
  if (!std::isfinite(theta_plus_) || !std::isfinite(theta_minus_)) {
    throw std::invalid_argument("PhaseVariable: theta_plus and theta_minus must be finite");
  }
  if (theta_plus_ == theta_minus_) {
    throw std::invalid_argument("PhaseVariable: theta_plus must differ from theta_minus, both are " +
                                std::to_string(theta_plus_));
  }
}

void PhaseVariable::check_size(Eigen::Index n) const {
  if (n != c_.size()) {
    throw std::invalid_argument("PhaseVariable: expected " + std::to_string(c_.size()) +
                                " coordinates, got " + std::to_string(n));
  }
}

double PhaseVariable::theta(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  check_size(q.size());
  return c_.dot(q);
}

double PhaseVariable::theta_dot(const Eigen::Ref<const Eigen::VectorXd>& qdot) const {
  check_size(qdot.size());
  return c_.dot(qdot);
}

double PhaseVariable::s(const Eigen::Ref<const Eigen::VectorXd>& q) const { return s_of_theta(theta(q)); }

double PhaseVariable::s_dot(const Eigen::Ref<const Eigen::VectorXd>& qdot) const {
  return theta_dot(qdot) * ds_dtheta();
}

}  // namespace stride::models::control
