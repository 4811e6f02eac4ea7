#pragma once
/// \file study.hpp
/// Paper studies of `stride report`: computations that need more than one simulation (a gait
/// design, closed-form formulas, periodic orbits, basins) and produce a section of report.md and
/// claims of their own. A scenario asks for one with a [study] table (name = "..." plus the
/// study's numeric options); the report runs it after the scenario's simulation.

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "claims.hpp"
#include "run.hpp"

namespace stride::cli {

/// What a study hands back to the report.
struct StudyOutput {
  std::string markdown;             ///< the section, starting with a "####" heading
  std::vector<ClaimResult> claims;  ///< in claims.json after the registry's claims
  std::string error;                ///< non-empty: the study failed (the section says why)
  std::string summary;              ///< one line for the progress output
};

/// Where a study may write its files.
struct StudyContext {
  const RunRecord& run;               ///< the scenario and its simulation
  std::filesystem::path out_dir;      ///< the report directory
  std::filesystem::path python;       ///< interpreter for figure scripts
  std::filesystem::path scripts_dir;  ///< scripts/ of the data directory
};

/// A registered study.
struct StudyInfo {
  std::string name;
  std::string description;
  std::string models;                                   ///< which models it applies to, for messages
  std::function<bool(std::string_view model)> accepts;  ///< true for the models it applies to
  models::ParameterSet defaults;                        ///< every option with its default
  /// Checks option values when the scenario is loaded (may be empty); throws
  /// std::invalid_argument with a message naming the option.
  std::function<void(const models::ParameterSet& options)> validate;
  /// Runs the study; exceptions are caught by `run_study` and reported as the study's error.
  std::function<StudyOutput(const StudyContext& context, const models::ParameterSet& options)> run;
};

/// All studies, sorted by name.
const std::vector<StudyInfo>& study_registry();
/// The study called `name`, or nullptr.
const StudyInfo* find_study(std::string_view name);
/// The known study names, comma separated.
std::string known_studies();

/// Renders a study's figure: removes an old `<base>.png` in the report directory, then runs
/// scripts/<script> <base>.json <base>.png. Returns "" on success, else why it was skipped.
std::string render_study_figure(const StudyContext& context, std::string_view script,
                                const std::string& base);

/// Runs the scenario's study (it must have one). Never throws for a failing computation: the
/// exception's message becomes `StudyOutput::error` and a section saying so.
StudyOutput run_study(const StudyContext& context);

/// The HZD cross-check study (hzd_study.cpp).
StudyInfo hzd_study_info();

/// The Visser SLIP / V-SLIP study (visser_study.cpp).
StudyInfo visser_study_info();

}  // namespace stride::cli
