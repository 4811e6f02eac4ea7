#include "stride/models/slip/slip_params.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace stride::models::slip {

namespace {
void require(bool ok, const std::string& what, double value) {
  if (!ok) throw std::invalid_argument("SlipParams: " + what + ", got " + std::to_string(value));
}
}  // namespace

void SlipParams::validate() const {
  require(std::isfinite(hip_mass) && hip_mass > 0.0, "hip_mass must be positive", hip_mass);
  require(std::isfinite(rest_length) && rest_length > 0.0, "rest_length must be positive", rest_length);
  require(transition_margin > 0.0 && transition_margin < rest_length,
          "transition_margin must lie in (0, rest_length)", transition_margin);
  require(attack_angle > 0.0 && attack_angle < std::numbers::pi / 2, "attack_angle must lie in (0, pi/2)",
          attack_angle);
  require(std::isfinite(stiffness) && stiffness > 0.0, "stiffness must be positive", stiffness);
  require(stiffness_min >= 0.0 && stiffness_min <= stiffness, "stiffness_min must lie in [0, stiffness]",
          stiffness_min);
  require(stiffness_max >= stiffness && std::isfinite(stiffness_max),
          "stiffness_max must be finite and >= stiffness", stiffness_max);
  require(kappa_p > 0.0 && std::isfinite(kappa_p), "kappa_p must be positive", kappa_p);
  require(kappa_d > 0.0 && std::isfinite(kappa_d), "kappa_d must be positive", kappa_d);
  require(kappa_v > 0.0 && std::isfinite(kappa_v), "kappa_v must be positive", kappa_v);
  require(std::isfinite(gravity) && gravity > 0.0, "gravity must be positive", gravity);
}

}  // namespace stride::models::slip
