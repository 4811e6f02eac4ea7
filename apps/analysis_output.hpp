#pragma once
/// \file analysis_output.hpp
/// Shared pieces of the analysis commands (orbit, floquet, basin, continue): loading the
/// scenario, opening and closing output files, the JSON header and complex arrays.

#include <filesystem>
#include <fstream>
#include <string_view>

#include "args.hpp"
#include "json.hpp"
#include "scenario.hpp"

namespace stride::cli {

/// Loads the scenario of an analysis command and checks that it has [analysis].
Scenario load_analysis_scenario(const ScenarioArguments& a, std::string_view command);
/// Opens `path` for writing. \throws RuntimeFailure.
std::ofstream open_output(const std::filesystem::path& path);
/// Closes `out`. \throws RuntimeFailure on a write error.
void close_output(std::ofstream& out, const std::filesystem::path& path);
/// A matrix as an array of rows.
void write_matrix(JsonWriter& json, const hybrid::Matrix& m);
/// Complex numbers as [[re, im], ...].
void write_complex(JsonWriter& json, const Eigen::VectorXcd& v);
/// The scenario fields every analysis JSON starts with (inside an open object).
void write_header(JsonWriter& json, const Scenario& s);

}  // namespace stride::cli
