#include "stride/models/slip/swing_reference.hpp"

#include <cmath>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>

namespace stride::models::slip {

namespace {
bool finite(double v) { return std::isfinite(v); }
}  // namespace

MinimumJerk::MinimumJerk(double start, double end, double duration)
    : start_(start), end_(end), duration_(duration) {
  if (!(duration > 0.0) || !finite(duration))
    throw std::invalid_argument("MinimumJerk: duration must be > 0, got " + std::to_string(duration));
  if (!finite(start) || !finite(end)) throw std::invalid_argument("MinimumJerk: end points must be finite");
}

ReferenceSample MinimumJerk::operator()(double tau) const {
  ReferenceSample r;
  if (tau < 0.0) {
    r.value = start_;
    return r;
  }
  if (tau >= duration_) {
    r.value = end_;
    return r;
  }
  const double s = tau / duration_;
  const double d = end_ - start_;
  const double s2 = s * s;
  const double s3 = s2 * s;
  r.value = start_ + d * s3 * (10.0 - 15.0 * s + 6.0 * s2);
  r.rate = d * s2 * (30.0 - 60.0 * s + 30.0 * s2) / duration_;
  r.acceleration = d * s * (60.0 - 180.0 * s + 120.0 * s2) / (duration_ * duration_);
  return r;
}

double MinimumJerk::coefficient(int i) const {
  const double d = end_ - start_;
  const double t = duration_;
  switch (i) {
    case 0:
      return start_;
    case 1:
    case 2:
      return 0.0;
    case 3:
      return 10.0 * d / (t * t * t);
    case 4:
      return -15.0 * d / (t * t * t * t);
    case 5:
      return 6.0 * d / (t * t * t * t * t);
    default:
      throw std::invalid_argument("MinimumJerk::coefficient: expected 0..5, got " + std::to_string(i));
  }
}

QuadraticRetraction::QuadraticRetraction(double start, double rest_length, double retraction, double duration)
    : end_(rest_length), duration_(duration) {
  if (!(duration > 0.0) || !finite(duration))
    throw std::invalid_argument("QuadraticRetraction: duration must be > 0, got " + std::to_string(duration));
  if (!(retraction >= 0.0) || !finite(retraction) || !finite(start) || !finite(rest_length))
    throw std::invalid_argument("QuadraticRetraction: retraction must be >= 0 and values finite");
  b0_ = start;
  b2_ = 2.0 * (start - rest_length + 2.0 * retraction) / (duration * duration);
  b1_ = (rest_length - start - b2_ * duration * duration) / duration;
}

ReferenceSample QuadraticRetraction::operator()(double tau) const {
  ReferenceSample r;
  if (tau < 0.0) {
    r.value = b0_;
    return r;
  }
  if (tau >= duration_) {
    r.value = end_;
    return r;
  }
  return polynomial(tau);
}

ReferenceSample QuadraticRetraction::polynomial(double tau) const {
  ReferenceSample r;
  r.value = b0_ + tau * (b1_ + tau * b2_);
  r.rate = b1_ + 2.0 * b2_ * tau;
  r.acceleration = 2.0 * b2_;
  return r;
}

double QuadraticRetraction::coefficient(int i) const {
  switch (i) {
    case 0:
      return b0_;
    case 1:
      return b1_;
    case 2:
      return b2_;
    default:
      throw std::invalid_argument("QuadraticRetraction::coefficient: expected 0..2, got " +
                                  std::to_string(i));
  }
}

void HipReference::validate() const {
  if (!height || !height_slope || !height_curvature || !speed || !speed_slope)
    throw std::invalid_argument("HipReference: all five functions are required");
  if (!(step_length > 0.0) || !(single_support_time > 0.0))
    throw std::invalid_argument("HipReference: step_length and single_support_time must be > 0");
}

HipReference hip_reference(const ReferenceGait& gait) {
  const auto g = std::make_shared<const ReferenceGait>(gait);
  HipReference r;
  r.height = [g](double q1) { return g->height(q1); };
  r.height_slope = [g](double q1) { return g->height_slope(q1); };
  r.height_curvature = [g](double q1) { return g->height_curvature(q1); };
  r.speed = [g](double q1) { return g->speed(q1); };
  r.speed_slope = [g](double q1) { return g->speed_slope(q1); };
  r.step_length = g->step_length();
  r.single_support_time = g->single_support_time();
  r.gait = g;
  r.validate();
  return r;
}

HipReference cosine_hip_reference(double mean_height, double height_amplitude, double mean_speed,
                                  double speed_amplitude, double step_length, double single_support_time) {
  if (!(step_length > 0.0)) throw std::invalid_argument("cosine_hip_reference: step_length must be > 0");
  const double w = 2.0 * std::numbers::pi / step_length;
  HipReference r;
  r.height = [=](double q1) { return mean_height + height_amplitude * std::cos(w * q1); };
  r.height_slope = [=](double q1) { return -height_amplitude * w * std::sin(w * q1); };
  r.height_curvature = [=](double q1) { return -height_amplitude * w * w * std::cos(w * q1); };
  r.speed = [=](double q1) { return mean_speed - speed_amplitude * std::cos(w * q1); };
  r.speed_slope = [=](double q1) { return speed_amplitude * w * std::sin(w * q1); };
  r.step_length = step_length;
  r.single_support_time = single_support_time;
  r.validate();
  return r;
}

}  // namespace stride::models::slip
