#include "stride/studies/stability.hpp"

#include <exception>

#include "stride/studies/text.hpp"

namespace stride::studies {

StabilityResult analyse_stability(std::shared_ptr<const hybrid::HybridSystem> system,
                                  const analysis::Section& section, const hybrid::Vector& guess,
                                  const StabilityOptions& options) {
  StabilityResult r;
  analysis::OrbitOptions orbit_options = options.orbit;
  orbit_options.both_methods = true;
  {
    analysis::PoincareMap map(system, section, options.poincare);
    try {
      r.orbit = analysis::find_periodic_orbit(map, guess, orbit_options);
    } catch (const std::invalid_argument&) {
      throw;
    } catch (const std::exception& e) {
      r.error = "periodic-orbit search failed: " + one_line(e.what());
      return r;
    }
  }
  if (!r.orbit.converged) {
    r.error = "no periodic orbit: " + one_line(r.orbit.reason);
    return r;
  }
  const bool variational_first = orbit_options.jacobian == analysis::JacobianMethod::kVariational;
  r.monodromy_variational = variational_first ? r.orbit.monodromy : r.orbit.monodromy_other;
  r.monodromy_finite_differences = variational_first ? r.orbit.monodromy_other : r.orbit.monodromy;
  if (r.monodromy_variational.size() > 0)
    r.floquet_variational = analysis::floquet_analysis(r.monodromy_variational);
  if (r.monodromy_finite_differences.size() > 0)
    r.floquet_finite_differences = analysis::floquet_analysis(r.monodromy_finite_differences);

  if (!options.basin) return r;
  try {
    auto factory = analysis::make_map_factory(system, section, options.poincare);
    r.basin = analysis::basin_of_attraction(factory, r.orbit, *options.basin);
  } catch (const std::invalid_argument&) {
    throw;
  } catch (const std::exception& e) {  // checkpoint problems
    r.basin.reset();
    r.basin_error = one_line(e.what());
  }
  return r;
}

}  // namespace stride::studies
