#pragma once
/// \file reference_gait.hpp
/// The parameterized reference gait (q2*(q1), q̇1*(q1)) of the V-SLIP controllers, built from a
/// natural gait of the passive SLIP as finite Fourier series in q1 (Visser et al. Sec. III-B,
/// footnote 1).

#include "stride/models/slip/passive_slip.hpp"

namespace stride::models::slip {

/// Value and first two derivatives of a FourierSeries at one x (FourierSeries::evaluate).
struct FourierSample {
  double value = 0.0;              ///< s(x)
  double derivative = 0.0;         ///< ds/dx
  double second_derivative = 0.0;  ///< d²s/dx²
};

/// A finite Fourier series of period P in x:
/// s(x) = mean + Σ_{k=1}^{N} (cos_k cos(k ω x) + sin_k sin(k ω x)), ω = 2π / P.
struct FourierSeries {
  double period = 1.0;  ///< P
  double mean = 0.0;    ///< a0
  Vector cos_coeffs;    ///< a_k, k = 1..N
  Vector sin_coeffs;    ///< b_k, k = 1..N (same length as cos_coeffs)

  [[nodiscard]] int harmonics() const { return static_cast<int>(cos_coeffs.size()); }
  [[nodiscard]] double value(double x) const;
  [[nodiscard]] double derivative(double x) const;         ///< ds/dx
  [[nodiscard]] double second_derivative(double x) const;  ///< d²s/dx²
  /// s, ds/dx and d²s/dx² in one pass over the harmonics. All four evaluators take one
  /// sin/cos of ωx and get cos(kωx), sin(kωx) by the angle-addition recurrence
  /// cos((k+1)θ) = cos kθ cos θ − sin kθ sin θ, sin((k+1)θ) = sin kθ cos θ + cos kθ sin θ
  /// (error growth ~k·ε: below 1e-14 relative for the 16 harmonics of the reference gait).
  [[nodiscard]] FourierSample evaluate(double x) const;
  /// \throws std::invalid_argument when the period is not positive or the coefficient vectors
  ///   differ in length ("expected n, got m").
  void validate() const;
  /// Least-squares fit of N harmonics to samples (x_i, s_i) (Householder QR of the 2N + 1
  /// column design matrix). \throws std::invalid_argument for mismatched sizes or fewer samples
  /// than unknowns.
  static FourierSeries fit(double period, int harmonics, const Vector& x, const Vector& s);
};

/// q2*, dq2*/dq1, d²q2*/dq1², q̇1* and dq̇1*/dq1 of a ReferenceGait at one q1
/// (ReferenceGait::sample).
struct ReferenceGaitSample {
  double height = 0.0;            ///< q2*(q1) [m]
  double height_slope = 0.0;      ///< dq2*/dq1
  double height_curvature = 0.0;  ///< d²q2*/dq1² [1/m]
  double speed = 0.0;             ///< q̇1*(q1) [m/s]
  double speed_slope = 0.0;       ///< dq̇1*/dq1 [1/s]
};

/// Scalars of the passive gait a reference was built from (units SI).
struct ReferenceGaitInfo {
  double step_length = 0.0;          ///< D [m], the period in q1
  double phase_origin = 0.0;         ///< q1 at the reference's touchdown [m]
  double step_time = 0.0;            ///< T [s]
  double single_support_time = 0.0;  ///< T_swing of the passive gait [s]
  double energy = 0.0;               ///< H of the passive gait [J]
  /// State at touchdown (x⁻) in absolute coordinates, V-SLIP single-support layout
  /// (q1, q2, p1, p2, c1): stance foot c1 = 0, so q1 = phase_origin.
  Vector touchdown_state;
  /// State at mid-stance, (0, y, p1, 0, 0) in the same layout.
  Vector midstance_state;
  double height_fit_rms = 0.0;  ///< RMS of q2* − q2 over the fitted samples [m]
  double height_fit_max = 0.0;  ///< max |q2* − q2| [m]
  double speed_fit_rms = 0.0;   ///< RMS of q̇1* − q̇1 [m/s]
  double speed_fit_max = 0.0;   ///< max |q̇1* − q̇1| [m/s]
};

/// The reference (q2*(q1), q̇1*(q1)) of Proposition 1: smooth D-periodic functions of the
/// absolute hip position q1, q2*(q1 + D) = q2*(q1). Frame: the reference's mid-stance is at
/// q1 = 0 + kD with the stance foot at c1 = kD; touchdowns are at q1 = phase_origin + kD.
/// (Exact parameterization is impossible, q(t) being C² only; footnote 1 — hence the fit.)
class ReferenceGait {
 public:
  /// From given series (their periods must equal info.step_length).
  /// \throws std::invalid_argument for invalid series or mismatched periods.
  ReferenceGait(FourierSeries height, FourierSeries speed, ReferenceGaitInfo info);

  [[nodiscard]] double step_length() const { return info_.step_length; }      ///< D [m]
  [[nodiscard]] double phase_origin() const { return info_.phase_origin; }    ///< q1 of touchdown [m]
  [[nodiscard]] double height(double q1) const { return height_.value(q1); }  ///< q2*(q1) [m]
  [[nodiscard]] double height_slope(double q1) const { return height_.derivative(q1); }  ///< dq2*/dq1
  [[nodiscard]] double height_curvature(double q1) const {
    return height_.second_derivative(q1);
  }                                                                                    ///< d²q2*/dq1² [1/m]
  [[nodiscard]] double speed(double q1) const { return speed_.value(q1); }             ///< q̇1*(q1) [m/s]
  [[nodiscard]] double speed_slope(double q1) const { return speed_.derivative(q1); }  ///< dq̇1*/dq1 [1/s]
  [[nodiscard]] double single_support_time() const { return info_.single_support_time; }      ///< [s]
  [[nodiscard]] double step_time() const { return info_.step_time; }                          ///< [s]
  [[nodiscard]] double average_speed() const { return info_.step_length / info_.step_time; }  ///< D/T
  [[nodiscard]] double energy() const { return info_.energy; }                                ///< [J]
  /// The passive gait's touchdown state (q1, q2, p1, p2, c1), c1 = 0 (see ReferenceGaitInfo).
  [[nodiscard]] const Vector& touchdown_state() const { return info_.touchdown_state; }
  /// The passive gait's mid-stance state (0, y, p1, 0, 0).
  [[nodiscard]] const Vector& midstance_state() const { return info_.midstance_state; }
  /// All five reference quantities at q1 in one pass: the two series share the period D, so one
  /// sin/cos of 2π q1 / D and one angle-addition recurrence serve both (the Proposition 1 and 2
  /// controllers need all of them at every right-hand-side evaluation).
  [[nodiscard]] ReferenceGaitSample sample(double q1) const;
  [[nodiscard]] const FourierSeries& height_series() const { return height_; }
  [[nodiscard]] const FourierSeries& speed_series() const { return speed_; }
  [[nodiscard]] const ReferenceGaitInfo& info() const { return info_; }

 private:
  FourierSeries height_;
  FourierSeries speed_;
  ReferenceGaitInfo info_;
};

/// How the reference is chosen and fitted.
struct ReferenceGaitOptions {
  /// Target average speed [m/s] of the passive gait (Visser et al. Sec. VI: the V-SLIP walks at
  /// 1.18 m/s). Ignored when `energy` > 0.
  double target_speed = 1.18;
  double energy = 0.0;     ///< if > 0: use the gait at this energy [J] instead
  double energy_lo = 0.0;  ///< bracket on E for the target speed (TOMS 748); 0: built-in defaults
  double energy_hi = 0.0;
  int harmonics = 16;        ///< N of the Fourier series
  int samples = 4000;        ///< dense samples of one period (uniform in time)
  GaitSearchOptions search;  ///< the passive-gait search
  void validate() const;
};

/// Fits the reference to one period of a found passive gait (from its mid-stance state): the
/// orbit is simulated from mid-stance to mid-stance with dense output, sampled at `samples`
/// uniform times, and q2(q1), p1(q1)/m_h are fitted by least squares.
/// \throws std::invalid_argument if `gait.found` is false; std::runtime_error if the
///   re-simulation does not reproduce a step.
ReferenceGait make_reference_gait(const SlipParams& params, const PassiveGait& gait, int harmonics = 16,
                                  int samples = 4000);

/// The reference built from the passive gait chosen by `options` (by default the gait of the
/// main family with average speed 1.18 m/s). \throws std::runtime_error if no such gait exists.
ReferenceGait make_reference_gait(const SlipParams& params, const ReferenceGaitOptions& options = {});

}  // namespace stride::models::slip
