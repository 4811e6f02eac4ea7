/// \file main.cpp
/// The `stride` command line program: argument parsing and the commands simulate, report and
/// models. Exit codes: 0 success, 1 runtime failure, 2 bad input (see error.hpp).

#include <exception>
#include <filesystem>
#include <iostream>
#include <map>
#include <new>
#include <optional>
#include <string>
#include <vector>

#include "analysis_commands.hpp"
#include "args.hpp"
#include "error.hpp"
#include "json.hpp"
#include "output.hpp"
#include "report.hpp"
#include "run.hpp"
#include "scenario.hpp"
#include "stride/models/registry.hpp"

namespace stride::cli {
namespace {

constexpr std::string_view kMainUsage = R"(usage: stride <command> [options]

Hybrid dynamical systems from the command line.

commands:
  simulate SCENARIO.toml   simulate one scenario file and write its trajectory and events
  report                   run every shipped scenario, check the claims, write a report
  models                   list the registered models and their parameters
  orbit SCENARIO.toml      periodic orbit of the scenario's Poincaré section (JSON)
  floquet SCENARIO.toml    the orbit's monodromy by both methods and its Floquet multipliers (JSON)
  basin SCENARIO.toml      basin of attraction of the orbit on its section (CSV, JSON, PNG)
  continue SCENARIO.toml   continuation of the orbit in a model parameter (JSON, CSV)

options:
  -h, --help               show this help (also `stride <command> --help`)
  --version                print the version

exit codes: 0 success, 1 runtime failure (solver failure, non-finite state, I/O), 2 bad input
)";

constexpr std::string_view kSimulateUsage =
    R"(usage: stride simulate SCENARIO.toml [--out DIR] [--backend cvode|odeint]

Simulates the scenario from t = 0 to t_end and writes, into DIR (default "out"):
  <name>_trajectory.csv   time,mode,at_event,<states>: samples every sample_dt plus the
                          pre- and post-event rows of each event (at_event = 1)
  <name>_events.csv       one row per event: time, guard, modes, states before and after
  <name>_events.json      status (reason, time, message), solver counters, final state, events
and prints a one-line summary. A run that stops with zeno or event_limit exits 0 (the status
is printed); solver_failure and non_finite exit 1 (the files are still written).

options:
  --out DIR                output directory (created if needed)
  --backend NAME           override [solver] backend: cvode | odeint
  -h, --help               show this help

)";

constexpr std::string_view kReportUsage =
    R"(usage: stride report [--out DIR] [--scenarios DIR] [--backend cvode|odeint]

Runs every *.toml scenario (in file-name order), writes each run's files into DIR (default
"report"), computes the claims the scenarios list under [report] and writes:
  DIR/claims.json   [{id, description, paper, stride, unit, tolerance, verdict, note}, ...]
                    verdict: reproduced | differs | not-computed
  DIR/*.png         figures from scripts/render_report.py (skipped, with a note, without
                    /usr/bin/python3 and matplotlib; $STRIDE_PYTHON overrides the interpreter)
  DIR/report.md     per-scenario sections, the claims table and the figures
A scenario with an [analysis] table also gets a stability analysis (as stride floquet and
stride basin): the periodic orbit, its Floquet multipliers by both monodromy methods, the
verdict, and with [basin] DIR/<name>_basin.csv, .json (no timings) and .png; report.md shows
them in the scenario's "Stability" subsection.
Exits 0 when every scenario ran, even if a claim differs; 2 if a scenario file is invalid,
1 if a run or a stability analysis failed.

options:
  --out DIR                output directory (created if needed)
  --scenarios DIR          scenario directory (default: the shipped scenarios/)
  --backend NAME           force the backend of every scenario: cvode | odeint
  -h, --help               show this help
)";

constexpr std::string_view kModelsUsage = R"(usage: stride models

Lists the registered models with their parameters and default values (SI units).
)";

int command_simulate(const std::vector<std::string>& args) {
  const Arguments a = parse_arguments(args, "simulate", {"--out", "--backend"});
  if (a.help) {
    std::cout << kSimulateUsage << scenario_format_help();
    return kExitOk;
  }
  if (a.positional.size() != 1) {
    throw InputError(a.positional.empty()
                         ? "simulate needs a scenario file (see stride simulate --help)"
                         : "simulate takes one scenario file, got " + std::to_string(a.positional.size()));
  }
  if (a.options.contains("--backend")) parse_backend(a.options.at("--backend"));  // before reading the file
  Scenario scenario = load_scenario(a.positional.front());
  if (a.options.contains("--backend")) override_backend(scenario, a.options.at("--backend"));
  const std::filesystem::path out_dir = a.options.contains("--out") ? a.options.at("--out") : "out";
  make_output_dir(out_dir);

  const RunRecord run = run_scenario(scenario);
  const OutputFiles files = write_run_outputs(run, out_dir);
  std::cout << summary_line(run) << "\n";
  if (!run.completed) {
    std::cerr << "stride: error: " << scenario.path.string() << ": simulation failed: " << run.error << "\n";
    return kExitRuntime;
  }
  if (is_failure(run.result.status.reason)) {
    std::cerr << "stride: error: " << scenario.name << ": " << hybrid::to_string(run.result.status.reason)
              << " at t = " << format_rounded(run.result.status.time, 10) << ": "
              << one_line(run.result.status.message) << " (results written to " << out_dir.string() << ")\n";
    return kExitRuntime;
  }
  return kExitOk;
}

int command_report(const std::vector<std::string>& args) {
  const Arguments a = parse_arguments(args, "report", {"--out", "--scenarios", "--backend"});
  if (a.help) {
    std::cout << kReportUsage;
    return kExitOk;
  }
  if (!a.positional.empty())
    throw InputError("report takes no positional argument, got '" + a.positional[0] + "'");
  ReportOptions options;
  if (a.options.contains("--out")) options.out_dir = a.options.at("--out");
  if (a.options.contains("--scenarios")) options.scenarios_dir = a.options.at("--scenarios");
  if (a.options.contains("--backend")) options.backend = a.options.at("--backend");
  return run_report(options);
}

int command_models(const std::vector<std::string>& args) {
  const Arguments a = parse_arguments(args, "models", {});
  if (a.help) {
    std::cout << kModelsUsage;
    return kExitOk;
  }
  if (!a.positional.empty()) throw InputError("models takes no argument, got '" + a.positional[0] + "'");
  for (const models::ModelInfo& m : models::model_registry()) {
    std::cout << m.name << ": " << m.description << "\n";
    for (const auto& [name, value] : m.defaults)
      std::cout << "  " << name << " = " << format_number(value) << "\n";
  }
  return kExitOk;
}

int dispatch(const std::vector<std::string>& args) {
  if (args.empty()) {
    std::cerr << kMainUsage;
    return kExitInput;
  }
  const std::string& command = args.front();
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (command == "-h" || command == "--help" || command == "help") {
    std::cout << kMainUsage;
    return kExitOk;
  }
  if (command == "--version") {
    std::cout << "stride " << STRIDE_VERSION << "\n";
    return kExitOk;
  }
  if (command == "simulate") return command_simulate(rest);
  if (command == "report") return command_report(rest);
  if (command == "models") return command_models(rest);
  if (command == "orbit") return command_orbit(rest);
  if (command == "floquet") return command_floquet(rest);
  if (command == "basin") return command_basin(rest);
  if (command == "continue") return command_continue(rest);
  throw InputError(
      "unknown command '" + one_line(command) +
      "' (commands: simulate, report, models, orbit, floquet, basin, continue; see stride --help)");
}

}  // namespace
}  // namespace stride::cli

int main(int argc, char** argv) {
  using namespace stride::cli;
  try {
    return dispatch(std::vector<std::string>(argv + 1, argv + argc));
  } catch (const InputError& e) {
    std::cerr << "stride: error: " << one_line(e.what()) << "\n";
    return kExitInput;
  } catch (const RuntimeFailure& e) {
    std::cerr << "stride: error: " << one_line(e.what()) << "\n";
    return kExitRuntime;
  } catch (const std::bad_alloc&) {
    std::cerr << "stride: error: out of memory\n";
    return kExitRuntime;
  } catch (const std::exception& e) {
    std::cerr << "stride: error: internal error: " << one_line(e.what()) << "\n";
    return kExitRuntime;
  }
}
