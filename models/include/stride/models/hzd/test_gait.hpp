#pragma once
/// \file test_gait.hpp
/// A hand-built, feasible HZD gait for a 5-link biped: a four-parameter family of symmetric
/// gaits and a small constrained solve that picks the trunk lean giving a target speed. It exists
/// so that the two HZD computations (closed form and full model) can be compared on a real gait;
/// the optimal gaits of Bauer2016 Sec. 3 are a later issue.
///
/// The family (all in Bauer2016 coordinates, s = (θ − θ⁺)/(θ⁻ − θ⁺) ∈ [0, 1]):
///   - θ⁻ = −β: at impact the virtual legs stand at ±β (a symmetric pose), θ⁺ = β by invariance;
///   - stance knee flexed by κ throughout: q3(s) = −κ;
///   - trunk leaning forward by λ_t: q5 = −λ_t, i.e. the stance hip q1(s) = θ(s) + κ/2 + λ_t;
///   - swing leg mirroring the stance leg (virtual swing angle −θ) with the swing knee flexed by
///     κ + 4b s(1 − s) (foot clearance from the bump b): q4(s) = −κ − 4b s(1 − s),
///     q2(s) = −θ(s) − q4(s)/2 + λ_t.
/// These polynomials (degree ≤ 2 in s) give α_2 … α_M exactly (Bernstein collocation); α_0, α_1
/// and θ⁺ then follow from impact invariance (Bauer2016 eqs. (41)-(42)), which bends the start of
/// the step so that it matches the post-impact velocity. Equal thigh and shank lengths make the
/// pose at θ⁻ put both feet on the ground (Bauer2016 eq. (21)); both robots have them.

#include <string>
#include <vector>

#include "stride/models/hzd/five_link_walker.hpp"

namespace stride::models::hzd {

/// The parameters of the family (angles in rad).
struct TestGaitSpec {
  double half_step_angle = 0.25;  ///< β: virtual legs at ±β at impact
  double knee_flexion = 0.25;     ///< κ: knee flexion of both legs at impact and of the stance knee
  double swing_knee_bump = 0.5;   ///< b: extra swing-knee flexion at mid-step
  double trunk_lean = 0.1;        ///< λ_t: forward trunk lean (the value the solve starts from)
  int degree = 5;                 ///< Bézier degree M ≥ 3
  /// \throws std::invalid_argument when an angle is out of (0, π/2) (b and λ_t: [0, π/2)) or M < 3.
  void validate() const;
};

/// The gait of `spec` (trunk lean as given). \throws std::invalid_argument on an invalid spec.
HzdGait make_test_gait(const multibody::FiveLinkBiped& biped, const TestGaitSpec& spec);

/// Feasibility of a gait along its HZD orbit.
struct GaitChecks {
  bool orbit_exists = false;            ///< the closed form has a stable fixed point completing the step
  double min_swing_clearance = 0;       ///< min swing-foot height over s ∈ [0.02, 0.98] [m]
  double min_normal_force = 0;          ///< min F1y over the step at L1* [N]
  double max_friction_ratio = 0;        ///< max |F1x|/F1y over the step at L1*
  double impact_impulse_ratio = 0;      ///< |F̂2x|/F̂2y at the impact
  bool liftoff = false;                 ///< the old stance foot leaves the ground (Bauer2016 eq. (22))
  double min_knee_flexion = 0;          ///< over both knees and the step [rad]; ≥ 0 means no hyperextension
  std::vector<std::string> violations;  ///< names of the failed checks (empty: feasible)
  [[nodiscard]] bool feasible() const { return violations.empty(); }
};

/// Runs the checks on n samples of the step at the closed-form fixed point L1*.
GaitChecks check_gait(const FiveLinkWalker& walker, int samples = 201);

/// Result of `design_test_gait`.
struct TestGaitDesign {
  TestGaitSpec spec;  ///< with the solved trunk lean
  HzdGait gait;
  HzdSummary summary;  ///< closed form at n_θ = 401 (trapezoidal)
  GaitChecks checks;
  int iterations = 0;  ///< speed evaluations of the TOMS 748 lean solve (after the 31-point grid)
  bool converged = false;
};

/// The small constrained solve: the trunk lean λ_t in [0, lean_max] whose HZD orbit walks at
/// `target_speed` [m/s] (the speed of the closed-form fixed point bracketed on a 31-point grid of
/// λ_t, then TOMS 748, Boost.Math toms748_solve, to 50 bits in λ_t; `converged` also needs the
/// speed within 1e-9 m/s), followed by `check_gait`. Throws nothing on an infeasible result:
/// `converged` and `checks` say what happened.
/// \throws std::invalid_argument on an invalid spec or a non-positive target speed.
TestGaitDesign design_test_gait(std::shared_ptr<const multibody::FiveLinkBiped> biped, TestGaitSpec spec,
                                double target_speed, double lean_max = 0.6, WalkerOptions options = {});

/// A robot with its shipped test gait: the parameters, the family member and the target speed.
struct RobotTestGait {
  std::string name;  ///< "bauer" or "rabbit"
  multibody::FiveLinkBipedParams params;
  TestGaitSpec spec;
  double target_speed = 0;  ///< [m/s]
};
/// Bauer2016 Table 1 robot; β = κ = 0.25 rad, b = 0.5 rad, M = 5, at 1.0 m/s (inside the
/// 0.3-2.3 m/s range of Bauer2016 Sec. 3).
RobotTestGait bauer_test_gait();
/// RABBIT (Farrell Table I, Chevallereau et al. 2003); the same family member at 0.8 m/s.
RobotTestGait rabbit_test_gait();
/// `design_test_gait` for a robot's shipped test gait.
TestGaitDesign design_test_gait(const RobotTestGait& robot, WalkerOptions options = {});

}  // namespace stride::models::hzd
