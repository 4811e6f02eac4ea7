#include "stride/analysis/continuation.hpp"

#include <cmath>
#include <stdexcept>

namespace stride::analysis {

using hybrid::Vector;

void ContinuationOptions::validate() const {
  if (steps < 1) throw std::invalid_argument("ContinuationOptions: steps must be >= 1");
  if (!std::isfinite(start) || !std::isfinite(stop) || start == stop) {
    throw std::invalid_argument("ContinuationOptions: start and stop must be finite and different");
  }
  orbit.validate();
}

std::string_view to_string(Bifurcation b) {
  switch (b) {
    case Bifurcation::kNone:
      return "none";
    case Bifurcation::kPeriodDoubling:
      return "period_doubling";
    case Bifurcation::kFold:
      return "fold";
    case Bifurcation::kNeimarkSacker:
      return "neimark_sacker";
  }
  return "unknown";
}

namespace {

int count_outside(const Eigen::VectorXcd& m) {
  int n = 0;
  for (Eigen::Index i = 0; i < m.size(); ++i) n += std::abs(m[i]) > 1.0 ? 1 : 0;
  return n;
}

/// The kind of crossing between two consecutive multiplier sets (sorted by |λ| descending):
/// the multiplier that is outside the unit circle on one side of the change tells it.
Bifurcation classify(const Eigen::VectorXcd& before, const Eigen::VectorXcd& after) {
  const int nb = count_outside(before);
  const int na = count_outside(after);
  if (nb == na) return Bifurcation::kNone;
  const Eigen::VectorXcd& outside = na > nb ? after : before;
  // The crossing multiplier: the outside one closest to the unit circle.
  std::complex<double> lambda = outside[0];
  for (Eigen::Index i = 0; i < outside.size(); ++i) {
    if (std::abs(outside[i]) > 1.0 && std::abs(outside[i]) < std::abs(lambda)) lambda = outside[i];
  }
  if (std::abs(lambda.imag()) > 1e-8 * std::abs(lambda)) return Bifurcation::kNeimarkSacker;
  return lambda.real() < 0.0 ? Bifurcation::kPeriodDoubling : Bifurcation::kFold;
}

}  // namespace

ContinuationResult continue_orbit(const SystemFamily& family, const Section& section,
                                  const PoincareOptions& poincare, const Vector& guess,
                                  const ContinuationOptions& options) {
  options.validate();
  if (!family) throw std::invalid_argument("continue_orbit: the system family is empty");
  ContinuationResult result;
  for (int k = 0; k <= options.steps; ++k) {
    const double p = options.start + (options.stop - options.start) * k / options.steps;
    PoincareMap map(family(p), section, poincare);
    std::vector<Vector> guesses;
    const auto& pts = result.points;
    if (pts.size() >= 2) guesses.push_back(2.0 * pts.back().orbit.state - pts[pts.size() - 2].orbit.state);
    guesses.push_back(pts.empty() ? guess : pts.back().orbit.state);
    ContinuationPoint point;
    point.parameter = p;
    for (const Vector& g : guesses) {
      point.orbit = find_periodic_orbit(map, g, options.orbit);
      if (point.orbit.converged) break;
    }
    if (!point.orbit.converged) {
      result.reason = "no orbit at parameter " + std::to_string(p) + ": " + point.orbit.reason;
      result.points.push_back(std::move(point));
      return result;
    }
    if (!pts.empty())
      point.bifurcation = classify(pts.back().orbit.floquet.multipliers, point.orbit.floquet.multipliers);
    result.points.push_back(std::move(point));
  }
  result.completed = true;
  return result;
}

}  // namespace stride::analysis
