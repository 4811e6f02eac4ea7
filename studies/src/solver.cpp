#include "stride/studies/solver.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace stride::studies {

void ToleranceOverride::validate(const std::string& name) const {
  auto ok = [](double v) { return std::isfinite(v) && v >= 0.0 && v < 1.0; };
  if (!ok(rtol) || !ok(atol))
    throw std::invalid_argument(name +
                                ": tolerances must lie in [0, 1) (0: the scenario's [solver]), got rtol = " +
                                std::to_string(rtol) + ", atol = " + std::to_string(atol));
}

hybrid::SimulatorOptions SolverLog::options(const std::string& purpose, const ToleranceOverride& o) {
  hybrid::SimulatorOptions s = base_;
  const bool overridden = o.rtol > 0.0;
  if (overridden) {
    s.rtol = o.rtol;
    s.atol = o.atol > 0.0 ? o.atol : 0.1 * o.rtol;
    s.atol_vector.resize(0);
  }
  const bool seen = std::any_of(uses_.begin(), uses_.end(), [&](const SolverUse& u) {
    return u.purpose == purpose && u.rtol == s.rtol && u.atol == s.atol;
  });
  if (!seen) uses_.push_back({purpose, s.rtol, s.atol, s.backend, overridden});
  return s;
}

}  // namespace stride::studies
