#include "stride/models/bauer/swing_leg.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace stride::models::bauer {

SwingLegPendulum swing_leg_pendulum(const multibody::FiveLinkBipedParams& params, double knee_angle) {
  params.validate();
  if (!std::isfinite(knee_angle))
    throw std::invalid_argument("swing_leg_pendulum: expected a finite knee angle, got " +
                                std::to_string(knee_angle));
  // Thigh axis along +x of the leg frame (the pendulum's parameters do not depend on its pose).
  const Eigen::Vector2d e_thigh(1.0, 0.0);
  const Eigen::Vector2d e_shank(std::cos(knee_angle), std::sin(knee_angle));
  const Eigen::Vector2d c_thigh = params.thigh_com * e_thigh;
  const Eigen::Vector2d c_shank = params.thigh_length * e_thigh + params.shank_com * e_shank;
  SwingLegPendulum leg;
  leg.mass = params.thigh_mass + params.shank_mass;
  const Eigen::Vector2d c = (params.thigh_mass * c_thigh + params.shank_mass * c_shank) / leg.mass;
  leg.com_distance = c.norm();
  leg.inertia = params.thigh_inertia + params.thigh_mass * (c_thigh - c).squaredNorm() +
                params.shank_inertia + params.shank_mass * (c_shank - c).squaredNorm();
  return leg;
}

SwingLegPendulum average_swing_leg(const multibody::FiveLinkBipedParams& params,
                                   const Eigen::VectorXd& knee_angles, const Eigen::VectorXd& weights) {
  if (knee_angles.size() == 0 || knee_angles.size() != weights.size())
    throw std::invalid_argument(
        "average_swing_leg: expected equally many (>= 1) knee angles and weights, got " +
        std::to_string(knee_angles.size()) + " and " + std::to_string(weights.size()));
  double total = 0.0;
  for (Eigen::Index j = 0; j < weights.size(); ++j) {
    if (!std::isfinite(weights[j]) || weights[j] < 0.0)
      throw std::invalid_argument("average_swing_leg: expected finite weights >= 0, got weights[" +
                                  std::to_string(j) + "] = " + std::to_string(weights[j]));
    total += weights[j];
  }
  if (!(total > 0.0) || !std::isfinite(total))
    throw std::invalid_argument("average_swing_leg: expected weights with a positive finite sum, got " +
                                std::to_string(total));
  SwingLegPendulum mean;
  for (Eigen::Index j = 0; j < weights.size(); ++j) {
    const SwingLegPendulum leg = swing_leg_pendulum(params, knee_angles[j]);
    const double w = weights[j] / total;
    mean.mass += w * leg.mass;
    mean.com_distance += w * leg.com_distance;
    mean.inertia += w * leg.inertia;
  }
  return mean;
}

double swing_leg_eigenfrequency(const SwingLegPendulum& leg, double gravity, double hip_stiffness) {
  auto check = [](double v, const char* what) {
    if (!std::isfinite(v) || v < 0.0)
      throw std::invalid_argument(std::string("swing_leg_eigenfrequency: ") + what +
                                  ": expected a finite value >= 0, got " + std::to_string(v));
  };
  check(leg.mass, "mass");
  check(leg.com_distance, "com_distance");
  check(leg.inertia, "inertia");
  check(gravity, "gravity");
  check(hip_stiffness, "hip_stiffness");
  const double hip_inertia = leg.inertia + leg.mass * leg.com_distance * leg.com_distance;
  const double restoring = leg.mass * gravity * leg.com_distance + hip_stiffness;
  if (!(hip_inertia > 0.0))
    throw std::invalid_argument("swing_leg_eigenfrequency: expected J_l + m_l r_l^2 > 0, got " +
                                std::to_string(hip_inertia));
  if (!(restoring > 0.0))
    throw std::invalid_argument("swing_leg_eigenfrequency: expected m_l g r_l + k_l,l > 0, got " +
                                std::to_string(restoring));
  return std::sqrt(restoring / hip_inertia) / (2.0 * std::numbers::pi);
}

}  // namespace stride::models::bauer
