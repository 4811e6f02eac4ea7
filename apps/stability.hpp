#pragma once
/// \file stability.hpp
/// The stability analysis `stride report` runs for every scenario with an [analysis] table: the
/// periodic orbit on the Poincaré section, its monodromy by both methods (variational equations
/// with saltation matrices, central finite differences) with their Floquet multipliers, and,
/// when the scenario has [basin], the basin of attraction with its figure. The same functions
/// as `stride orbit`, `stride floquet` and `stride basin` (analysis_commands.hpp).

#include <filesystem>
#include <optional>
#include <string>

#include "scenario.hpp"
#include "stride/analysis/basin.hpp"
#include "stride/analysis/monodromy.hpp"
#include "stride/analysis/periodic_orbit.hpp"
#include "stride/studies/stability.hpp"

namespace stride::cli {

/// What the stability analysis of one scenario produced: the pipeline's result
/// (studies/stability.hpp) plus the basin figure written next to it.
struct StabilityRecord : studies::StabilityResult {
  std::string basin_figure;       ///< file name of the basin PNG in the output directory, if rendered
  std::string basin_figure_note;  ///< why the figure was skipped
};

/// Runs the stability analysis of `scenario` (which must have [analysis]) and writes the basin's
/// <name>_basin.csv, .json (without timings) and .png into `out_dir`. Never throws for a failed
/// analysis: the reason goes into StabilityRecord::error / basin_error. `python` runs
/// scripts/plot_basin.py.
StabilityRecord analyse_stability(const Scenario& scenario, const std::filesystem::path& out_dir,
                                  const std::filesystem::path& python);

}  // namespace stride::cli
