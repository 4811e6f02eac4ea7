#pragma once
/// \file commands.hpp
/// The commands `stride simulate` and `stride models` (`report` is run_report, report.hpp; the
/// analysis commands are in analysis_commands.hpp).

#include "args.hpp"

namespace stride::cli {

/// Simulates the scenario and writes <name>_trajectory.csv, <name>_events.csv and
/// <name>_events.json into the output directory; prints a one-line summary. Returns 0, or 1
/// after a solver failure or a non-finite state (the files are written). \throws InputError.
int command_simulate(const ScenarioArguments& args);

/// Prints every registered model with its description and its parameter listing (name =
/// default, unit, bounds, doc; models::parameter_listing). Returns 0.
int command_models();

}  // namespace stride::cli
