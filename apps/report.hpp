#pragma once
/// \file report.hpp
/// `stride report`: run every scenario, check the claims, render figures and write report.md.

#include <filesystem>
#include <optional>
#include <string>

namespace stride::cli {

/// Settings of `stride report`.
struct ReportOptions {
  std::filesystem::path out_dir = "report";
  /// Directory of *.toml scenario files; default: the shipped scenarios/ (see data_dir()).
  std::optional<std::filesystem::path> scenarios_dir;
  /// Backend forced on every scenario ("cvode" | "odeint"), as `--backend`.
  std::optional<std::string> backend;
  /// Python interpreter for scripts/render_report.py; default $STRIDE_PYTHON or /usr/bin/python3.
  std::optional<std::filesystem::path> python;
};

/// The directory holding scenarios/ and scripts/: the source tree Stride was built from when it
/// still exists, else the installed <prefix>/share/stride next to the executable.
std::filesystem::path data_dir();

/// Runs every `*.toml` of the scenarios directory in file-name order, writes each run's
/// trajectory/event files, claims.json, runs.json (the manifest the figure script reads), the
/// PNG figures (through render_report.py; skipped with a note when Python or matplotlib is
/// missing) and report.md into `out_dir`. Progress goes to stderr, the verdict counts to stdout.
/// A scenario with [analysis] also gets its stability analysis (stability.hpp): the orbit, its
/// multipliers by both methods, the basin of [basin] with <name>_basin.{csv,json,png}.
/// \returns 0 when every scenario loaded and ran (even if a claim differs), 2 when a scenario
///   file was invalid, 1 when a run or a stability analysis failed (solver failure, non-finite
///   state, exception, no periodic orbit, basin not computed).
/// \throws InputError for a bad backend name or a missing/empty scenarios directory,
///   RuntimeFailure when the output directory or a file cannot be written.
int run_report(const ReportOptions& options);

}  // namespace stride::cli
