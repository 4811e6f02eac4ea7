#pragma once
/// \file scenario.hpp
/// Scenario files: a TOML description of one simulation (model, parameters, solver, output)
/// and the claims it feeds in `stride report`. The format is documented at the top of every
/// shipped file in scenarios/ and in `stride simulate --help`.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "stride/analysis/basin.hpp"
#include "stride/analysis/continuation.hpp"
#include "stride/hybrid/simulator.hpp"
#include "stride/models/registry.hpp"

namespace stride::cli {

/// [analysis]: the Poincaré section and the periodic-orbit search of `stride orbit`,
/// `stride floquet`, `stride basin` and `stride continue`.
struct AnalysisConfig {
  analysis::Section section;  ///< the event section (section_mode, section_guard)
  hybrid::Vector guess;       ///< full state near the section, in the section's mode
  /// crossings, max_time, failure_guards; `simulator` is the scenario's [solver] (filled in by
  /// `poincare_options`, so that --backend applies).
  analysis::PoincareOptions poincare;
  analysis::OrbitOptions orbit;
  std::vector<std::string> chart_names;  ///< names of the chart coordinates (state names without
                                         ///< the one the chart drops at the guess; z<i> if unknown)
  long line = 0;                         ///< line of the [analysis] table
};

/// [basin]: the sampling and classification settings of `stride basin`.
struct BasinConfig {
  analysis::BasinOptions options;  ///< threads, checkpoint and progress are set by the command
  std::vector<std::string> axis_names;
  long line = 0;
};

/// [continuation]: natural-parameter continuation of the orbit in one model parameter.
struct ContinuationConfig {
  std::string parameter;  ///< a parameter of the model
  analysis::ContinuationOptions options;
  long line = 0;
};

/// [study]: a paper-specific study of `stride report` (study.hpp), e.g. name = "hzd".
struct StudyConfig {
  std::string name;              ///< a known study
  models::ParameterSet options;  ///< the study's defaults merged with the numeric keys of [study]
  long line = 0;
};

/// One parsed, validated and instantiated scenario file: everything needed to run it.
struct Scenario {
  std::filesystem::path path;  ///< the file as given by the user (used in diagnostics)
  std::string name;            ///< [scenario] name, or the file stem; used for output file names
  std::string model;           ///< registry name, e.g. "classic.bouncing_ball"
  std::string description;
  double t_end = 0.0;                ///< end time [s]; the run starts at t0 = 0
  models::ParameterSet overrides;    ///< [parameters] as written in the file
  models::ParameterSet parameters;   ///< the model's defaults merged with `overrides`
  hybrid::SimulatorOptions options;  ///< [solver], validated
  double sample_dt = 0.0;            ///< [output] sample_dt [s]; default t_end / 1000
  std::vector<std::string> claims;   ///< [report] claims, each a known claim of this model
  models::ModelInstance instance;    ///< the model built from `parameters`
  std::optional<AnalysisConfig> analysis;
  std::optional<BasinConfig> basin;
  std::optional<ContinuationConfig> continuation;
  std::optional<StudyConfig> study;
};

/// The Poincaré-map settings of `scenario`'s [analysis] with its [solver] options.
analysis::PoincareOptions poincare_options(const Scenario& scenario);

/// Reads, validates and instantiates the scenario file `path`.
/// \throws InputError with a one-line message "<path>: line N: ..." for a missing or
///   unreadable file, a TOML syntax error, an unknown table or key, a value of the wrong type,
///   an unknown model, parameter, backend or claim, t_end <= 0, parameter values the model
///   rejects, and in [analysis] / [basin] / [continuation] an unknown section mode or guard, a
///   guess of the wrong dimension, an axis outside the chart, or an unknown parameter.
Scenario load_scenario(const std::filesystem::path& path);

/// Replaces the backend of `scenario` (command-line `--backend`). \throws InputError for a
/// name other than "cvode" or "odeint".
void override_backend(Scenario& scenario, std::string_view backend);

/// Parses a backend name ("cvode" | "odeint"). \throws InputError otherwise.
hybrid::Backend parse_backend(std::string_view name);

/// Scenario-file spelling of each solver enumeration ("cvode", "bdf", "klu", "dopri5", ...).
std::string_view backend_name(hybrid::Backend backend);
std::string_view method_name(hybrid::CvodeMethod method);
std::string_view linear_solver_name(hybrid::LinearSolver solver);
std::string_view stepper_name(hybrid::OdeintStepper stepper);

/// One-line description of the integrator settings, e.g.
/// "cvode bdf/dense, rtol 1e-12, atol 1e-12" (only the settings that apply to the backend).
std::string describe_solver(const hybrid::SimulatorOptions& options);

/// The scenario-file format, for `--help` texts.
std::string_view scenario_format_help();

}  // namespace stride::cli
