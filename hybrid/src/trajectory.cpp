#include "stride/hybrid/trajectory.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace stride::hybrid {

void StepPolynomial::evaluate(double t, VecOut x) const {
  const double dt = t - t_ref;
  const Eigen::Index degree = coefficients.cols() - 1;
  x = coefficients.col(degree);
  for (Eigen::Index k = degree - 1; k >= 0; --k) x = x * dt + coefficients.col(k);
}

Vector Segment::sample(double t) const {
  if (t < t_begin || t > t_end) {
    std::ostringstream msg;
    msg << "Segment::sample: t = " << t << " outside [" << t_begin << ", " << t_end << "]";
    throw std::invalid_argument(msg.str());
  }
  if (t == t_begin) return x_begin;
  if (t == t_end) return x_end;
  if (steps.empty()) {
    const double w = (t - t_begin) / (t_end - t_begin);
    return (1.0 - w) * x_begin + w * x_end;
  }
  auto it = std::lower_bound(steps.begin(), steps.end(), t,
                             [](const StepPolynomial& p, double value) { return p.t_end < value; });
  if (it == steps.end()) --it;
  Vector x(x_begin.size());
  it->evaluate(t, x);
  return x;
}

int HybridTrajectory::segment_at(double t) const {
  if (segments.empty() || t < t_begin() || t > t_end()) {
    std::ostringstream msg;
    msg << "HybridTrajectory: t = " << t << " outside the simulated interval";
    if (!segments.empty()) msg << " [" << t_begin() << ", " << t_end() << "]";
    throw std::invalid_argument(msg.str());
  }
  // The last segment that begins at or before t (the later one at an event time).
  auto it = std::upper_bound(segments.begin(), segments.end(), t,
                             [](double value, const Segment& s) { return value < s.t_begin; });
  return static_cast<int>(std::distance(segments.begin(), it)) - 1;
}

Vector HybridTrajectory::sample(double t) const {
  return segments[static_cast<size_t>(segment_at(t))].sample(t);
}

double HybridTrajectory::t_begin() const { return segments.empty() ? 0.0 : segments.front().t_begin; }
double HybridTrajectory::t_end() const { return segments.empty() ? 0.0 : segments.back().t_end; }

}  // namespace stride::hybrid
