#pragma once
/// \file slip_registry.hpp
/// The parameters and builders of the SLIP walkers of Visser et al. as registry models
/// ("slip.passive", "slip.vslip", "slip.feet", "slip.knees"; the entries themselves are in
/// registry.cpp), so that scenario files, `stride simulate` and `stride report` can build them
/// from a name and a table of numbers.
///
/// Each model's parameters are structs with a schema (parameters.hpp), declared once:
/// - mechanics (SlipParams, Visser et al. Table I): slip_mechanics_schema() for the passive
///   model, slip_params_schema() (with the V-SLIP controller) for the others; the swing-leg
///   models add vslip_feet_schema() / vslip_knees_schema() (Sec. IV-C, V-C);
/// - the reference (V-SLIP and the swing-leg models): ReferenceFitParams, harmonics (N of the
///   Fourier reference, footnote 1; default 16);
/// - the gait (PassiveGaitChoice): target_speed [m/s] (the passive gait of the main family with
///   this average speed; the paper's V-SLIP walks at 1.18 m/s, Sec. VI) or, when energy > 0, the
///   gait at that system energy [J] (our choice: the paper does not state its passive gait's
///   energy);
/// - the start (SlipStart, our choice: at mid-stance of that gait, perturbed): start_height [m]
///   added to the hip height, start_momentum (factor on the horizontal momentum p1) and
///   start_vertical_momentum [kg m/s] (p2 at the start). 0, 1, 0 starts on the passive gait.

#include <memory>

#include "stride/models/parameters.hpp"
#include "stride/models/registry.hpp"
#include "stride/models/slip/passive_slip.hpp"
#include "stride/models/slip/reference_gait.hpp"
#include "stride/models/slip/slip_params.hpp"
#include "stride/models/slip/vslip_feet.hpp"
#include "stride/models/slip/vslip_knees.hpp"

namespace stride::models::slip {

/// Which passive gait of the main family a SLIP model starts from (and the V-SLIP tracks).
struct PassiveGaitChoice {
  double target_speed = 1.18;  ///< [m/s], average speed of the gait (Sec. VI); used when energy = 0
  double energy = 0.0;         ///< [J]; > 0: the gait at this system energy instead
  double energy_lo = 150.0;    ///< [J], secant bracket on E for target_speed (Table I: 1.18 m/s at 151.78 J)
  double energy_hi = 154.0;    ///< [J]
};

/// The fields of PassiveGaitChoice: target_speed, energy, energy_lo, energy_hi.
const ParameterSchema<PassiveGaitChoice>& passive_gait_choice_schema();

/// The perturbation of the start of a SLIP run (our choice; see the file comment).
struct SlipStart {
  double height = 0.0;             ///< start_height [m], added to the hip height q2
  double momentum_factor = 1.0;    ///< start_momentum (> 0), factor on the horizontal momenta
  double vertical_momentum = 0.0;  ///< start_vertical_momentum [kg m/s], added to p2
};

/// The fields of SlipStart: start_height, start_momentum, start_vertical_momentum.
const ParameterSchema<SlipStart>& slip_start_schema();

/// The Fourier fit of the V-SLIP reference.
struct ReferenceFitParams {
  int harmonics = 16;  ///< N of the Fourier series (footnote 1), in [1, 64]
};

/// The field of ReferenceFitParams: harmonics.
const ParameterSchema<ReferenceFitParams>& reference_fit_schema();

/// The passive gait chosen by `choice` (see PassiveGaitChoice).
/// \throws std::invalid_argument when no gait of the main family has that speed or energy.
PassiveGait slip_gait(const SlipParams& params, const PassiveGaitChoice& choice);

/// The V-SLIP reference (Fourier series with `fit.harmonics` harmonics, footnote 1) fitted to
/// slip_gait(params, choice). \throws std::invalid_argument as slip_gait.
std::shared_ptr<const ReferenceGait> slip_reference(const SlipParams& params, const PassiveGaitChoice& choice,
                                                    const ReferenceFitParams& fit);

/// SlipParams from a parameter table: slip_params_schema().pick (fields missing from the table
/// keep the Table I defaults: the passive model has no controller parameters; other keys are
/// ignored), then validate(). \throws std::invalid_argument for invalid values.
SlipParams slip_params_from(const ParameterSet& parameters);

/// slip_gait with the PassiveGaitChoice fields of the table (missing ones: defaults).
/// \throws std::invalid_argument as slip_gait, or for values out of bounds.
PassiveGait slip_gait_from(const SlipParams& params, const ParameterSet& parameters);

/// slip_reference with the PassiveGaitChoice and ReferenceFitParams fields of the table.
/// \throws std::invalid_argument as slip_gait_from, or for harmonics not an integer in [1, 64].
std::shared_ptr<const ReferenceGait> slip_reference_from(const SlipParams& params,
                                                         const ParameterSet& parameters);

/// VslipFeetParams from a table: vslip_feet_schema().pick, then validate().
/// \throws std::invalid_argument for invalid values.
VslipFeetParams slip_feet_params_from(const ParameterSet& parameters);

/// VslipKneesParams from a table: vslip_knees_schema().pick, then validate().
/// \throws std::invalid_argument for invalid values.
VslipKneesParams slip_knees_params_from(const ParameterSet& parameters);

/// The perturbed start of a swing-leg model from its single-support state just after a lift-off
/// of the reference (our choice of start): q2 += start.height, the `momenta` momenta from index
/// `momentum_offset` (p1, p2, ...) times start.momentum_factor, p2 += start.vertical_momentum.
Eigen::VectorXd swing_start_state(const Eigen::VectorXd& lift_off, int momentum_offset, int momenta,
                                  const SlipStart& start);

/// swing_start_state with the SlipStart fields of the table. \throws std::invalid_argument for
/// values out of bounds.
Eigen::VectorXd swing_start_state(const Eigen::VectorXd& lift_off, int momentum_offset, int momenta,
                                  const ParameterSet& parameters);

/// The parameters of the registry model "slip.passive" (no controller fields).
struct PassiveSlipModelParams {
  SlipParams slip;  ///< mechanics only (slip_mechanics_schema)
  PassiveGaitChoice gait;
  SlipStart start;
};

/// The parameters of the registry model "slip.vslip".
struct VslipModelParams {
  SlipParams slip;
  ReferenceFitParams reference;
  PassiveGaitChoice gait;
  SlipStart start;
};

/// The parameters of the registry model "slip.feet".
struct FeetModelParams {
  VslipFeetParams feet;
  ReferenceFitParams reference;
  PassiveGaitChoice gait;
  SlipStart start;
};

/// The parameters of the registry model "slip.knees".
struct KneesModelParams {
  VslipKneesParams knees;
  ReferenceFitParams reference;
  PassiveGaitChoice gait;
  SlipStart start;
};

/// "slip.passive": make_passive_slip, starting in "single" at (ξ, q2, p1, p2) =
/// (0, y + start_height, start_momentum · p1*, start_vertical_momentum) with (0, y, p1*, 0) the
/// gait's mid-stance state. \throws std::invalid_argument for invalid parameters or no gait.
ModelInstance make_passive_slip_instance(const PassiveSlipModelParams& p);

/// "slip.vslip": make_vslip (audited: states q1, q2, p1, p2, c1, W_port, W_abs in "single"),
/// starting at (0, y + start_height, start_momentum · p1*, start_vertical_momentum, 0, 0, 0) with
/// y, p1* from the reference's passive gait.
ModelInstance make_vslip_instance(const VslipModelParams& p);

/// "slip.feet": make_vslip_feet (audited, SwingModelOptions::audit) on the hip_reference of
/// slip_reference, starting in "single_support" from swing_start_state of
/// feet_lift_off_map(reference_lift_off_state) (momenta p1, p2, p3), audit states zero.
ModelInstance make_feet_instance(const FeetModelParams& p);

/// "slip.knees": make_vslip_knees (audited), started like slip.feet from knees_lift_off_map
/// (momenta p1..p4).
ModelInstance make_knees_instance(const KneesModelParams& p);

}  // namespace stride::models::slip
