#pragma once
/// \file stability.hpp
/// The stability pipeline every scenario with an [analysis] table gets in `stride report`: the
/// periodic orbit on a Poincaré section (damped Newton), its monodromy by both methods
/// (variational equations with saltation matrices, central finite differences) with their
/// Floquet multipliers, and optionally the basin of attraction. Takes a system, a section and a
/// guess — no scenario types.

#include <memory>
#include <optional>
#include <string>

#include "stride/analysis/basin.hpp"
#include "stride/analysis/monodromy.hpp"
#include "stride/analysis/periodic_orbit.hpp"
#include "stride/analysis/poincare.hpp"

namespace stride::studies {

/// Settings of the pipeline.
struct StabilityOptions {
  analysis::PoincareOptions poincare;           ///< the map (its simulator settings are the scenario's)
  analysis::OrbitOptions orbit;                 ///< Newton; both_methods is forced on
  std::optional<analysis::BasinOptions> basin;  ///< sample the basin when set
};

/// What the pipeline produced.
struct StabilityResult {
  /// Non-empty when the analysis could not be done (Newton did not converge: then `orbit` holds
  /// the failed iteration); one line.
  std::string error;
  analysis::PeriodicOrbit orbit;                ///< found with both_methods
  hybrid::Matrix monodromy_variational;         ///< ∂P/∂z, variational equations + saltation
  hybrid::Matrix monodromy_finite_differences;  ///< ∂P/∂z, central differences of P
  analysis::FloquetAnalysis floquet_variational;
  analysis::FloquetAnalysis floquet_finite_differences;
  std::optional<analysis::BasinResult> basin;  ///< when options.basin was set and it ran
  std::string basin_error;                     ///< why `basin` is empty although asked for

  /// True when the orbit converged (the multipliers and the basin are meaningful).
  [[nodiscard]] bool ok() const { return error.empty() && orbit.converged; }
};

/// Runs the pipeline from `guess` (a full state of the section's mode). Never throws for a
/// failed analysis (the reasons go into `error` / `basin_error`).
/// \throws std::invalid_argument when the section or the options do not fit the system (misuse).
StabilityResult analyse_stability(std::shared_ptr<const hybrid::HybridSystem> system,
                                  const analysis::Section& section, const hybrid::Vector& guess,
                                  const StabilityOptions& options);

}  // namespace stride::studies
