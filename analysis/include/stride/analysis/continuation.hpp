#pragma once
/// \file continuation.hpp
/// Natural-parameter continuation of a periodic orbit in one parameter, with the Floquet
/// multipliers of every orbit and the points where one leaves the unit circle.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "stride/analysis/periodic_orbit.hpp"

namespace stride::analysis {

/// Builds the system at parameter value p (e.g. a model factory with one parameter varied).
using SystemFamily = std::function<std::shared_ptr<const hybrid::HybridSystem>(double p)>;

/// Settings of `continue_orbit`.
struct ContinuationOptions {
  double start = 0.0;  ///< first parameter value
  double stop = 1.0;   ///< last parameter value
  int steps = 10;      ///< number of intervals: steps + 1 orbits
  OrbitOptions orbit;  ///< Newton settings at every point
  void validate() const;
};

/// What happens to the multipliers between two consecutive orbits.
enum class Bifurcation {
  kNone,
  kPeriodDoubling,  ///< a real multiplier crosses −1
  kFold,            ///< a real multiplier crosses +1
  kNeimarkSacker,   ///< a complex pair crosses the unit circle
};
std::string_view to_string(Bifurcation b);

/// One continuation step.
struct ContinuationPoint {
  double parameter = 0.0;
  PeriodicOrbit orbit;
  /// Set on the point where a multiplier has left (or re-entered) the unit circle since the
  /// previous point.
  Bifurcation bifurcation = Bifurcation::kNone;
};

struct ContinuationResult {
  std::vector<ContinuationPoint> points;
  bool completed = false;  ///< every step converged
  std::string reason;      ///< why it stopped early, if it did
};

/// Natural-parameter continuation: at each value the previous orbit (linearly extrapolated
/// from the two before it) is the Newton guess. Stops at the first point that does not converge.
ContinuationResult continue_orbit(const SystemFamily& family, const Section& section,
                                  const PoincareOptions& poincare, const hybrid::Vector& guess,
                                  const ContinuationOptions& options);

}  // namespace stride::analysis
