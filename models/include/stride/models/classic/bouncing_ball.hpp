#pragma once
/// \file bouncing_ball.hpp
/// A ball falling under gravity onto a rigid floor with a coefficient of restitution.

#include "stride/hybrid/hybrid_system.hpp"
#include "stride/models/parameters.hpp"

namespace stride::models {

/// Parameters of the bouncing ball (SI units).
struct BouncingBallParams {
  double gravity = 9.81;     ///< g [m/s²]
  double restitution = 0.8;  ///< e ∈ [0, 1]: rebound speed / impact speed
  double height = 1.0;       ///< initial height [m]
  double velocity = 0.0;     ///< initial vertical velocity [m/s] (up positive)
  /// bouncing_ball_schema().check(*this). \throws std::invalid_argument on non-physical values.
  void validate() const;
};

/// The fields of BouncingBallParams: gravity (> 0), restitution ([0, 1]), height (>= 0), velocity.
const ParameterSchema<BouncingBallParams>& bouncing_ball_schema();

/// The ball's mode and its guard.
inline constexpr const char* kBallFlightMode = "flight";
inline constexpr const char* kBallImpactGuard = "impact";

/// One mode "flight", state (height, velocity), ẋ = (v, −g); guard "impact": height falling
/// through 0, reset v⁺ = −e v⁻ (height kept). Analytic gradient and reset Jacobian given.
hybrid::HybridSystem make_bouncing_ball(const BouncingBallParams& params);

/// Initial state (height, velocity).
hybrid::Vector bouncing_ball_initial_state(const BouncingBallParams& params);

/// Analytic time of the k-th impact (k ≥ 1): with v1 the first impact speed,
/// t1 = (v0 + v1)/g and t_k = t1 + (2 v1/g) Σ_{j=1}^{k−1} e^j.
double bouncing_ball_impact_time(const BouncingBallParams& params, int k);

/// Analytic accumulation (Zeno) time t∞ = t1 + (2 v1/g) e/(1 − e), for e < 1.
double bouncing_ball_zeno_time(const BouncingBallParams& params);

}  // namespace stride::models
