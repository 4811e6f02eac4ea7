#include "stride/models/slip/slip_registry.hpp"

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "stride/models/slip/vslip.hpp"

namespace stride::models::slip {

const ParameterSchema<PassiveGaitChoice>& passive_gait_choice_schema() {
  using P = PassiveGaitChoice;
  static const ParameterSchema<P> schema =
      ParameterSchema<P>("slip gait")
          .real("target_speed", &P::target_speed, "m/s", "average speed of the passive gait (Sec. VI)",
                kPositive, kInfinity)
          .real("energy", &P::energy, "J", "> 0: the passive gait at this energy instead of target_speed",
                0.0, kInfinity)
          .real("energy_lo", &P::energy_lo, "J", "secant bracket on E for target_speed (lower end)",
                kPositive, kInfinity)
          .real("energy_hi", &P::energy_hi, "J", "secant bracket on E for target_speed (upper end)",
                kPositive, kInfinity);
  return schema;
}

const ParameterSchema<SlipStart>& slip_start_schema() {
  using P = SlipStart;
  static const ParameterSchema<P> schema =
      ParameterSchema<P>("slip start")
          .real("start_height", &P::height, "m", "added to the hip height of the start", -kInfinity,
                kInfinity)
          .real("start_momentum", &P::momentum_factor, "", "factor on the horizontal momenta of the start",
                kPositive, kInfinity)
          .real("start_vertical_momentum", &P::vertical_momentum, "kg m/s", "added to p2 at the start",
                -kInfinity, kInfinity);
  return schema;
}

const ParameterSchema<ReferenceFitParams>& reference_fit_schema() {
  static const ParameterSchema<ReferenceFitParams> schema =
      ParameterSchema<ReferenceFitParams>("slip reference")
          .count("harmonics", &ReferenceFitParams::harmonics, "", "N of the Fourier reference (footnote 1)",
                 1, 64);
  return schema;
}

PassiveGait slip_gait(const SlipParams& params, const PassiveGaitChoice& choice) {
  passive_gait_choice_schema().check(choice);
  PassiveGait gait;
  if (choice.energy > 0.0) {
    gait = find_passive_gait(params, choice.energy);
    if (!gait.found)
      throw std::invalid_argument("slip model: no passive gait at energy " + std::to_string(choice.energy) +
                                  " J: " + gait.message);
  } else {
    gait = find_passive_gait_at_speed(params, choice.target_speed, choice.energy_lo, choice.energy_hi);
    if (!gait.found)
      throw std::invalid_argument("slip model: no passive gait at " + std::to_string(choice.target_speed) +
                                  " m/s from the energy bracket [energy_lo, energy_hi] (set energy > 0 "
                                  "or widen the bracket): " +
                                  gait.message);
  }
  return gait;
}

std::shared_ptr<const ReferenceGait> slip_reference(const SlipParams& params, const PassiveGaitChoice& choice,
                                                    const ReferenceFitParams& fit) {
  reference_fit_schema().check(fit);
  const PassiveGait gait = slip_gait(params, choice);
  return std::make_shared<const ReferenceGait>(make_reference_gait(params, gait, fit.harmonics));
}

SlipParams slip_params_from(const ParameterSet& p) {
  const SlipParams s = slip_params_schema().pick(p);
  s.validate();
  return s;
}

PassiveGait slip_gait_from(const SlipParams& params, const ParameterSet& p) {
  return slip_gait(params, passive_gait_choice_schema().pick(p));
}

std::shared_ptr<const ReferenceGait> slip_reference_from(const SlipParams& params, const ParameterSet& p) {
  return slip_reference(params, passive_gait_choice_schema().pick(p), reference_fit_schema().pick(p));
}

VslipFeetParams slip_feet_params_from(const ParameterSet& p) {
  const VslipFeetParams f = vslip_feet_schema().pick(p);
  f.validate();
  return f;
}

VslipKneesParams slip_knees_params_from(const ParameterSet& p) {
  const VslipKneesParams k = vslip_knees_schema().pick(p);
  k.validate();
  return k;
}

Eigen::VectorXd swing_start_state(const Eigen::VectorXd& lift_off, int momentum_offset, int momenta,
                                  const SlipStart& start) {
  slip_start_schema().check(start);
  Eigen::VectorXd x = lift_off;
  x[1] += start.height;
  x.segment(momentum_offset, momenta) *= start.momentum_factor;
  x[momentum_offset + 1] += start.vertical_momentum;
  return x;
}

Eigen::VectorXd swing_start_state(const Eigen::VectorXd& lift_off, int momentum_offset, int momenta,
                                  const ParameterSet& p) {
  return swing_start_state(lift_off, momentum_offset, momenta, slip_start_schema().pick(p));
}

namespace {

// The perturbed mid-stance start (0, y + dy, f p1*, p2) of a gait's mid-stance state.
Vector midstance_start(const Vector& midstance, const SlipStart& start) {
  slip_start_schema().check(start);
  Vector x(4);
  x << 0.0, midstance[1] + start.height, start.momentum_factor * midstance[2], start.vertical_momentum;
  return x;
}

std::vector<std::string> with_audit_names(std::vector<std::string> names) {
  for (const char* n : {"W_abs", "W_port", "E_td", "E_lo", "X"}) names.emplace_back(n);
  return names;
}

}  // namespace

ModelInstance make_passive_slip_instance(const PassiveSlipModelParams& p) {
  p.slip.validate();
  const PassiveGait gait = slip_gait(p.slip, p.gait);
  ModelInstance m;
  m.system = std::make_shared<const hybrid::HybridSystem>(make_passive_slip(p.slip));
  m.initial_mode = kSingleSupport;
  m.initial_state = midstance_start(gait.midstance_state, p.start);
  m.state_names = {"xi", "q2", "p1", "p2"};
  return m;
}

ModelInstance make_vslip_instance(const VslipModelParams& p) {
  p.slip.validate();
  auto reference = slip_reference(p.slip, p.gait, p.reference);
  const Vector start = midstance_start(reference->midstance_state().head(4), p.start);
  ModelInstance m;
  VslipOptions o;
  o.audit = true;
  m.system = std::make_shared<const hybrid::HybridSystem>(make_vslip(p.slip, reference, o));
  m.initial_mode = kVslipModeNames[0];
  m.initial_state = Vector::Zero(7);
  m.initial_state.head(4) = start;
  m.state_names = {"q1", "q2", "p1", "p2", "c1", "W_port", "W_abs"};
  return m;
}

ModelInstance make_feet_instance(const FeetModelParams& p) {
  p.feet.validate();
  const HipReference ref = hip_reference(*slip_reference(p.feet, p.gait, p.reference));
  const Eigen::VectorXd lo =
      feet_lift_off_map(p.feet, ref.step_length, reference_lift_off_state(p.feet, ref));
  ModelInstance m;
  m.system = std::make_shared<const hybrid::HybridSystem>(make_vslip_feet(p.feet, ref, {.audit = true}));
  m.initial_mode = "single_support";
  m.initial_state = Vector::Zero(kFeetSingleSupportDim + kAuditStates);
  m.initial_state.head(kFeetSingleSupportDim) = swing_start_state(lo, 3, 3, p.start);
  m.state_names = with_audit_names({"q1", "q2", "q3", "p1", "p2", "p3", "c", "sigma", "q3_lo"});
  return m;
}

ModelInstance make_knees_instance(const KneesModelParams& p) {
  p.knees.validate();
  const HipReference ref = hip_reference(*slip_reference(p.knees.base, p.gait, p.reference));
  const Eigen::VectorXd lo =
      knees_lift_off_map(p.knees, ref.step_length, reference_lift_off_state(p.knees.base, ref));
  ModelInstance m;
  m.system = std::make_shared<const hybrid::HybridSystem>(make_vslip_knees(p.knees, ref, {.audit = true}));
  m.initial_mode = "single_support";
  m.initial_state = Vector::Zero(kKneesSingleSupportDim + kAuditStates);
  m.initial_state.head(kKneesSingleSupportDim) = swing_start_state(lo, 4, 4, p.start);
  m.state_names =
      with_audit_names({"q1", "q2", "q3", "q4", "p1", "p2", "p3", "p4", "c", "sigma", "q3_lo", "q4_lo"});
  return m;
}

}  // namespace stride::models::slip
