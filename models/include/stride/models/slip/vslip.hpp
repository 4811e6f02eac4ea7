#pragma once
/// \file vslip.hpp
/// The controlled bipedal V-SLIP (Visser et al. Sec. III, eqs. (5)–(10), Proposition 1): the
/// SLIP with controllable leg stiffness k_i = k0 + u_i in port-Hamiltonian form, stabilized onto
/// a parameterized natural gait of the passive SLIP.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "stride/hybrid/hybrid_system.hpp"
#include "stride/hybrid/port_hamiltonian.hpp"
#include "stride/hybrid/simulator.hpp"
#include "stride/models/slip/reference_gait.hpp"

namespace stride::models::slip {

/// Ground height z(x) [m] at horizontal position x (piecewise constant steps are allowed).
using GroundProfile = std::function<double(double x)>;

/// Phases of the controlled V-SLIP, one mode each (in this order in the HybridSystem):
/// - kSingle "single": single support, eq. (8), u2 ≡ 0;
/// - kDoubleTouchdown "double_touchdown": double support with the leading leg in the band
///   L0 − L_e ≤ L2 < L0 (just after touchdown), eq. (9);
/// - kDouble "double": deep double support, both L_i < L0 − L_e, eq. (10);
/// - kDoubleLiftoff "double_liftoff": the trailing leg in the band L0 − L_e ≤ L1 < L0 (just
///   before lift-off), eq. (9).
/// The band boundaries are guards (not a switch inside one flow), so every flow is smooth away
/// from saturation and the saltation matrices of the variational monodromy see every switch.
enum class VslipPhase { kSingle = 0, kDoubleTouchdown = 1, kDouble = 2, kDoubleLiftoff = 3 };

/// Mode names, indexed by VslipPhase.
inline constexpr const char* kVslipModeNames[4] = {"single", "double_touchdown", "double", "double_liftoff"};

/// Options of the closed-loop model.
struct VslipOptions {
  /// Append two quadrature states [W_port; W_abs] with Ẇ_port = ⟨u|y⟩ = yᵀu and
  /// Ẇ_abs = |⟨u|y⟩| (eq. (20)), so H(t) − H(0) = W_port − W_port(0) and the cost of transport
  /// is W_abs / (m_h g Δx).
  bool audit = true;
  /// Shift q1 and the contact points by −D (the reference's step length) at every lift-off. The
  /// closed loop is invariant under that shift (the reference is D-periodic), and with it a
  /// gait advancing D per step is a fixed point of the touchdown map. Requires flat ground and
  /// audit = false (the quadratures grow without bound).
  bool wrap = false;
  /// Ground height z(x); empty: flat ground z ≡ 0. See make_vslip for how it enters.
  GroundProfile ground;
  void validate() const;
};

/// The closed-loop V-SLIP of Visser et al. Sec. III.
///
/// **State (absolute coordinates, our choice).** "single": x = (q1, q2, p1, p2, c1); the three
/// double-support modes: x = (q1, q2, p1, p2, c1, c2) with c1 the trailing and c2 the leading
/// foot; ċ = 0. With `audit`, [W_port, W_abs] follow. Foot i stands at (c_i, z(c_i)); L_i is
/// the distance hip–foot.
///
/// **Dynamics (eq. (5)).** H = |p|²/(2 m_h) + m_h g q2 + Σ ½ k0 (L0 − L_i)² (L2 ≡ L0 in single
/// support), J canonical in (q, p) and zero on c, input matrix [0; B; 0] with
/// B_i = ∂φ_i/∂q = (L0 − L_i)(q − foot_i)/L_i from φ_i = −½ (L0 − L_i)², output y = Bᵀ∂H/∂p = Bᵀq̇,
/// assembled by hybrid::PortHamiltonianFlow. (In single support B_2 = 0.)
///
/// **Controller (Proposition 1)**, with v = p/m_h, drift force F = −∂H/∂q, s = dq2*/dq1,
/// κ = d²q2*/dq1², h1 = q2*(q1) + z(c1) − q2, h2 = q̇1*(q1) − q̇1 (on uneven ground the
/// reference height is taken above the stance foot, in double support the trailing foot c1 —
/// our choice; h1 then jumps by the height difference at lift-off; z(c1) is constant within a
/// mode, so the Lie derivatives are those of flat ground):
///   L_f h1 = s v1 − v2,   L_f² h1 = κ v1² + (s F1 − F2)/m_h,   L_{g_i} L_f h1 = (s B_i1 − B_i2)/m_h,
///   L_f h2 = (dq̇1*/dq1) v1 − F1/m_h,   L_{g_i} h2 = −B_i1/m_h;
/// w = L_f² h1 + κ_d L_f h1 + κ_p h1; eq. (8) u1 = −w/L_{g1}L_f h1 in single support;
/// eq. (9) u = −A⁺ w with A = [L_{g1}L_f h1, L_{g2}L_f h1] (Moore–Penrose, Euclidean metric) in
/// the bands; eq. (10) u = −A⁻¹ [w; L_f h2 + κ_v h2] in deep double support. Then k_i = k0 + u_i
/// is saturated into [k_min, k_max] (eq. (6), Table I) — where the bound is active the
/// input–output linearization is no longer exact. (The paper's text of eq. (9) names the
/// leading leg L1; with its relabelling c2 → c1 at lift-off the leading leg is leg 2.)
///
/// **Guards.** single "touchdown": q2 − L0 sin α0 − z(q1 + L0 cos α0) falling → double_touchdown,
/// reset appends c2 = q1 + L0 cos α0 (the swing leg is held at α0; on flat ground this is eq. (1);
/// at a step up this guard jumps through zero where the foot meets the step edge, and the new
/// leg then starts compressed). double_touchdown "leading_band_exit" L2 − (L0 − L_e) falling →
/// double; "liftoff" L1 − L0 rising → single (relabelling c2 → c1). double "trailing_band"
/// L1 − (L0 − L_e) rising → double_liftoff, "leading_band" L2 − (L0 − L_e) rising →
/// double_touchdown, and "liftoff" too (a band guard that starts a segment already past zero is
/// armed for its next crossing only, so a state entering "double" inside a band leaves through
/// "liftoff"). double_liftoff "liftoff" L1 − L0 rising → single (relabel, and the wrap
/// shift), "trailing_band_exit" L1 − (L0 − L_e) falling → double. A touchdown that starts more
/// than L_e compressed (a step up) stays under eq. (9) until lift-off. Failures (terminal): "fall"
/// q2 − L0/2 falling, "backwards" p1 falling through 0 (all modes), "flight" L1 − L0 rising
/// (single), "leading_liftoff" L2 − L0 rising (all double-support modes).
/// Guard gradients and reset Jacobians are analytic (flat ground); the flow Jacobian is left to
/// differences.
/// \throws std::invalid_argument for invalid parameters or options, or a null reference.
hybrid::HybridSystem make_vslip(const SlipParams& params, std::shared_ptr<const ReferenceGait> reference,
                                const VslipOptions& options = {});

/// The names of the failure guards, for PoincareOptions::failure_guards.
std::vector<std::string> vslip_failure_guards();

/// The port-Hamiltonian flow of one phase (the mechanical state only, no audit states), with
/// the saturated controller as its input law u(t, x).
hybrid::PortHamiltonianFlow make_vslip_port_hamiltonian(const SlipParams& params,
                                                        std::shared_ptr<const ReferenceGait> reference,
                                                        VslipPhase phase, GroundProfile ground = {});

/// Everything the controller computes at one state.
struct VslipControl {
  double h1 = 0.0;                                          ///< q2* − q2 [m]
  double h2 = 0.0;                                          ///< q̇1* − q̇1 [m/s]
  double lf_h1 = 0.0;                                       ///< L_f h1 [m/s]
  double lf2_h1 = 0.0;                                      ///< L_f² h1 [m/s²]
  double lf_h2 = 0.0;                                       ///< L_f h2 [m/s²]
  Eigen::Vector2d lg_lf_h1 = Eigen::Vector2d::Zero();       ///< L_{g_i} L_f h1
  Eigen::Vector2d lg_h2 = Eigen::Vector2d::Zero();          ///< L_{g_i} h2
  Eigen::Vector2d u_unsaturated = Eigen::Vector2d::Zero();  ///< u from eqs. (8)–(10) [N/m]
  Eigen::Vector2d u = Eigen::Vector2d::Zero();              ///< after saturation [N/m]
  Eigen::Vector2d stiffness = Eigen::Vector2d::Zero();      ///< k_i = k0 + u_i [N/m]
  Eigen::Vector2d output = Eigen::Vector2d::Zero();         ///< y = Bᵀ q̇ [m²/s]
  double port_power = 0.0;                                  ///< ⟨u|y⟩ = yᵀu [W]
  int law = 8;                                              ///< 8, 9 or 10: the equation used
  bool saturated = false;                                   ///< a bound of eq. (6) was active
};

/// The controller of Proposition 1 at state x (size 5 for kSingle, 6 otherwise; audit states
/// beyond are ignored). \throws std::invalid_argument for a wrong size.
VslipControl vslip_control(const SlipParams& params, const ReferenceGait& reference, VslipPhase phase,
                           hybrid::VecRef x, const GroundProfile& ground = {});

/// H(x) [J] of the mechanical state (size 5 single, 6 double; audit states ignored when
/// `phase` says so).
double vslip_energy(const SlipParams& params, VslipPhase phase, hybrid::VecRef x,
                    const GroundProfile& ground = {});

/// The phase of a mode index of make_vslip's system.
VslipPhase vslip_phase(int mode);

/// Simulator settings used by the V-SLIP helpers (CVODE BDF, rtol 1e-10, atol 1e-11).
hybrid::SimulatorOptions vslip_simulator_options();

/// One sample of a closed-loop run.
struct VslipSample {
  double t = 0.0;
  int mode = 0;
  Vector x;  ///< full state of the mode (audit states included)
  VslipControl control;
  double energy = 0.0;  ///< H [J]
};

/// Summary of a closed-loop run of `steps` steps (touchdown to touchdown) from a single-support
/// state x0 = (q1, q2, p1, p2, c1).
struct VslipRun {
  hybrid::SimulationStatus status;
  bool completed = false;          ///< all steps were taken without a failure guard
  int steps = 0;                   ///< touchdowns reached after the start
  double time = 0.0;               ///< from the start to the last touchdown [s]
  double distance = 0.0;           ///< Δx = q1 advance over that time [m]
  double speed = 0.0;              ///< Δx / time [m/s]
  double port_work = 0.0;          ///< ∫⟨u|y⟩dt [J]
  double abs_port_work = 0.0;      ///< ∫|⟨u|y⟩|dt [J]
  double cost_of_transport = 0.0;  ///< eq. (20): ∫|⟨u|y⟩|dt / (m_h g Δx)
  double energy_start = 0.0;       ///< H at the start [J]
  double energy_end = 0.0;         ///< H at the last touchdown [J]
  /// |H_end − H_start − W_port| / max(1, |H_start|): the energy audit, 0 up to integration error.
  double audit_error = 0.0;
  std::vector<Vector> touchdown_states;  ///< x⁻ at every touchdown (mechanical part, size 5)
  std::vector<double> touchdown_times;
  /// Per step: max |h1| and max |h2| over the step (from `samples_per_step` samples).
  std::vector<double> max_h1, max_h2;
  bool saturated = false;                           ///< a stiffness bound was hit at some sample
  double min_stiffness = 0.0, max_stiffness = 0.0;  ///< over the samples [N/m]
  std::vector<VslipSample> samples;                 ///< when requested
  hybrid::HybridTrajectory trajectory;
};

/// Runs the audited closed loop for `steps` steps from x0 (single support, size 5; a state on
/// the touchdown surface with q2 falling, such as ReferenceGait::touchdown_state(), starts with
/// that touchdown, which is not counted) with
/// `options.ground`, and evaluates h1, h2, u, k at `samples_per_step` uniform times per step.
/// \throws std::invalid_argument for a wrong size of x0.
VslipRun simulate_vslip(const SlipParams& params, std::shared_ptr<const ReferenceGait> reference,
                        const Vector& x0, int steps, const VslipOptions& options = {},
                        int samples_per_step = 200, bool keep_samples = false,
                        const hybrid::SimulatorOptions& simulator = vslip_simulator_options());

/// A single step in the ground: z(x) = 0 for x < edge, z(x) = height for x >= edge (height > 0:
/// step up, < 0: step down).
GroundProfile ground_step(double edge, double height);

/// Response of the closed loop to a single step in the ground.
struct VslipStepResponse {
  double height = 0.0;        ///< step height [m]
  bool survived = false;      ///< all steps taken without a failure guard
  std::string failure;        ///< the failure's message otherwise
  int disturbed_step = -1;    ///< index of the first step whose max |h1| exceeds the tolerance
  int steps_to_recover = -1;  ///< steps after it until max |h1| < tolerance again (−1: never)
  double tolerance = 1e-5;    ///< on max |h1| per step [m]
  VslipRun run;
};

/// Walks `steps` steps from the reference's touchdown over ground_step(edge, height), with the
/// edge `edge_steps` step lengths ahead of the start (3.5: between two footholds of the
/// reference), and reports whether and how fast h1 recovers.
VslipStepResponse vslip_step_response(const SlipParams& params,
                                      std::shared_ptr<const ReferenceGait> reference, double height,
                                      int steps = 12, double edge_steps = 3.5, double tolerance = 1e-5,
                                      const hybrid::SimulatorOptions& simulator = vslip_simulator_options());

}  // namespace stride::models::slip
