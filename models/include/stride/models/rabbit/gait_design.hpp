#pragma once
/// \file gait_design.hpp
/// Farrell's reference motion from the 15 optimization parameters (Sec. V-A): the final
/// double-support configuration q_f from (x_P − x_A, x_hf, z_hf, q_5f) by two-link inverse
/// kinematics, the initial configuration q_i = E q_f (eq. (30)), the initial velocity
/// dq_i/ds = α E Δ(q_f) dq_f/ds (eq. (12)), and the fourth-degree polynomials (eq. (29)) through
/// q_i, q_int (s = 0.5), q_f with the end slopes dq_i/ds, dq_f/ds.
///
/// Everything is templated on the scalar S (double, or a forward-AD scalar such as
/// `GaitAutoDiff`), so the optimizer (gait_problem.hpp) differentiates through acos/atan2 and the
/// impact map exactly. Also: a hand-built walking seed (`seed_parameters`).
#include <Eigen/Core>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <unsupported/Eigen/AutoDiff>
#include <utility>
#include <vector>

#include "stride/hybrid/autodiff.hpp"
#include "stride/models/rabbit/rabbit_model.hpp"
#include "stride/models/rabbit/reference_motion.hpp"

namespace stride::models::rabbit {

/// Parameters of Case 3 (Farrell Sec. VI-C): p = [15 gait parameters, K, q0] (17 entries).
namespace gait_index {
inline constexpr int kStiffness = 15;  ///< K [N m/rad] (Case 3 only)
inline constexpr int kOffset = 16;     ///< q0 [rad] (Case 3 only)
}  // namespace gait_index
/// The largest parameter vector (Case 3).
inline constexpr int kMaxGaitParameters = 17;

/// Forward-AD scalar of the gait optimization: Eigen's AutoDiffScalar with a FIXED 17-vector of
/// derivatives (no heap per operation; the size-0 defect of the dynamic version does not apply,
/// see models/src/bauer/gait_step.cpp). Problems with 15 parameters leave the last two zero.
using GaitAutoDiff = Eigen::AutoDiffScalar<Eigen::Matrix<double, kMaxGaitParameters, 1>>;

namespace detail {
/// Hip-to-ankle two-link chain (femur L_f, tibia L_t) with the knee FORWARD of the hip-ankle line:
/// the absolute directions (clockwise from the upward vertical, a direction ψ is (sin ψ, cos ψ))
/// of the femur (hip → knee) and of the tibia (knee → ankle), for the ankle at (dx, dz) from the
/// hip (dz < 0). Law of cosines: the femur turns back (ψ decreases) by β and the tibia forward by
/// γ from the hip-ankle line, so the knee flexion ψ_t − ψ_f = β + γ ≥ 0. With `clamp`, an
/// unreachable ankle (r > L_f + L_t) is computed with the cosines clamped to ±1 (a straight
/// leg, for the optimizer's finite values); otherwise it throws std::invalid_argument.
template <class S>
std::pair<S, S> leg_angles(const S& dx, const S& dz, double femur, double tibia, bool clamp) {
  using std::acos;
  using std::atan2;
  using std::sqrt;
  const S r2 = dx * dx + dz * dz;
  const S r = sqrt(r2);
  const double rv = hybrid::value_of(r);
  if (!clamp && (rv > femur + tibia || rv < std::abs(femur - tibia) || !std::isfinite(rv)))
    throw std::invalid_argument("leg_angles: expected a hip-ankle distance in [" +
                                std::to_string(std::abs(femur - tibia)) + ", " +
                                std::to_string(femur + tibia) + "] m, got " + std::to_string(rv));
  // The direction of hip → ankle, ψ_line = π + atan2(−dx, −dz) (continuous around a leg
  // pointing down, where ψ = π).
  const S line = atan2(-dx, -dz) + std::numbers::pi;
  S cb = (r2 + (femur * femur - tibia * tibia)) / (r * (2.0 * femur));
  S cg = (r2 + (tibia * tibia - femur * femur)) / (r * (2.0 * tibia));
  const double lim = 1.0 - 1e-12;
  if (hybrid::value_of(cb) > lim) cb = r * 0.0 + lim;
  if (hybrid::value_of(cb) < -lim) cb = r * 0.0 - lim;
  if (hybrid::value_of(cg) > lim) cg = r * 0.0 + lim;
  if (hybrid::value_of(cg) < -lim) cg = r * 0.0 - lim;
  const S beta = acos(cb);
  const S gamma = acos(cg);
  return {line - beta, line + gamma};
}
}  // namespace detail

/// The double-support configuration with the stance ankle A at the origin, the swing ankle P at
/// (step, 0), the hip at (x_h, z_h) and the torso at q5 (Farrell Sec. V-A, Fig. 1); knees forward
/// of the hip-ankle lines (q2, q4 ≥ 0). q1 = ψ_femur − q5, q2 = ψ_tibia − ψ_femur (the same for
/// the swing leg), lengths from the model. \throws std::invalid_argument when an ankle is out of
/// reach (hip farther than femur + tibia = 0.8 m from it), unless `clamp` (see detail::leg_angles).
template <class S>
VectorS<S> final_configuration(const RabbitModel& model, const S& step, const S& x_h, const S& z_h,
                               const S& q5, bool clamp = false) {
  const double lf = model.thigh_length(), lt = model.shank_length();
  const auto [fs, ts] = detail::leg_angles<S>(-x_h, -z_h, lf, lt, clamp);
  const auto [fw, tw] = detail::leg_angles<S>(step - x_h, -z_h, lf, lt, clamp);
  VectorS<S> q(5);
  q << fs - q5, ts - fs, fw - q5, tw - fw, q5;
  return q;
}

/// The 5 × 5 matrix M with [q(0); q(0.5); q(1); q'(0); q'(1)] = M [a_0 … a_4] for one
/// fourth-degree polynomial (eq. (29)); its inverse gives the coefficients.
Eigen::Matrix<double, 5, 5> interpolation_matrix();
/// M⁻¹ (computed once).
const Eigen::Matrix<double, 5, 5>& interpolation_inverse();

/// The polynomials through q(0) = q_i, q(0.5) = q_int, q(1) = q_f, q'(0) = v_i, q'(1) = v_f.
template <class S>
PolynomialReference<S> interpolate_reference(const VectorS<S>& qi, const VectorS<S>& qint,
                                             const VectorS<S>& qf, const VectorS<S>& vi,
                                             const VectorS<S>& vf) {
  const Eigen::Matrix<double, 5, 5>& inv = interpolation_inverse();
  PolynomialReference<S> ref;
  for (int j = 0; j < 5; ++j) {
    const S b[5] = {qi[j], qint[j], qf[j], vi[j], vf[j]};
    for (int k = 0; k < 5; ++k) {
      S acc = b[0] * inv(k, 0);
      for (int m = 1; m < 5; ++m) acc += b[m] * inv(k, m);
      ref.a(j, k) = acc;
    }
  }
  return ref;
}

/// The reference q^d(s) of the parameter vector p (layout gait_index::*, at least 15 entries; a
/// 16th/17th entry (K, q0) is ignored here): q_f = final_configuration(…), q_i = E q_f (eq. (30)),
/// dq_i/ds = α E Δ(q_f) dq_f/ds (eq. (12), `RabbitModel::impact_velocity_map`), then
/// `interpolate_reference`. \throws std::invalid_argument on a p with fewer than 15 entries or an
/// unreachable final configuration (unless `clamp`).
template <class S>
PolynomialReference<S> reference_from_parameters(const RabbitModel& model, const VectorS<S>& p,
                                                 bool clamp = false) {
  if (p.size() < kNumGaitParameters)
    throw std::invalid_argument("reference_from_parameters: expected at least 15 parameters, got " +
                                std::to_string(p.size()));
  using namespace gait_index;
  const VectorS<S> qf = final_configuration<S>(model, p[kStepLength], p[kHipX], p[kHipZ], p[kTorso], clamp);
  const VectorS<S> qi = RabbitModel::swap_matrix().template cast<S>() * qf;
  const VectorS<S> vf = p.segment(kFinalVelocity, 5);
  const VectorS<S> vi = (model.impact_velocity_map<S>(qf) * vf) * p[kAlpha];
  const VectorS<S> qint = p.segment(kIntermediate, 5);
  return interpolate_reference<S>(qi, qint, qf, vi, vf);
}

/// Both ankles of a configuration relative to the stance ankle A and the hip: the swing ankle
/// from `final_configuration` inverted, for building q_int: the configuration with the hip at
/// (x_h, z_h) from A, the swing ankle at (x_s, z_s) from A and the torso at q5 (knees forward).
/// \throws std::invalid_argument if an ankle is out of reach.
Vec5 configuration_from_points(const RabbitModel& model, double x_h, double z_h, double x_s, double z_s,
                               double q5);

/// A hand-built walking posture (see seed_parameters(const RabbitModel&, const GaitSeedSpec&)).
struct GaitSeedSpec {
  double step = 0.5;            ///< x_P − x_A [m]
  double hip_height = 0.72;     ///< z_hf [m]; the hip is midway between the ankles at impact
  double torso = 0.1;           ///< q_5f = q5 at mid-step [rad]
  double mid_rise = 0.04;       ///< the hip at mid-step is this much higher than at impact [m]
  double mid_clearance = 0.06;  ///< swing ankle height under the hip at mid-step [m]
  /// \throws std::invalid_argument if a leg cannot reach (hip_height + mid_rise ≥ 0.8 m, or
  ///   sqrt((step/2)² + hip_height²) > 0.8 m) or a value is non-positive (torso: any finite).
  void validate() const;
};

/// The seed of `spec`: impact configuration q_f = final_configuration(step, step/2, hip_height,
/// torso); mid-step q_int with the hip over the stance ankle at hip_height + mid_rise and the
/// swing ankle under it at mid_clearance (configuration_from_points); dq_f/ds the end slope of the
/// quadratic through q_i, q_int, q_f (q_i − 4 q_int + 3 q_f); α the least-squares fit of
/// α E Δ(q_f) dq_f/ds to that quadratic's start slope (−3 q_i + 4 q_int − q_f), clamped to
/// [0.5, 2], so that eq. (12) bends the start of the step as little as possible.
Eigen::VectorXd seed_parameters(const RabbitModel& model, const GaitSeedSpec& spec);

/// The default seed for `speed` [m/s]: GaitSeedSpec with step = clamp(0.3 + 0.16 v, 0.25, 0.6) m
/// (about human step lengths for a 0.8 m leg; 0.5 m at 1.25 m/s), z_hf = 0.72 m, a 0.1 rad torso
/// lean (inside 0-15°, Sec. V-B). An EXISTING gait (I(s) > 0, ζ*(0) > max V) of RABBIT without
/// spring, a start for the optimizer (its speed is near, not at, `speed`: 0.66 m/s for 1.25).
/// \throws std::invalid_argument on a non-positive or non-finite speed.
Eigen::VectorXd seed_parameters(const RabbitModel& model, double speed = 1.25);

/// A small family of seeds around the default for multi-start optimization: step ∈ {0.4, 0.5,
/// 0.6} m × z_hf ∈ {0.65, 0.72} m × torso ∈ {0.05, 0.2} rad (12 seeds; not all need to exist).
std::vector<Eigen::VectorXd> seed_family(const RabbitModel& model);

}  // namespace stride::models::rabbit
