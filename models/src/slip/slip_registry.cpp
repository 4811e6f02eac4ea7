#include "stride/models/slip/slip_registry.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "stride/models/slip/vslip.hpp"
#include "stride/models/slip/vslip_feet.hpp"
#include "stride/models/slip/vslip_knees.hpp"

namespace stride::models::slip {

namespace {

double entry(const ParameterSet& p, const char* key) {
  const auto it = p.find(key);
  if (it == p.end()) throw std::invalid_argument(std::string("slip model: missing parameter '") + key + "'");
  return it->second;
}

double entry_or(const ParameterSet& p, const char* key, double fallback) {
  const auto it = p.find(key);
  return it == p.end() ? fallback : it->second;
}

// The gait and start parameters shared by both models (see slip_registry.hpp).
void add_gait_defaults(ParameterSet& d) {
  d["target_speed"] = 1.18;  // Visser et al. Sec. VI
  d["energy"] = 0.0;
  d["energy_lo"] = 150.0;  // secant bracket on E for target_speed (Table I: 1.18 m/s at 151.78 J)
  d["energy_hi"] = 154.0;
  d["start_height"] = 0.0;
  d["start_momentum"] = 1.0;
  d["start_vertical_momentum"] = 0.0;
}

// The perturbed mid-stance start (0, y + dy, f p1*, p2) of a gait.
Vector midstance_start(const PassiveGait& gait, const ParameterSet& p) {
  const double factor = entry(p, "start_momentum");
  if (!(factor > 0.0)) throw std::invalid_argument("slip model: start_momentum must be positive");
  Vector x(4);
  x << 0.0, gait.midstance_state[1] + entry(p, "start_height"), factor * gait.midstance_state[2],
      entry(p, "start_vertical_momentum");
  return x;
}

}  // namespace

SlipParams slip_params_from(const ParameterSet& p) {
  SlipParams s;
  s.hip_mass = entry_or(p, "hip_mass", s.hip_mass);
  s.rest_length = entry_or(p, "rest_length", s.rest_length);
  s.transition_margin = entry_or(p, "transition_margin", s.transition_margin);
  s.attack_angle = entry_or(p, "attack_angle", s.attack_angle);
  s.stiffness = entry_or(p, "stiffness", s.stiffness);
  s.stiffness_min = entry_or(p, "stiffness_min", s.stiffness_min);
  s.stiffness_max = entry_or(p, "stiffness_max", s.stiffness_max);
  s.kappa_p = entry_or(p, "kappa_p", s.kappa_p);
  s.kappa_d = entry_or(p, "kappa_d", s.kappa_d);
  s.kappa_v = entry_or(p, "kappa_v", s.kappa_v);
  s.gravity = entry_or(p, "gravity", s.gravity);
  s.validate();
  return s;
}

PassiveGait slip_gait_from(const SlipParams& params, const ParameterSet& p) {
  const double energy = entry(p, "energy");
  PassiveGait gait;
  if (energy > 0.0) {
    gait = find_passive_gait(params, energy);
    if (!gait.found)
      throw std::invalid_argument("slip model: no passive gait at energy " + std::to_string(energy) +
                                  " J: " + gait.message);
  } else {
    const double speed = entry(p, "target_speed");
    if (!(speed > 0.0)) throw std::invalid_argument("slip model: target_speed must be positive");
    gait = find_passive_gait_at_speed(params, speed, entry(p, "energy_lo"), entry(p, "energy_hi"));
    if (!gait.found)
      throw std::invalid_argument("slip model: no passive gait at " + std::to_string(speed) +
                                  " m/s from the energy bracket [energy_lo, energy_hi] (set energy > 0 "
                                  "or widen the bracket): " +
                                  gait.message);
  }
  return gait;
}

std::shared_ptr<const ReferenceGait> slip_reference_from(const SlipParams& params, const ParameterSet& p) {
  const double harmonics = entry(p, "harmonics");
  if (harmonics != std::floor(harmonics) || harmonics < 1 || harmonics > 64)
    throw std::invalid_argument("slip model: harmonics must be an integer in [1, 64], got " +
                                std::to_string(harmonics));
  const PassiveGait gait = slip_gait_from(params, p);
  return std::make_shared<const ReferenceGait>(
      make_reference_gait(params, gait, static_cast<int>(harmonics)));
}

ModelInfo slip_passive_info() {
  ModelInfo info;
  info.name = "slip.passive";
  info.description =
      "Visser et al. passive bipedal SLIP (Sec. II), started at mid-stance of its natural gait "
      "(states: xi = q1 - c1, q2, p1, p2; double support adds d = c2 - c1)";
  const SlipParams d;
  info.defaults = {{"hip_mass", d.hip_mass},
                   {"rest_length", d.rest_length},
                   {"attack_angle", d.attack_angle},
                   {"stiffness", d.stiffness},
                   {"gravity", d.gravity}};
  add_gait_defaults(info.defaults);
  info.make = [](const ParameterSet& p) {
    const SlipParams params = slip_params_from(p);
    const PassiveGait gait = slip_gait_from(params, p);
    ModelInstance m;
    m.system = std::make_shared<const hybrid::HybridSystem>(make_passive_slip(params));
    m.initial_mode = kSingleSupport;
    m.initial_state = midstance_start(gait, p);
    m.state_names = {"xi", "q2", "p1", "p2"};
    return m;
  };
  return info;
}

ModelInfo slip_vslip_info() {
  ModelInfo info;
  info.name = "slip.vslip";
  info.description =
      "Visser et al. V-SLIP (Sec. III) under the Proposition 1 controller on a 16-harmonic Fourier "
      "reference of the passive gait (states: q1, q2, p1, p2, c1 [, c2], W_port, W_abs)";
  const SlipParams d;
  info.defaults = {{"hip_mass", d.hip_mass},
                   {"rest_length", d.rest_length},
                   {"transition_margin", d.transition_margin},
                   {"attack_angle", d.attack_angle},
                   {"stiffness", d.stiffness},
                   {"stiffness_min", d.stiffness_min},
                   {"stiffness_max", d.stiffness_max},
                   {"kappa_p", d.kappa_p},
                   {"kappa_d", d.kappa_d},
                   {"kappa_v", d.kappa_v},
                   {"gravity", d.gravity},
                   {"harmonics", 16.0}};
  add_gait_defaults(info.defaults);
  info.make = [](const ParameterSet& p) {
    const SlipParams params = slip_params_from(p);
    auto reference = slip_reference_from(params, p);
    PassiveGait gait;
    gait.midstance_state = reference->midstance_state().head(4);
    const Vector start = midstance_start(gait, p);
    ModelInstance m;
    VslipOptions o;
    o.audit = true;
    m.system = std::make_shared<const hybrid::HybridSystem>(make_vslip(params, reference, o));
    m.initial_mode = kVslipModeNames[0];
    m.initial_state = Vector::Zero(7);
    m.initial_state.head(4) = start;
    m.state_names = {"q1", "q2", "p1", "p2", "c1", "W_port", "W_abs"};
    return m;
  };
  return info;
}

VslipFeetParams slip_feet_params_from(const ParameterSet& p) {
  VslipFeetParams f;
  static_cast<SlipParams&>(f) = slip_params_from(p);
  f.foot_mass = entry_or(p, "foot_mass", f.foot_mass);
  f.kappa_a = entry_or(p, "kappa_a", f.kappa_a);
  f.kappa_w = entry_or(p, "kappa_w", f.kappa_w);
  f.validate();
  return f;
}

VslipKneesParams slip_knees_params_from(const ParameterSet& p) {
  VslipKneesParams k;
  k.base = slip_feet_params_from(p);
  k.kappa_l = entry_or(p, "kappa_l", k.kappa_l);
  k.kappa_n = entry_or(p, "kappa_n", k.kappa_n);
  k.retraction = entry_or(p, "retraction", k.retraction);
  k.validate();
  return k;
}

Eigen::VectorXd swing_start_state(const Eigen::VectorXd& lift_off, int momentum_offset, int momenta,
                                  const ParameterSet& p) {
  const double factor = entry(p, "start_momentum");
  if (!(factor > 0.0)) throw std::invalid_argument("slip model: start_momentum must be positive");
  Eigen::VectorXd x = lift_off;
  x[1] += entry(p, "start_height");
  x.segment(momentum_offset, momenta) *= factor;
  x[momentum_offset + 1] += entry(p, "start_vertical_momentum");
  return x;
}

namespace {

ParameterSet swing_defaults(bool knees) {
  const VslipKneesParams d;
  const VslipFeetParams& f = d.base;
  ParameterSet s = {{"hip_mass", f.hip_mass},
                    {"rest_length", f.rest_length},
                    {"transition_margin", f.transition_margin},
                    {"attack_angle", f.attack_angle},
                    {"stiffness", f.stiffness},
                    {"stiffness_min", f.stiffness_min},
                    {"stiffness_max", f.stiffness_max},
                    {"kappa_p", f.kappa_p},
                    {"kappa_d", f.kappa_d},
                    {"kappa_v", f.kappa_v},
                    {"gravity", f.gravity},
                    {"harmonics", 16.0},
                    {"foot_mass", f.foot_mass},
                    {"kappa_a", f.kappa_a},
                    {"kappa_w", f.kappa_w}};
  if (knees) {
    s["kappa_l"] = d.kappa_l;
    s["kappa_n"] = d.kappa_n;
    s["retraction"] = d.retraction;
  }
  add_gait_defaults(s);
  return s;
}

std::vector<std::string> with_audit_names(std::vector<std::string> names) {
  for (const char* n : {"W_abs", "W_port", "E_td", "E_lo", "X"}) names.emplace_back(n);
  return names;
}

}  // namespace

ModelInfo slip_feet_info() {
  ModelInfo info;
  info.name = "slip.feet";
  info.description =
      "Visser et al. V-SLIP with feet (Sec. IV) under the Proposition 2 controller, started just after a "
      "lift-off of the reference (states: q1, q2, q3, p1, p2, p3, c, sigma, q3_lo, W_abs, W_port, E_td, "
      "E_lo, "
      "X; double support: q1, q2, p1, p2, c_r, c_f + audit)";
  info.defaults = swing_defaults(false);
  info.make = [](const ParameterSet& p) {
    const VslipFeetParams params = slip_feet_params_from(p);
    const HipReference ref = hip_reference(*slip_reference_from(params, p));
    const Eigen::VectorXd lo =
        feet_lift_off_map(params, ref.step_length, reference_lift_off_state(params, ref));
    ModelInstance m;
    m.system = std::make_shared<const hybrid::HybridSystem>(make_vslip_feet(params, ref, {.audit = true}));
    m.initial_mode = "single_support";
    m.initial_state = Vector::Zero(kFeetSingleSupportDim + kAuditStates);
    m.initial_state.head(kFeetSingleSupportDim) = swing_start_state(lo, 3, 3, p);
    m.state_names = with_audit_names({"q1", "q2", "q3", "p1", "p2", "p3", "c", "sigma", "q3_lo"});
    return m;
  };
  return info;
}

ModelInfo slip_knees_info() {
  ModelInfo info;
  info.name = "slip.knees";
  info.description =
      "Visser et al. V-SLIP with knees (Sec. V) under the Proposition 3 controller, started just after a "
      "lift-off of the reference (states: q1, q2, q3, q4, p1, p2, p3, p4, c, sigma, q3_lo, q4_lo + audit)";
  info.defaults = swing_defaults(true);
  info.make = [](const ParameterSet& p) {
    const VslipKneesParams params = slip_knees_params_from(p);
    const HipReference ref = hip_reference(*slip_reference_from(params.base, p));
    const Eigen::VectorXd lo =
        knees_lift_off_map(params, ref.step_length, reference_lift_off_state(params.base, ref));
    ModelInstance m;
    m.system = std::make_shared<const hybrid::HybridSystem>(make_vslip_knees(params, ref, {.audit = true}));
    m.initial_mode = "single_support";
    m.initial_state = Vector::Zero(kKneesSingleSupportDim + kAuditStates);
    m.initial_state.head(kKneesSingleSupportDim) = swing_start_state(lo, 4, 4, p);
    m.state_names =
        with_audit_names({"q1", "q2", "q3", "q4", "p1", "p2", "p3", "p4", "c", "sigma", "q3_lo", "q4_lo"});
    return m;
  };
  return info;
}

}  // namespace stride::models::slip
