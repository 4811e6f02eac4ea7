#pragma once
/// \file slip_registry.hpp
/// The SLIP walkers of Visser et al. as registry models ("slip.passive", "slip.vslip",
/// "slip.feet", "slip.knees"), so that
/// scenario files, `stride simulate` and `stride report` can build them from a name and a table
/// of numbers.
///
/// Parameters (SI units, angles in rad):
/// - mechanics, both models (Visser et al. Table I, SlipParams): hip_mass, rest_length,
///   attack_angle, stiffness, gravity;
/// - V-SLIP only: transition_margin (L_e), stiffness_min, stiffness_max, kappa_p, kappa_d,
///   kappa_v, harmonics (N of the Fourier reference, footnote 1; default 16);
/// - the gait: target_speed [m/s] (the passive gait of the main family with this average speed;
///   the paper's V-SLIP walks at 1.18 m/s, Sec. VI) or, when energy > 0, the gait at that system
///   energy [J] (our choice: the paper does not state its passive gait's energy);
/// - the start (our choice: at mid-stance of that gait, perturbed): start_height [m] added to
///   the mid-stance hip height, start_momentum (factor on the horizontal momentum p1) and
///   start_vertical_momentum [kg m/s] (p2 at the start). 0, 1, 0 starts on the passive gait.

#include <memory>
#include <string_view>

#include "stride/models/registry.hpp"
#include "stride/models/slip/passive_slip.hpp"
#include "stride/models/slip/reference_gait.hpp"
#include "stride/models/slip/slip_params.hpp"
#include "stride/models/slip/vslip_feet.hpp"
#include "stride/models/slip/vslip_knees.hpp"

namespace stride::models::slip {

/// SlipParams from a full parameter table (entries missing from the table keep the Table I
/// defaults: the passive model has no controller parameters). \throws std::invalid_argument
/// for invalid values (SlipParams::validate).
SlipParams slip_params_from(const ParameterSet& parameters);

/// The passive gait chosen by the table's target_speed / energy (see the file comment).
/// \throws std::invalid_argument when no gait of the main family has that speed or energy.
PassiveGait slip_gait_from(const SlipParams& params, const ParameterSet& parameters);

/// The V-SLIP reference (Fourier series with `harmonics` harmonics, footnote 1) fitted to the
/// gait of slip_gait_from. \throws std::invalid_argument as slip_gait_from, or for harmonics
/// not an integer in [1, 64].
std::shared_ptr<const ReferenceGait> slip_reference_from(const SlipParams& params,
                                                         const ParameterSet& parameters);

/// The registry entry "slip.passive": make_passive_slip, starting in "single" at
/// (ξ, q2, p1, p2) = (0, y + start_height, start_momentum · p1*, start_vertical_momentum) with
/// (0, y, p1*, 0) the gait's mid-stance state.
ModelInfo slip_passive_info();

/// The registry entry "slip.vslip": make_vslip (audited: states q1, q2, p1, p2, c1, W_port,
/// W_abs in "single"), starting at (0, y + start_height, start_momentum · p1*,
/// start_vertical_momentum, 0, 0, 0) with y, p1* from the reference's passive gait.
ModelInfo slip_vslip_info();

/// VslipFeetParams from a full table: slip_params_from plus foot_mass, kappa_a, kappa_w (Sec. IV-C;
/// missing entries keep their defaults). \throws std::invalid_argument for invalid values.
VslipFeetParams slip_feet_params_from(const ParameterSet& parameters);

/// VslipKneesParams from a full table: slip_feet_params_from plus kappa_l, kappa_n, retraction
/// (Sec. V-C). \throws std::invalid_argument for invalid values.
VslipKneesParams slip_knees_params_from(const ParameterSet& parameters);

/// The perturbed start of a swing-leg model from its single-support state just after a lift-off
/// of the reference (our choice of start): q2 += start_height, the `momenta` momenta from index
/// `momentum_offset` (p1, p2, ...) times start_momentum, p2 += start_vertical_momentum.
Eigen::VectorXd swing_start_state(const Eigen::VectorXd& lift_off, int momentum_offset, int momenta,
                                  const ParameterSet& parameters);

/// The registry entry "slip.feet": make_vslip_feet (audited, SwingModelOptions::audit) on the
/// hip_reference of slip_reference_from, starting in "single_support" from swing_start_state of
/// feet_lift_off_map(reference_lift_off_state) (momenta p1, p2, p3), audit states zero. Extra
/// parameters: foot_mass [kg], kappa_a, kappa_w (Sec. IV-C).
ModelInfo slip_feet_info();

/// The registry entry "slip.knees": make_vslip_knees (audited), started like slip.feet from
/// knees_lift_off_map (momenta p1..p4). Extra parameters: kappa_l, kappa_n, retraction [m]
/// (Sec. V-C).
ModelInfo slip_knees_info();

}  // namespace stride::models::slip
