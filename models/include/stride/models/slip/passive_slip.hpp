#pragma once
/// \file passive_slip.hpp
/// The passive bipedal SLIP walker (Geyer, Seyfarth & Blickhan 2006; Visser et al. Sec. II,
/// eqs. (1)–(4)) as a Stride hybrid system, and its natural symmetric walking gaits.

#include <string>
#include <vector>

#include "stride/hybrid/hybrid_system.hpp"
#include "stride/hybrid/simulator.hpp"
#include "stride/models/slip/names.hpp"
#include "stride/models/slip/slip_params.hpp"

namespace stride::models::slip {

using hybrid::Matrix;
using hybrid::Vector;

/// The bipedal SLIP of Visser et al. Sec. II: a point mass m_h at the hip q = (q1, q2) on two
/// massless springs (k0, L0), Hamiltonian H = |p|²/(2 m_h) + m_h g q2 + Σ ½ k0 (L0 − L_i)²
/// (eq. (4)), L_i = |q − (c_i, 0)|; in single support the swing leg is absent (L2 ≡ L0).
///
/// **Coordinates (our choice).** The model is invariant under horizontal translation, so the
/// state is written relative to the stance foot, which makes gaits fixed points of a return map:
/// - mode "single", x = (ξ, q2, p1, p2), ξ = q1 − c1 (hip ahead of the stance foot);
/// - mode "double", x = (ξ, q2, p1, p2, d), ξ = q1 − c1 with c1 the trailing foot, and
///   d = c2 − c1 the foot spacing (the step length of this step), ḋ = 0.
/// The absolute hip position is q1 = c1 + ξ, where c1 advances by d at every lift-off.
///
/// **Guards.**
/// - single "touchdown": q2 − L0 sin α0 falling (eq. (1)) → double, reset appends
///   d = ξ + L0 cos α0 (c2 = q1 + L0 cos α0). An exit from the previous double support below
///   L0 sin α0 with q2 still falling never touches down (the leg is placed at α0 only).
/// - double "liftoff": L1 − L0 rising (eq. (2), trailing leg) → single with the relabelling
///   c2 → c1, i.e. ξ⁺ = ξ − d.
/// - failures (terminal, no reset): "fall" q2 − L0/2 falling (both modes), "backwards" p1
///   falling through 0 (both modes: the walker stops and turns back), and in double support
///   "leading_liftoff" L2 − L0 rising (the leading leg leaves the ground first, a hop back), and
///   in single support "flight" L1 − L0 rising (the stance leg reaches its rest length: a
///   running flight phase, not walking).
/// Every guard has its analytic gradient and every reset its Jacobian; the flows have their
/// analytic Jacobians, so saltation matrices need no differences.
hybrid::HybridSystem make_passive_slip(const SlipParams& params);

/// The names of the failure guards ("fall", "backwards", "leading_liftoff", "flight"), for
/// `PoincareOptions::failure_guards`.
std::vector<std::string> passive_slip_failure_guards();

/// H(x) [J] of eq. (4) for a state of either mode (size 4: single, size 5: double).
/// \throws std::invalid_argument for another size.
double passive_slip_energy(const SlipParams& params, hybrid::VecRef x);

/// The same system with two more guards: in "single" "midstance", ξ rising through 0 (the hip
/// above the stance foot), terminal; in "double" "mid_double", 2ξ − d rising (the hip above the
/// midpoint of the feet), a pass-through observation. Used by the symmetric-gait search below.
hybrid::HybridSystem make_passive_slip_with_midstance(const SlipParams& params);

/// A natural symmetric walking gait of the passive SLIP at energy E.
///
/// The SLIP is reversible: R(ξ, q2, p1, p2) = (−ξ, q2, p1, −p2) with t → −t (mirrored about the
/// stance foot, or about the midpoint of the feet in double support). A symmetric period-one
/// gait crosses the fixed set of R twice per step: at mid-stance (ξ = 0, p2 = 0) and at mid
/// double support (ξ = d/2, p2 = 0). At given E the mid-stance state is (0, y, p1(y, E), 0) with
/// p1 = sqrt(2 m_h (E − m_h g y − ½ k0 (L0 − y)²)), so a gait is a root of the one-dimensional
/// shooting function F(y) = p2 at mid double support (a pass-through guard 2ξ − d = 0); F is
/// scanned on a grid of y and refined by TOMS 748 (Boost.Math). (Requiring p2 = 0 at the next
/// mid-stance instead would also admit period-two orbits.)
struct PassiveGait {
  bool found = false;
  std::string message;
  double energy = 0.0;               ///< E [J]
  double midstance_height = 0.0;     ///< y = q2 at mid-stance [m]
  Vector midstance_state;            ///< single-support state (0, y, p1, 0)
  Vector touchdown_state;            ///< single-support state (ξ, q2, p1, p2) at touchdown (x⁻)
  Vector liftoff_state;              ///< double-support state at lift-off (x⁻)
  double step_length = 0.0;          ///< D = d [m], foot spacing = hip advance per step
  double step_time = 0.0;            ///< T from mid-stance to mid-stance [s]
  double speed = 0.0;                ///< D / T [m/s]
  double single_support_time = 0.0;  ///< lift-off to touchdown [s]
  double double_support_time = 0.0;  ///< touchdown to lift-off [s]
  double shooting_residual = 0.0;    ///< |p2| at mid double support [kg m/s]
  double return_height_error = 0.0;  ///< |y_return − y| [m] (0 on an exact symmetric orbit)
};

/// Settings of the symmetric-gait search.
struct GaitSearchOptions {
  hybrid::SimulatorOptions simulator = default_simulator();
  int scan_points = 60;             ///< grid of y on (L0 sin α0, y_max)
  double height_tolerance = 1e-13;  ///< final bracket width of the TOMS 748 solve on y [m]
  double max_time = 10.0;           ///< simulated time per step at most [s]
  /// CVODE BDF, rtol 1e-11, atol 1e-12: tight enough for orbits to 1e-10.
  static hybrid::SimulatorOptions default_simulator();
  void validate() const;
};

/// All symmetric gaits at energy E (one per sign change of F on the scan grid), ordered by
/// mid-stance height. Empty when there is none.
std::vector<PassiveGait> passive_gaits_at_energy(const SlipParams& params, double energy,
                                                 const GaitSearchOptions& options = {});

/// Shoots one step from a mid-stance state (0, y, p1, 0) of the passive SLIP and fills the gait
/// record (times, step length, return residual). `found` is false if it fell before the next
/// mid-stance.
PassiveGait passive_step_from_midstance(const SlipParams& params, double height, double energy,
                                        const GaitSearchOptions& options = {});

/// The symmetric gait at energy E of the "main" walking family: the highest mid-stance root of F
/// (the hip at its highest at mid-stance, the human-like gait with an M-shaped force).
/// `found` is false when no gait exists at E.
PassiveGait find_passive_gait(const SlipParams& params, double energy, const GaitSearchOptions& options = {});

/// The gait of that family whose average speed D/T equals `speed` [m/s], by TOMS 748 (Alefeld,
/// Potra & Shi 1995; Boost.Math toms748_solve) on E in the bracket [energy_lo, energy_hi] to 50
/// bits: the evaluated gait closest in speed. Both ends must hold gaits whose speeds bracket
/// `speed`. `found` is false (with a message) if an end has no gait, the speed is not bracketed,
/// an energy inside has no gait, or the solve does not reach the speed to 1e-9 m/s within its
/// 40 evaluations.
PassiveGait find_passive_gait_at_speed(const SlipParams& params, double speed, double energy_lo,
                                       double energy_hi, const GaitSearchOptions& options = {});

}  // namespace stride::models::slip
