#include "stride/models/bauer/elastic_coupling.hpp"

#include <numbers>
#include <sstream>
#include <string>

namespace stride::models::bauer {
namespace {

constexpr std::array<Coupling, 6> kAll = {Coupling::kTrunkThigh, Coupling::kTrunkShank,
                                          Coupling::kThighShank, Coupling::kThighThigh,
                                          Coupling::kShankShank, Coupling::kThighShankCross};

std::string number(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

void require_finite(double v, const char* field) {
  if (!std::isfinite(v))
    throw std::invalid_argument(std::string("CouplingParameters: ") + field +
                                ": expected a finite value, got " + number(v));
}

}  // namespace

std::string_view coupling_name(Coupling c) {
  switch (c) {
    case Coupling::kTrunkThigh:
      return "t_lt";
    case Coupling::kTrunkShank:
      return "t_ls";
    case Coupling::kThighShank:
      return "lt_ls";
    case Coupling::kThighThigh:
      return "lt_lt";
    case Coupling::kShankShank:
      return "ls_ls";
    case Coupling::kThighShankCross:
      return "lt1_ls2";
  }
  throw std::invalid_argument("coupling_name: expected one of the six Coupling values, got " +
                              std::to_string(static_cast<int>(c)));
}

Coupling parse_coupling(std::string_view name) {
  std::string names;
  for (Coupling c : kAll) {
    if (coupling_name(c) == name) return c;
    if (!names.empty()) names += ", ";
    names += coupling_name(c);
  }
  throw std::invalid_argument("parse_coupling: expected one of " + names + ", got \"" + std::string(name) +
                              "\"");
}

bool coupling_has_ratio(Coupling c) {
  return c == Coupling::kTrunkShank || c == Coupling::kShankShank || c == Coupling::kThighShankCross;
}

bool coupling_has_resting_angle(Coupling c) {
  return c != Coupling::kThighThigh && c != Coupling::kShankShank;
}

void CouplingParameters::validate() const {
  (void)coupling_name(topology);  // throws on a value outside the enum
  require_finite(stiffness, "stiffness");
  require_finite(exponent, "exponent");
  require_finite(resting_angle, "resting_angle");
  require_finite(ratio, "ratio");
  if (stiffness < 0.0)
    throw std::invalid_argument("CouplingParameters: stiffness: expected k >= 0, got " + number(stiffness));
  if (exponent <= 0.0)
    throw std::invalid_argument("CouplingParameters: exponent: expected nu > 0, got " + number(exponent));
  if (!coupling_has_resting_angle(topology) && resting_angle != 0.0)
    throw std::invalid_argument("CouplingParameters: resting_angle: expected 0 for " +
                                std::string(coupling_name(topology)) + " (Bauer2016 eqs. (30), (31)), got " +
                                number(resting_angle));
  if (coupling_has_ratio(topology) && ratio < 0.0)
    throw std::invalid_argument("CouplingParameters: ratio: expected i >= 0 for " +
                                std::string(coupling_name(topology)) + ", got " + number(ratio));
}

RelativeAngles relative_angles(const CouplingParameters& p) {
  p.validate();
  const double i = p.ratio;
  RelativeAngles r;
  auto& a = r.angle[0];
  auto& b = r.angle[1];
  // Indices into q_B: 0 = q1 stance hip, 1 = q2 swing hip, 2 = q3 stance knee, 3 = q4 swing knee.
  switch (p.topology) {
    case Coupling::kTrunkThigh:  // φ_k = π + q_k (eq. (27), measured from the trunk axis)
      r.count = 2;
      a.gradient(0) = 1.0;
      b.gradient(1) = 1.0;
      a.offset = b.offset = std::numbers::pi;
      break;
    case Coupling::kTrunkShank:  // φ_k = π + q_k + i q_{k+2} (eq. (28))
      r.count = 2;
      a.gradient(0) = 1.0;
      a.gradient(2) = i;
      b.gradient(1) = 1.0;
      b.gradient(3) = i;
      a.offset = b.offset = std::numbers::pi;
      break;
    case Coupling::kThighShank:  // φ_k = q_{k+2} (eq. (29))
      r.count = 2;
      a.gradient(2) = 1.0;
      b.gradient(3) = 1.0;
      break;
    case Coupling::kThighThigh:  // φ = q2 − q1 (eq. (30))
      r.count = 1;
      a.gradient(0) = -1.0;
      a.gradient(1) = 1.0;
      break;
    case Coupling::kShankShank:  // φ = q2 + i q4 − (q1 + i q3) (eq. (31))
      r.count = 1;
      a.gradient(0) = -1.0;
      a.gradient(1) = 1.0;
      a.gradient(2) = -i;
      a.gradient(3) = i;
      break;
    case Coupling::kThighShankCross:  // φ_a = q2 + i q4 − q1, φ_b = q1 + i q3 − q2 (eq. (32))
      r.count = 2;
      a.gradient(0) = -1.0;
      a.gradient(1) = 1.0;
      a.gradient(3) = i;
      b.gradient(0) = 1.0;
      b.gradient(1) = -1.0;
      b.gradient(2) = i;
      break;
  }
  return r;
}

}  // namespace stride::models::bauer
