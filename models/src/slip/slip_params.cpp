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

const ParameterSchema<SlipParams>& slip_mechanics_schema() {
  using P = SlipParams;
  static const ParameterSchema<P> schema =
      ParameterSchema<P>("SlipParams")
          .real("hip_mass", &P::hip_mass, "kg", "m_h, hip point mass (Table I)", kPositive, kInfinity)
          .real("rest_length", &P::rest_length, "m", "L0, leg rest length", kPositive, kInfinity)
          .real("attack_angle", &P::attack_angle, "rad", "alpha0, touchdown angle, eq. (1); < pi/2",
                kPositive, std::numbers::pi / 2)
          .real("stiffness", &P::stiffness, "N/m", "k0, nominal leg stiffness", kPositive, kInfinity)
          .real("gravity", &P::gravity, "m/s^2", "g0", kPositive, kInfinity);
  return schema;
}

const ParameterSchema<SlipParams>& slip_control_schema() {
  using P = SlipParams;
  static const ParameterSchema<P> schema =
      ParameterSchema<P>("SlipParams")
          .real("transition_margin", &P::transition_margin, "m", "L_e, band of eq. (9); < rest_length",
                kPositive, kInfinity)
          .real("stiffness_min", &P::stiffness_min, "N/m", "lower bound on k0 + u_i (eq. (6)); <= stiffness",
                0.0, kInfinity)
          .real("stiffness_max", &P::stiffness_max, "N/m", "upper bound on k0 + u_i; >= stiffness", kPositive,
                kInfinity)
          .real("kappa_p", &P::kappa_p, "1/s^2", "kappa_p, eqs. (8)-(10)", kPositive, kInfinity)
          .real("kappa_d", &P::kappa_d, "1/s", "kappa_d, eqs. (8)-(10)", kPositive, kInfinity)
          .real("kappa_v", &P::kappa_v, "1/s", "kappa_v, eq. (10)", kPositive, kInfinity);
  return schema;
}

const ParameterSchema<SlipParams>& slip_params_schema() {
  static const ParameterSchema<SlipParams> schema = ParameterSchema<SlipParams>("SlipParams")
                                                        .include(slip_mechanics_schema())
                                                        .include(slip_control_schema());
  return schema;
}

void SlipParams::validate() const {
  slip_params_schema().check(*this);
  require(transition_margin < rest_length, "transition_margin must lie in (0, rest_length)",
          transition_margin);
  require(attack_angle < std::numbers::pi / 2, "attack_angle must lie in (0, pi/2)", attack_angle);
  require(stiffness_min <= stiffness, "stiffness_min must lie in [0, stiffness]", stiffness_min);
  require(stiffness_max >= stiffness, "stiffness_max must be finite and >= stiffness", stiffness_max);
}

}  // namespace stride::models::slip
