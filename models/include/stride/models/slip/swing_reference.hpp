#pragma once
/// \file swing_reference.hpp
/// Reference trajectories of the swing-leg models of Visser, Stramigioli & Carloni
/// ("Bipedal locomotion using variable stiffness actuation"): the minimum-jerk swing-leg angle
/// q3*(t) of Sec. IV-C, the quadratic leg retraction q4*(t) of Sec. V-C, and the hip reference
/// (q2*(q1), q̇1*(q1)) of Proposition 1 in the form these models consume.

#include <functional>
#include <memory>

#include "stride/models/slip/reference_gait.hpp"

namespace stride::models::slip {

/// Value and first two time derivatives of a reference at one instant.
struct ReferenceSample {
  double value = 0.0;         ///< q*(τ)
  double rate = 0.0;          ///< dq*/dτ
  double acceleration = 0.0;  ///< d²q*/dτ²
};

/// The minimum-jerk swing-leg angle reference of Visser Sec. IV-C:
///   q3*(τ) = Σ_{i=0..5} a_i τ^i,  τ = t − t_lo ∈ [0, T_swing],
/// with the boundary conditions (q3*, q̇3*, q̈3*)(0) = (q3(t_lo), 0, 0) (footnote 5: the measured
/// velocity and acceleration at lift-off are *not* matched) and
/// (q3*, q̇3*, q̈3*)(T_swing) = (π − α0, 0, 0). This gives
///   q3*(τ) = q_start + (q_end − q_start)(10 s³ − 15 s⁴ + 6 s⁵),  s = τ / T_swing.
/// Choice (the paper leaves it open): outside [0, T_swing] the reference is held at its end
/// values with zero rate and acceleration (q3* = q_start for τ < 0, q_end for τ > T_swing).
class MinimumJerk {
 public:
  /// \throws std::invalid_argument unless duration > 0 and the end points are finite.
  MinimumJerk(double start, double end, double duration);
  /// q*(τ) and its derivatives; τ is the time since lift-off [s].
  [[nodiscard]] ReferenceSample operator()(double tau) const;
  /// Coefficient a_i of τ^i (i = 0..5).
  [[nodiscard]] double coefficient(int i) const;
  [[nodiscard]] double duration() const { return duration_; }

 private:
  double start_;
  double end_;
  double duration_;
};

/// The quadratic swing-leg length reference of Visser Sec. V-C:
///   q4*(τ) = b0 + b1 τ + b2 τ²,  τ = t − t_lo ∈ [0, T_swing],
/// through q4*(0) = q4(t_lo), q4*(T_swing/2) = L0 − Δ and q4*(T_swing) = L0, i.e.
///   b0 = q_start, b2 = 2 (q_start − L0 + 2Δ) / T², b1 = (L0 − q_start − b2 T²) / T.
/// Choice: for τ > T_swing the reference is held at L0 (the parabola would lengthen the leg
/// beyond its rest length); for τ < 0 at q_start.
class QuadraticRetraction {
 public:
  /// \throws std::invalid_argument unless duration > 0, retraction ≥ 0 and values are finite.
  QuadraticRetraction(double start, double rest_length, double retraction, double duration);
  [[nodiscard]] ReferenceSample operator()(double tau) const;
  /// The parabola itself at any τ (no hold), for the single-support mode whose end at T_swing is
  /// an event.
  [[nodiscard]] ReferenceSample polynomial(double tau) const;
  /// Coefficient b_i of τ^i (i = 0..2).
  [[nodiscard]] double coefficient(int i) const;
  [[nodiscard]] double duration() const { return duration_; }

 private:
  double b0_;
  double b1_;
  double b2_;
  double end_;
  double duration_;
};

/// The hip reference of Proposition 1 (Visser Sec. III-B) as the swing-leg models use it:
/// the desired hip height q2*(q1) and forward speed q̇1*(q1) as functions of the absolute
/// horizontal hip position q1, periodic with period `step_length` (one step of the reference
/// gait), with their derivatives with respect to q1, and the reference's nominal single-support
/// time (the T_swing of Sec. IV-C).
///
/// Frame convention of the swing-leg models: q1 is measured so that the nominal stance foot of
/// the single-support phase is at q1 = 0 (mod step_length). At each lift-off the models shift
/// their horizontal coordinates by −step_length, which is exact because the reference is
/// periodic, so the closed loop has bounded states and periodic orbits.
struct HipReference {
  std::function<double(double)> height;            ///< q2*(q1) [m]
  std::function<double(double)> height_slope;      ///< dq2*/dq1
  std::function<double(double)> height_curvature;  ///< d²q2*/dq1² [1/m]
  std::function<double(double)> speed;             ///< q̇1*(q1) [m/s]
  std::function<double(double)> speed_slope;       ///< dq̇1*/dq1 [1/s]
  double step_length = 0.0;                        ///< period in q1 [m]
  /// The V-SLIP reference gait these functions come from, if any (set by hip_reference()); the
  /// double-support phase then calls the V-SLIP's own Proposition 1 controller (vslip.hpp).
  std::shared_ptr<const ReferenceGait> gait;
  double single_support_time = 0.0;  ///< nominal T_swing [s]

  /// \throws std::invalid_argument when a function is missing or a length/time is not > 0.
  void validate() const;
};

/// The V-SLIP reference gait of Proposition 1 (reference_gait.hpp: Fourier series of a passive
/// SLIP gait, same frame: mid-stance over the stance foot at q1 = 0 mod D) as a HipReference;
/// T_swing = ReferenceGait::single_support_time(). The gait is copied into the functions.
HipReference hip_reference(const ReferenceGait& gait);

/// A smooth synthetic hip reference for tests and examples (not a SLIP gait):
///   q2*(q1) = mean_height + height_amplitude · cos(2π q1 / step_length),
///   q̇1*(q1) = mean_speed − speed_amplitude · cos(2π q1 / step_length),
/// i.e. highest and slowest at mid-stance (q1 = 0 over the stance foot), as a walking SLIP is.
HipReference cosine_hip_reference(double mean_height, double height_amplitude, double mean_speed,
                                  double speed_amplitude, double step_length, double single_support_time);

}  // namespace stride::models::slip
