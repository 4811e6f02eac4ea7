#pragma once
/// \file vslip_feet.hpp
/// The controlled V-SLIP model with feet (swing-leg dynamics) of Visser, Stramigioli & Carloni,
/// "Bipedal locomotion using variable stiffness actuation", Sec. IV (eqs. (11)–(14),
/// Proposition 2), as a closed-loop Stride hybrid system; and the double-support V-SLIP phase
/// with the Proposition 1 controller (Sec. III, eqs. (5), (9), (10)) that this model and the
/// model with knees (vslip_knees.hpp) share.
///
/// Modes and states (SI units; q1 horizontal and q2 vertical hip position, q3 swing-leg angle
/// measured from the −x axis, so the swing foot is at (q1 − L0 cos q3, q2 − L0 sin q3) and
/// touchdown happens near q3 = π − α0):
/// - "single_support" (9 states): x = (q1, q2, q3, p1, p2, p3, c, σ, q3_lo) with the
///   Boltzmann–Hamel momenta p = M_ss S(q) q̇ of eqs. (11)–(12), c the stance-foot position,
///   σ = t − t_lo the time since lift-off and q3_lo the swing angle at lift-off (the start of the
///   minimum-jerk reference). Flow eq. (13) with the paper's J and B, input u = (u1, τ) from
///   Proposition 2, eq. (14).
/// - "double_support_band" and "double_support" (6 states): x = (q1, q2, p1, p2, c_r, c_f), the
///   V-SLIP eq. (5) with rear and front contact points; input (u1, u2) from Proposition 1, eq. (9)
///   (pseudo-inverse, while a leg is within L_e of its rest length) and eq. (10) (both legs
///   shorter than L0 − L_e). The band is a mode of its own so that the controller's switch is an
///   event (exact saltation) instead of a discontinuity inside a flow.
/// With `SwingModelOptions::audit` every mode carries five more states
/// (W_abs, W_port, E_td, E_lo, X): ∫|⟨u|y⟩|dt, ∫⟨u|y⟩dt, the kinetic energy lost at touchdowns,
/// the kinetic energy gained at lift-offs and the accumulated coordinate shift (see below).
///
/// Guards: single support — "touchdown" (the swing foot, in front of the hip, comes down to the
/// floor: g = q2 − L0 sin(max(q3, π/2)), the foot height once the leg is past vertical, falling;
/// footnote 3: the rigid foot swings through the floor, so the foot *emerging* in front is not a
/// touchdown — it lands when it comes down from above, as the SLIP leg held at α0 does, eq. (1)),
/// "flight" (stance leg at
/// rest length, terminal), "fall" (q2 < L0/2, terminal); band — "lift_off" (rear leg at rest
/// length, L_r − L0 rising), "deep" (both legs shorter than L0 − L_e), "front_lift_off"
/// (terminal), "fall"; deep double support — "band", "fall". Guard gradients and reset
/// Jacobians come from forward-mode AD (hybrid/autodiff.hpp).
///
/// Momentum maps (Sec. IV-B): touchdown keeps (q̇1, q̇2) and sets p = M_ds (q̇1, q̇2): the hip
/// kinetic energy ½ m_h |q̇_hip|² is kept and exactly the swing foot's ½ m_f |v_foot|² is lost
/// (compliant impact). Lift-off sets ċ = q̇1 + L0 sin q3 q̇3 = 0 (the paper's z2 = (q1, q2,
/// q1 − L0 cos q3)) and keeps (q̇1, q̇2): the hip kinetic energy is kept and the foot gains
/// ½ m_f (L̇_r / sin q3)², because the paper's map fixes only the horizontal foot velocity while
/// the trailing leg still lengthens (L̇_r > 0) at lift-off. Both jumps are tracked by the audit.
///
/// Choices where the paper is open (documented and tested):
/// - the reference is periodic in q1 (HipReference); at every lift-off all horizontal
///   coordinates are shifted by −step_length (exact by periodicity; X accumulates the shift) —
///   on flat ground; with a ground profile (SwingModelOptions::ground, issue 4) the coordinates
///   stay absolute;
/// - T_swing = HipReference::single_support_time;
/// - stiffness bounds: u1 is clipped to [k_min − k0, k_max − k0]; when it is clipped in single
///   support, τ is re-solved from the h3 row of eq. (14) with the clipped u1, so the swing-leg
///   error dynamics stay exact; in double support both inputs are clipped;
/// - total mass in the cost of transport eq. (20): m_h + 2 m_f.

#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "stride/hybrid/hybrid_system.hpp"
#include "stride/hybrid/simulator.hpp"
#include "stride/models/slip/slip_params.hpp"
#include "stride/models/slip/swing_reference.hpp"
#include "stride/models/slip/vslip.hpp"

namespace stride::models::slip {

/// Parameters of the V-SLIP with feet (SI): the V-SLIP parameters of Table I (SlipParams, the
/// base) plus m_f = 2.5 kg, κa = 1000, κw = 40 (Sec. IV-C).
struct VslipFeetParams : SlipParams {
  double foot_mass = 2.5;   ///< m_f [kg]
  double kappa_a = 1000.0;  ///< swing-angle gain (Sec. IV-C)
  double kappa_w = 40.0;    ///< swing-angle damping gain
  /// SlipParams::validate() and the bounds of vslip_feet_schema(). \throws std::invalid_argument.
  void validate() const;
  /// m = m_h + m_f, the mass of the rigid swing-leg body of Fig. 6 [kg].
  [[nodiscard]] double swing_body_mass() const { return hip_mass + foot_mass; }
  /// d_com = m_f L0 / (m_h + m_f) [m].
  [[nodiscard]] double com_offset() const;
  /// J_com = m_h d_com² + m_f (L0 − d_com)² [kg m²].
  [[nodiscard]] double com_inertia() const;
  /// m_h + 2 m_f, the total mass of eq. (20) [kg].
  [[nodiscard]] double total_mass() const { return hip_mass + 2.0 * foot_mass; }
};

/// Every field of VslipFeetParams: slip_params_schema() then foot_mass, kappa_a, kappa_w (> 0).
const ParameterSchema<VslipFeetParams>& vslip_feet_schema();

/// Options of the closed-loop factories.
struct SwingModelOptions {
  bool audit = false;              ///< append (W_abs, W_port, E_td, E_lo, X) to every mode
  bool terminal_lift_off = false;  ///< end a run at each lift-off (after its reset)
  /// Ground height z(x) (vslip.hpp); empty: flat ground z ≡ 0, and every function is bit for bit
  /// the flat-ground one. With a profile, as in make_vslip: foot i stands at (c_i, z(c_i)), so leg
  /// lengths, spring forces, energies and the lift-off angle use q2 − z(c_i); h1 = q2*(q1) + z(c) − q2
  /// is measured above the stance foot (the rear foot c_r in double support); the touchdown guard
  /// is the swing foot's height above the ground under it; and the lift-off shift by −D is off
  /// (absolute coordinates, so z is evaluated where the feet are; the reference is D-periodic, so
  /// the closed loop is the same). z is piecewise constant: guard gradients and reset Jacobians
  /// (AD) treat z(c) as a constant, exact away from a step edge.
  GroundProfile ground = nullptr;
};

/// Number of audit states appended by SwingModelOptions::audit.
inline constexpr int kAuditStates = 5;
/// Dimension of the double-support state (q1, q2, p1, p2, c_r, c_f).
inline constexpr int kDoubleSupportDim = 6;
/// Dimension of the single-support state of the model with feet.
inline constexpr int kFeetSingleSupportDim = 9;

// ---------------------------------------------------------------- double support (V-SLIP)

/// H = |p|²/(2 m_h) + m_h g0 q2 + ½k0(L0 − L_r)² + ½k0(L0 − L_f)² of the double-support state
/// (Visser Sec. II-A with M = diag(m_h, m_h), eq. (3)) [J]. Extra (audit) entries are ignored.
double double_support_energy(const VslipFeetParams& params, const Eigen::Ref<const Eigen::VectorXd>& x,
                             const GroundProfile& ground = {});

/// Proposition 1 inputs (u1, u2) of the double-support phase: eq. (9) with the Moore–Penrose
/// pseudo-inverse when `band`, eq. (10) otherwise; clipped to the stiffness bounds (6). When
/// `reference.gait` is set this is the V-SLIP's own controller, vslip_control() of vslip.hpp (same
/// state layout (q1, q2, p1, p2, c_rear, c_front)); otherwise (synthetic references) the same laws
/// evaluated here — `own_double_support_control`, which the tests check against vslip_control().
Eigen::Vector2d double_support_control(const VslipFeetParams& params, const HipReference& reference,
                                       const Eigen::Ref<const Eigen::VectorXd>& x, bool band,
                                       const GroundProfile& ground = {});

/// Proposition 1 evaluated by this file (the path for references without a ReferenceGait).
Eigen::Vector2d own_double_support_control(const VslipFeetParams& params, const HipReference& reference,
                                           const Eigen::Ref<const Eigen::VectorXd>& x, bool band,
                                           const GroundProfile& ground = {});

/// ẋ of the closed-loop double-support state (first 6 entries) and, when `dx` is longer, the
/// audit rates (|⟨u|y⟩|, ⟨u|y⟩, 0, 0, 0). `x` and `dx` have the same size (6 or 11).
/// Speed: the input is the law of own_double_support_control (equal to vslip_control() to
/// rounding) on drift terms computed once, with the reference from ReferenceGait::sample (one
/// pass) when `reference.gait` is set; no heap allocation.
void double_support_rhs(const VslipFeetParams& params, const HipReference& reference, bool band,
                        const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> dx,
                        const GroundProfile& ground = {});

// ---------------------------------------------------------------- single support (feet)

/// S(q) of eq. (11): v = S q̇, v the velocity of the swing-leg body's centre of mass.
Eigen::Matrix3d feet_velocity_map(const VslipFeetParams& params, double q3);
/// M_ss = diag(m, m, J_com) of eq. (12).
Eigen::Matrix3d feet_body_mass(const VslipFeetParams& params);
/// The generalized mass matrix Sᵀ M_ss S (½ q̇ᵀ Sᵀ M_ss S q̇ is the kinetic energy).
Eigen::Matrix3d feet_generalized_mass(const VslipFeetParams& params, double q3);
/// The 6 × 6 skew-symmetric J of eq. (13) at x = (q, p):
/// [[0, S⁻¹], [−S⁻ᵀ, S⁻ᵀ(∂ᵀ(Sᵀp)/∂q − ∂(Sᵀp)/∂q)S⁻¹]].
Eigen::Matrix<double, 6, 6> feet_interconnection(const VslipFeetParams& params,
                                                 const Eigen::Ref<const Eigen::VectorXd>& x);
/// [0; B] of eq. (13) with B = S⁻ᵀ [[∂φ1/∂q1, 0], [∂φ1/∂q2, 0], [0, 1]], φ1 = −½(L0 − L1)².
Eigen::Matrix<double, 6, 2> feet_input_matrix(const VslipFeetParams& params,
                                              const Eigen::Ref<const Eigen::VectorXd>& x,
                                              const GroundProfile& ground = {});
/// H = ½pᵀM_ss⁻¹p + (m_h + m_f)g0(q2 − d_com sin q3) + ½k0(L0 − L1)² (Sec. IV-A) [J].
double feet_single_support_energy(const VslipFeetParams& params, const Eigen::Ref<const Eigen::VectorXd>& x,
                                  const GroundProfile& ground = {});
/// ∇H (6) at x = (q, p, c, ...).
Eigen::Matrix<double, 6, 1> feet_energy_gradient(const VslipFeetParams& params,
                                                 const Eigen::Ref<const Eigen::VectorXd>& x,
                                                 const GroundProfile& ground = {});
/// q̇ = S⁻¹ M_ss⁻¹ p.
Eigen::Vector3d feet_joint_velocity(const VslipFeetParams& params,
                                    const Eigen::Ref<const Eigen::VectorXd>& x);
/// Velocity of the swing foot, (q̇1 + L0 sin q3 q̇3, q̇2 − L0 cos q3 q̇3).
Eigen::Vector2d feet_foot_velocity(const VslipFeetParams& params, const Eigen::Ref<const Eigen::VectorXd>& x);
/// Proposition 2 inputs (u1, τ), eq. (14), with q3* the minimum-jerk reference from x[8] to
/// π − α0 over T_swing evaluated at σ = x[7].
Eigen::Vector2d feet_single_support_control(const VslipFeetParams& params, const HipReference& reference,
                                            const Eigen::Ref<const Eigen::VectorXd>& x,
                                            const GroundProfile& ground = {});
/// ẋ of the closed-loop single-support state (eq. (13) with eq. (14), σ̇ = 1, ċ = q̇3_lo = 0)
/// plus the audit rates when x has 14 entries. Evaluated in fixed-size storage, with J∇H and B
/// multiplied out (J's lower-right block S⁻ᵀ(Dᵀ − D)S⁻¹ vanishes identically) and the terms the
/// flow and the controller share computed once; the reference in one pass
/// (FourierSeries::evaluate) when `reference.gait` is set. Equal to J∇H + [0; B] u of the matrix
/// functions above to rounding.
void feet_single_support_rhs(const VslipFeetParams& params, const HipReference& reference,
                             const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> dx,
                             const GroundProfile& ground = {});
/// Touchdown momentum map (Sec. IV-B): single-support x⁻ → double-support x⁺ (audit entries
/// carried, E_td increased by H⁻ − H⁺ = ½ m_f |v_foot|²).
Eigen::VectorXd feet_touchdown_map(const VslipFeetParams& params, const Eigen::Ref<const Eigen::VectorXd>& x,
                                   const GroundProfile& ground = {});
/// Lift-off momentum map (Sec. IV-B): double-support x⁻ → single-support x⁺, relabelling the
/// front foot as stance foot and shifting horizontal coordinates by −step_length (audit: E_lo
/// increased by H⁺ − H⁻, X by step_length).
Eigen::VectorXd feet_lift_off_map(const VslipFeetParams& params, double step_length,
                                  const Eigen::Ref<const Eigen::VectorXd>& x,
                                  const GroundProfile& ground = {});

/// The closed loop of Sec. IV as a HybridSystem (modes and guards described in the file
/// comment). \throws std::invalid_argument on invalid parameters or reference.
hybrid::HybridSystem make_vslip_feet(const VslipFeetParams& params, const HipReference& reference,
                                     const SwingModelOptions& options = {});

/// Error functions (h1, h2, h3) of Proposition 2 in mode `mode` of make_vslip_feet:
/// h1 = q2*(q1) − q2, h2 = q̇1*(q1) − q̇1, h3 = q3*(σ) − q3 (≡ 0 in double support, as in Fig. 7).
Eigen::Vector3d feet_errors(const VslipFeetParams& params, const HipReference& reference,
                            std::string_view mode, const Eigen::Ref<const Eigen::VectorXd>& x,
                            const GroundProfile& ground = {});

/// A double-support state on the reference just before lift-off: rear foot at q1 = 0, front foot
/// at step_length, q1 solving q1² + q2*(q1)² = L0² (Newton), q̇1 = q̇1*(q1), q̇2 = q2*'(q1) q̇1.
/// \throws std::runtime_error if the rear leg never reaches L0 on the reference.
Eigen::VectorXd reference_lift_off_state(const VslipFeetParams& params, const HipReference& reference);

// ---------------------------------------------------------------- walking summaries

/// The outcome of `walk_steps`: averages over the steps walked and the energy audit.
struct WalkResult {
  bool ok = false;
  std::string message;             ///< why it stopped early, if it did
  int steps = 0;                   ///< lift-off to lift-off steps completed
  double time = 0.0;               ///< [s]
  double distance = 0.0;           ///< hip travel Δx [m]
  double average_speed = 0.0;      ///< Δx / T [m/s]
  double cost_of_transport = 0.0;  ///< eq. (20): ∫|⟨u|y⟩|dt / (m_total g0 Δx)
  double abs_port_work = 0.0;      ///< ∫|⟨u|y⟩|dt [J]
  double port_work = 0.0;          ///< ∫⟨u|y⟩dt [J]
  double touchdown_loss = 0.0;     ///< Σ foot kinetic energy lost at touchdowns [J]
  double lift_off_gain = 0.0;      ///< Σ kinetic energy gained at lift-offs [J]
  double energy_change = 0.0;      ///< H(end) − H(start) [J]
  /// |ΔH − (W_port − E_td + E_lo)| / (W_abs + E_td + E_lo): the balance "stored energy change =
  /// port work − dissipation − impact losses" (no dissipation in the flows), relative to the
  /// total energy exchanged.
  double audit_residual = 0.0;
  std::vector<double> lift_off_times;  ///< time of each lift-off
  Eigen::VectorXd final_state;         ///< single-support state after the last lift-off (no audit)
};

/// Walks `steps` steps of an audited system built with terminal_lift_off, starting in mode
/// "single_support" from the non-audited state `x0` (just after a lift-off), and summarizes.
/// `single_support_energy` evaluates H of a single-support state. Shared by both swing-leg models.
WalkResult walk_steps(const hybrid::HybridSystem& system, const Eigen::VectorXd& x0, int steps,
                      const hybrid::SimulatorOptions& options,
                      const std::function<double(const Eigen::VectorXd&)>& single_support_energy,
                      double total_mass, double gravity);

namespace detail {
/// z(x), 0 for an empty profile.
inline double ground_height(const GroundProfile& ground, double x) { return ground ? ground(x) : 0.0; }
/// The value of a double or an AD scalar (the ground height is a constant for AD).
inline double scalar_value(double v) { return v; }
template <class T>
double scalar_value(const T& v) {
  return v.value();
}
/// The double-support energy for any scalar (double or hybrid::AutoDiff), x = (q1, q2, p1, p2, c_r, c_f),
/// feet at (c, z(c)).
template <class T>
T double_support_energy_t(const VslipFeetParams& p, const Eigen::Matrix<T, Eigen::Dynamic, 1>& x,
                          const GroundProfile& ground = {}) {
  using std::sqrt;
  const T yr = x[1] - ground_height(ground, scalar_value(x[4]));
  const T yf = x[1] - ground_height(ground, scalar_value(x[5]));
  const T lr = sqrt((x[0] - x[4]) * (x[0] - x[4]) + yr * yr);
  const T lf = sqrt((x[0] - x[5]) * (x[0] - x[5]) + yf * yf);
  const T er = p.rest_length - lr;
  const T ef = p.rest_length - lf;
  return (x[2] * x[2] + x[3] * x[3]) / (2.0 * p.hip_mass) + p.hip_mass * p.gravity * x[1] +
         0.5 * p.stiffness * (er * er + ef * ef);
}
/// Appends the modes "double_support_band" and "double_support" (dimension `dim`, 6 or 11) with
/// the Proposition 1 flows and their guards; `lift_off` (reset and target set by the caller) is
/// the band mode's first guard. Shared by make_vslip_feet and make_vslip_knees.
void add_double_support_modes(std::vector<hybrid::Mode>& modes, const VslipFeetParams& params,
                              const HipReference& reference, int dim, hybrid::Guard lift_off,
                              const GroundProfile& ground = {});
/// The guard "lift_off" (rear leg at rest length, L_r − L0 rising, target "single_support") with
/// the rear foot at (c_r, z(c_r)); the caller sets reset and terminal.
hybrid::Guard rear_lift_off_guard(double rest_length, const GroundProfile& ground = {});
}  // namespace detail

/// Average forward speed and cost of transport of the model with feet over `steps` steps from
/// the single-support state `x0` (9 entries, just after a lift-off).
WalkResult walk_vslip_feet(const VslipFeetParams& params, const HipReference& reference,
                           const Eigen::VectorXd& x0, int steps,
                           const hybrid::SimulatorOptions& options = {});

/// Response of a swing-leg model (feet or knees) to a single step in the ground (issue 4, the
/// paper's motivation of rough terrain), the analogue of vslip_step_response.
///
/// The walk over ground_step(edge, height) is compared, lift-off by lift-off, with the walk on
/// flat ground from the same start. At the k-th lift-off (the double-support state
/// (q1, q2, p1, p2, c_r, c_f) just before it) the deviation is
///   max(|Δq1|, |Δ(q2 − z(c_r))|, |Δp1|/m_h, |Δp2|/m_h, |Δc_r|, |Δc_f|)  [m or m/s],
/// horizontal coordinates taken modulo the k shifts by D of the flat run: hip height above the
/// stance foot, hip velocity and foothold positions (the reference is a function of q1, so the
/// footholds of the orbit are fixed, and a recovered gait puts its feet back where the flat one
/// does). The gait is disturbed at the first lift-off whose deviation exceeds `tolerance` and has
/// recovered at the first one after that whose deviation is below it again.
struct SwingStepResponse {
  double height = 0.0;            ///< step height [m] (> 0 up, < 0 down)
  double edge = 0.0;              ///< position of the step edge [m]
  bool survived = false;          ///< all `steps` lift-offs reached without a failure guard
  std::string failure;            ///< otherwise: the step and the failure guard's name
  int steps = 0;                  ///< lift-offs reached on the uneven ground
  int disturbed_step = -1;        ///< index of the first lift-off with deviation > tolerance
  int steps_to_recover = -1;      ///< lift-offs after it until the deviation < tolerance (−1: never)
  double tolerance = 1e-4;        ///< on the deviation [m, m/s]
  std::vector<double> deviation;  ///< per lift-off reached
  double max_deviation = 0.0;     ///< max of `deviation` [m, m/s]
};

/// The comparison of SwingStepResponse for any swing-leg system: `flat` and `rough` built with
/// terminal_lift_off (and no audit), `rough` with `ground`, walked `steps` lift-offs from the
/// non-audited single-support state `x0` (just after a lift-off); `step_length` is D (the shift of
/// the flat system). \throws std::invalid_argument for steps < 1 or a wrong size of x0.
SwingStepResponse swing_step_response(const hybrid::HybridSystem& flat, const hybrid::HybridSystem& rough,
                                      const GroundProfile& ground, double edge, double height,
                                      double step_length, double hip_mass, const Eigen::VectorXd& x0,
                                      int steps, double tolerance, const hybrid::SimulatorOptions& options);

/// Simulator settings of the step responses (CVODE BDF, rtol 1e-10, atol 1e-12).
hybrid::SimulatorOptions swing_step_simulator_options();

/// The model with feet over ground_step(edge, height), the edge `edge_steps` step lengths ahead of
/// the stance foot c of `x0` (9 entries, just after a lift-off; 3.5: between two footholds of the
/// reference's gait); see SwingStepResponse.
SwingStepResponse vslip_feet_step_response(
    const VslipFeetParams& params, const HipReference& reference, const Eigen::VectorXd& x0, double height,
    int steps = 12, double edge_steps = 3.5, double tolerance = 1e-4,
    const hybrid::SimulatorOptions& simulator = swing_step_simulator_options());

}  // namespace stride::models::slip
