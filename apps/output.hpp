#pragma once
/// \file output.hpp
/// The files `stride simulate` writes for a run: sampled trajectory (CSV), event log (CSV and
/// JSON with status and solver counters).

#include <filesystem>

#include "run.hpp"

namespace stride::cli {

/// Paths of the files written for one scenario in an output directory.
struct OutputFiles {
  std::filesystem::path trajectory_csv;  ///< <dir>/<name>_trajectory.csv
  std::filesystem::path events_csv;      ///< <dir>/<name>_events.csv
  std::filesystem::path events_json;     ///< <dir>/<name>_events.json
};

/// The output paths of scenario `name` in `dir`.
OutputFiles output_files(const std::filesystem::path& dir, const std::string& name);

/// Creates `dir` (and its parents) if needed. \throws RuntimeFailure if that is impossible.
void make_output_dir(const std::filesystem::path& dir);

/// Writes the three files of `run` into `dir` and returns their paths.
/// - trajectory CSV: columns time,mode,at_event,<state names>; rows from
///   analysis::sample_trajectory every `sample_dt` seconds plus the pre- and post-event rows
///   (at_event = 1); mode is the mode's name.
/// - events CSV: index,time,guard,mode_before,mode_after,terminal, then the state before and
///   after each event (columns <state>_before, <state>_after).
/// - events JSON: scenario, model, parameters, solver, status {reason, time, message},
///   counters, final state and the event list (time, guard, mode before/after names, state
///   before/after arrays).
/// A run that did not complete writes only the JSON (with its error). Numbers are written
/// with the shortest round-trip precision.
/// \throws RuntimeFailure when a file cannot be written.
OutputFiles write_run_outputs(const RunRecord& run, const std::filesystem::path& dir);

}  // namespace stride::cli
