#pragma once
/// \file analysis_commands.hpp
/// The analysis commands of the `stride` program: `orbit`, `floquet`, `basin` and `continue`,
/// on the [analysis], [basin] and [continuation] tables of a scenario file.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "args.hpp"
#include "scenario.hpp"
#include "stride/analysis/basin.hpp"
#include "stride/analysis/periodic_orbit.hpp"

namespace stride::cli {

/// `stride orbit SCENARIO.toml [--out DIR] [--backend B]`: the periodic orbit (damped Newton on
/// the Poincaré map of [analysis]) → <name>_orbit.json. Exit 1 if Newton does not converge.
int command_orbit(const ScenarioArguments& args);

/// `stride floquet SCENARIO.toml [--out DIR] [--backend B]`: the orbit with its monodromy by
/// both methods (variational with saltation matrices, central differences), both sets of
/// Floquet multipliers and the full-state ones → <name>_floquet.json.
int command_floquet(const ScenarioArguments& args);

/// `stride basin SCENARIO.toml [--out DIR] [--threads N] [--checkpoint FILE] [--backend B]`:
/// the orbit, then its basin of [basin] (analysis::basin_of_attraction) → <name>_basin.csv,
/// <name>_basin.json and <name>_basin.png (scripts/plot_basin.py). Under `mpirun` (when built
/// with MPI) the samples are spread over the ranks (see mpi_basin.hpp).
int command_basin(const BasinArguments& args);

/// `stride basin` in this process only (what command_basin does outside mpirun).
int command_basin_serial(const BasinArguments& args);

/// `stride continue SCENARIO.toml [--out DIR] [--backend B]`: natural-parameter continuation
/// of the orbit in [continuation] parameter → <name>_continuation.json and .csv.
int command_continue(const ScenarioArguments& args);

/// Everything `stride basin` needs before it samples, shared by the serial and MPI runs.
struct BasinJob {
  Scenario scenario;
  std::filesystem::path out_dir;
  analysis::BasinOptions options;  ///< [basin] with --threads, --checkpoint, tag and progress applied
  analysis::PoincareMapFactory factory;
};

/// Loads the scenario of `stride basin` and applies --threads and --checkpoint.
/// \throws InputError on bad input.
void load_basin_job(const BasinArguments& args, BasinJob& job);

/// Finds the orbit of the job's [analysis]. \throws RuntimeFailure (one line) if it does not
/// converge.
analysis::PeriodicOrbit find_job_orbit(const BasinJob& job);

/// Builds the basin job of `scenario` (which has [analysis] and [basin]) writing into `out_dir`:
/// [basin] options with its threads, no checkpoint, no progress bar. Used by `stride basin` (which
/// then applies its command-line options) and `stride report`. \throws InputError.
BasinJob make_basin_job(const Scenario& scenario, const std::filesystem::path& out_dir);

/// Samples the basin of `orbit` as `job` says (analysis::basin_of_attraction).
/// \throws InputError for [basin] settings the map rejects, RuntimeFailure for checkpoint errors.
analysis::BasinResult compute_basin(const BasinJob& job, const analysis::PeriodicOrbit& orbit);

/// Writes <name>_basin.csv, <name>_basin.json and <name>_basin.png (scripts/plot_basin.py) into
/// the job's out_dir. `timings` false leaves wall_seconds and samples_per_second out of the JSON
/// (the deterministic files of `stride report`). Returns "" when the figure was rendered, else
/// why it was skipped. `python` runs the script (empty: $STRIDE_PYTHON, else /usr/bin/python3).
/// \throws RuntimeFailure on I/O errors.
std::string write_basin_files(const BasinJob& job, const analysis::PeriodicOrbit& orbit,
                              const analysis::BasinResult& result, int ranks, bool timings,
                              const std::filesystem::path& python = {});

/// The periodic orbit of `scenario`'s [analysis] (damped Newton on its Poincaré map) with
/// `options`; shared by orbit, floquet, basin and report. Does not throw when Newton fails
/// (see PeriodicOrbit::converged). \throws InputError when the section does not fit the model.
analysis::PeriodicOrbit solve_orbit(const Scenario& scenario, const analysis::OrbitOptions& options);

/// The monodromy of `orbit` by `method`: PeriodicOrbit::monodromy when it is [analysis] jacobian,
/// else monodromy_other (empty unless the orbit was found with both_methods).
const hybrid::Matrix& monodromy_by(const Scenario& scenario, const analysis::PeriodicOrbit& orbit,
                                   analysis::JacobianMethod method);

/// "stable" | "unstable" (spectral radius of the multipliers < 1 or not), "unknown" when the
/// orbit did not converge or has no multipliers.
std::string_view orbit_verdict(const analysis::PeriodicOrbit& orbit);

/// Writes <name>_basin.csv / .json / .png for `result` and prints the one-line summary.
/// `ranks` is the number of MPI ranks (1 serial). Returns the exit code.
int finish_basin_job(const BasinJob& job, const analysis::PeriodicOrbit& orbit,
                     const analysis::BasinResult& result, int ranks);

}  // namespace stride::cli
