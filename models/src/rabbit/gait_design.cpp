#include "stride/models/rabbit/gait_design.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace stride::models::rabbit {

Eigen::Matrix<double, 5, 5> interpolation_matrix() {
  Eigen::Matrix<double, 5, 5> m;
  m << 1, 0, 0, 0, 0,               // q(0)
      1, 0.5, 0.25, 0.125, 0.0625,  // q(0.5)
      1, 1, 1, 1, 1,                // q(1)
      0, 1, 0, 0, 0,                // q'(0)
      0, 1, 2, 3, 4;                // q'(1)
  return m;
}

const Eigen::Matrix<double, 5, 5>& interpolation_inverse() {
  static const Eigen::Matrix<double, 5, 5> inv = interpolation_matrix().fullPivLu().inverse();
  return inv;
}

Vec5 configuration_from_points(const RabbitModel& model, double x_h, double z_h, double x_s, double z_s,
                               double q5) {
  const double lf = model.thigh_length(), lt = model.shank_length();
  const auto [fs, ts] = detail::leg_angles<double>(-x_h, -z_h, lf, lt, false);
  const auto [fw, tw] = detail::leg_angles<double>(x_s - x_h, z_s - z_h, lf, lt, false);
  return (Vec5() << fs - q5, ts - fs, fw - q5, tw - fw, q5).finished();
}

Eigen::VectorXd seed_parameters(const RabbitModel& model, double speed) {
  if (!std::isfinite(speed) || speed <= 0.0)
    throw std::invalid_argument("seed_parameters: expected a speed > 0 m/s, got " + std::to_string(speed));
  using namespace gait_index;
  // Step length grows with speed like a human's (≈ 0.4 m at 1 m/s for a 0.8 m leg), kept inside
  // the paper's 0.1-0.8 m bounds (Sec. V-B).
  const double step = std::clamp(0.3 + 0.16 * speed, 0.25, 0.6);
  // End of the step (impact): hip midway between the ankles, 0.72 m high (legs 0.8 m long, so
  // both knees flexed: the hip-ankle distance is sqrt(0.25² + 0.72²) ≈ 0.76 m at 1.25 m/s),
  // torso leaning forward by 0.1 rad (inside 0-15°, Sec. V-B).
  const double x_hf = 0.5 * step, z_hf = 0.72, q5f = 0.1;
  const Vec5 qf = final_configuration<double>(model, step, x_hf, z_hf, q5f);
  const Vec5 qi = RabbitModel::swap_matrix() * qf;
  // Mid-step (s = 0.5): hip over the stance ankle and 0.76 m high, the swing ankle passing under
  // it 6 cm above the ground (which flexes the swing knee by ≈ 0.6 rad), the same torso lean.
  const Vec5 qint = configuration_from_points(model, 0.0, 0.76, 0.0, 0.06, q5f);
  // End slopes: those of the quadratic through q_i, q_int, q_f (q'(1) = q_i − 4 q_int + 3 q_f),
  // and α as the least-squares fit of α E Δ(q_f) q'(1) to the quadratic's slope at 0
  // (−3 q_i + 4 q_int − q_f), so that eq. (12) bends the start of the step as little as possible.
  const Vec5 vf = qi - 4.0 * qint + 3.0 * qf;
  const Vec5 vi_quadratic = -3.0 * qi + 4.0 * qint - qf;
  const Vec5 vi_unit = model.impact_velocity_map<double>(qf) * vf;
  const double alpha = std::clamp(vi_unit.dot(vi_quadratic) / vi_unit.squaredNorm(), 0.5, 2.0);
  Eigen::VectorXd p(kNumGaitParameters);
  p.segment(kIntermediate, 5) = qint;
  p[kStepLength] = step;
  p[kHipX] = x_hf;
  p[kHipZ] = z_hf;
  p[kTorso] = q5f;
  p.segment(kFinalVelocity, 5) = vf;
  p[kAlpha] = alpha;
  return p;
}

}  // namespace stride::models::rabbit
