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

void GaitSeedSpec::validate() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument("GaitSeedSpec: " + what); };
  if (!(std::isfinite(step) && step > 0.0)) fail("step: expected > 0 m, got " + std::to_string(step));
  if (!(std::isfinite(hip_height) && hip_height > 0.0 && std::isfinite(mid_rise) && mid_rise >= 0.0 &&
        hip_height + mid_rise < 0.8))
    fail("hip_height + mid_rise: expected in (0, 0.8) m, got " + std::to_string(hip_height + mid_rise));
  if (std::hypot(0.5 * step, hip_height) > 0.8)
    fail("step/2, hip_height: expected a hip-ankle distance <= 0.8 m, got " +
         std::to_string(std::hypot(0.5 * step, hip_height)));
  if (!(std::isfinite(mid_clearance) && mid_clearance > 0.0))
    fail("mid_clearance: expected > 0 m, got " + std::to_string(mid_clearance));
  if (!std::isfinite(torso)) fail("torso: expected a finite angle");
}

Eigen::VectorXd seed_parameters(const RabbitModel& model, const GaitSeedSpec& spec) {
  spec.validate();
  using namespace gait_index;
  const double x_hf = 0.5 * spec.step;
  const Vec5 qf = final_configuration<double>(model, spec.step, x_hf, spec.hip_height, spec.torso);
  const Vec5 qi = RabbitModel::swap_matrix() * qf;
  const Vec5 qint = configuration_from_points(model, 0.0, spec.hip_height + spec.mid_rise, 0.0,
                                              spec.mid_clearance, spec.torso);
  const Vec5 vf = qi - 4.0 * qint + 3.0 * qf;
  const Vec5 vi_quadratic = -3.0 * qi + 4.0 * qint - qf;
  const Vec5 vi_unit = model.impact_velocity_map<double>(qf) * vf;
  const double alpha = std::clamp(vi_unit.dot(vi_quadratic) / vi_unit.squaredNorm(), 0.5, 2.0);
  Eigen::VectorXd p(kNumGaitParameters);
  p.segment(kIntermediate, 5) = qint;
  p[kStepLength] = spec.step;
  p[kHipX] = x_hf;
  p[kHipZ] = spec.hip_height;
  p[kTorso] = spec.torso;
  p.segment(kFinalVelocity, 5) = vf;
  p[kAlpha] = alpha;
  return p;
}

Eigen::VectorXd seed_parameters(const RabbitModel& model, double speed) {
  if (!std::isfinite(speed) || speed <= 0.0)
    throw std::invalid_argument("seed_parameters: expected a speed > 0 m/s, got " + std::to_string(speed));
  // End of the step (impact): hip midway between the ankles, 0.72 m high (legs 0.8 m long, so
  // both knees are flexed: the hip-ankle distance is sqrt(0.25² + 0.72²) ≈ 0.76 m at 1.25 m/s),
  // torso leaning forward by 0.1 rad. Mid-step: hip over the stance ankle 0.76 m high, the swing
  // ankle passing under it 6 cm above the ground (q_int = (2.72, 0.64, 2.54, 1.01, 0.1):
  // stance knee 0.64 rad, swing knee 1.01 rad).
  GaitSeedSpec spec;
  spec.step = std::clamp(0.3 + 0.16 * speed, 0.25, 0.6);
  return seed_parameters(model, spec);
}

std::vector<Eigen::VectorXd> seed_family(const RabbitModel& model) {
  std::vector<Eigen::VectorXd> seeds;
  for (double step : {0.4, 0.5, 0.6})
    for (double z : {0.65, 0.72})
      for (double lean : {0.05, 0.2}) {
        GaitSeedSpec spec;
        spec.step = step;
        spec.hip_height = z;
        spec.torso = lean;
        seeds.push_back(seed_parameters(model, spec));
      }
  return seeds;
}

}  // namespace stride::models::rabbit
