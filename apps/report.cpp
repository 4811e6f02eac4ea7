#include "report.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <system_error>
#include <vector>

#include "analysis_commands.hpp"
#include "claims.hpp"
#include "error.hpp"
#include "json.hpp"
#include "output.hpp"
#include "python_script.hpp"
#include "report_stability.hpp"
#include "run.hpp"
#include "scenario.hpp"
#include "stability.hpp"
#include "study.hpp"

namespace stride::cli {
namespace {

/// Exit code of render_report.py when numpy or matplotlib cannot be imported.

/// A scenario file of the report: either it loaded and ran, or it has a load error.
struct Entry {
  std::filesystem::path file;
  std::optional<RunRecord> run;
  std::string load_error;
  std::optional<StudyOutput> study;  ///< the scenario's [study], when it has one
};

/// What became of the figures.
struct FigureStatus {
  bool rendered = false;
  std::string note;  ///< why they were skipped
};

std::string optional_number(const std::optional<double>& v, int digits) {
  return v ? format_rounded(*v, digits) : "—";
}

std::vector<std::filesystem::path> list_scenarios(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    throw InputError("scenarios directory " + dir.string() + " does not exist (use --scenarios DIR)");
  }
  std::vector<std::filesystem::path> files;
  for (const auto& item : std::filesystem::directory_iterator(dir, ec)) {
    if (item.path().extension() == ".toml") files.push_back(item.path());
  }
  if (ec) throw InputError("cannot list scenarios directory " + dir.string() + ": " + ec.message());
  std::sort(files.begin(), files.end(),
            [](const auto& a, const auto& b) { return a.filename().string() < b.filename().string(); });
  if (files.empty()) throw InputError("no *.toml scenario files in " + dir.string());
  return files;
}

void write_manifest(const std::vector<Entry>& entries, const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw RuntimeFailure("cannot write " + path.string());
  JsonWriter json(out);
  json.begin_array();
  for (const Entry& e : entries) {
    if (!e.run) continue;
    const RunRecord& run = *e.run;
    const OutputFiles files = output_files("", run.scenario.name);
    json.begin_object();
    json.field("name", run.scenario.name).field("model", run.scenario.model);
    json.field("completed", run.completed);
    json.field("status",
               run.completed ? std::string(hybrid::to_string(run.result.status.reason)) : "exception");
    json.field("state_names", run.scenario.instance.state_names);
    json.field("trajectory_csv", files.trajectory_csv.string())
        .field("events_json", files.events_json.string());
    json.field("figure", run.scenario.name + ".png");
    json.field("claims", run.scenario.claims);
    json.end_object();
  }
  json.end_array();
  out.close();
  if (!out) throw RuntimeFailure("error while writing " + path.string());
}

/// Runs `python script out_dir` (scripts/render_report.py).
FigureStatus render_figures(const std::filesystem::path& python, const std::filesystem::path& script,
                            const std::filesystem::path& out_dir) {
  FigureStatus status;
  status.note = run_python_script(python, script, {out_dir.string()});
  status.rendered = status.note.empty();
  return status;
}

/// "`impact` × 11" per guard in order of first occurrence; long lists are shortened.
std::string guard_counts(const RunRecord& run) {
  std::vector<std::pair<std::string, int>> counts;
  for (const auto& ev : run.result.trajectory.events) {
    auto it =
        std::find_if(counts.begin(), counts.end(), [&](const auto& c) { return c.first == ev.guard_name; });
    if (it == counts.end())
      counts.emplace_back(ev.guard_name, 1);
    else
      ++it->second;
  }
  constexpr size_t kShown = 6;
  std::string text;
  for (size_t i = 0; i < counts.size() && i < kShown; ++i) {
    text += (i > 0 ? ", " : "") + ("`" + counts[i].first + "` × " + std::to_string(counts[i].second));
  }
  if (counts.size() > kShown) text += ", … (" + std::to_string(counts.size()) + " guards in all)";
  return text;
}

std::string figure_caption(const RunRecord& run) {
  if (run.scenario.model == "classic.bouncing_ball")
    return run.scenario.name + ": height over time, impacts marked";
  if (run.scenario.model == "classic.impact_chain") return run.scenario.name + ": displacements over time";
  return run.scenario.name + ": states over time";
}

void write_report_md(const std::vector<Entry>& entries, const std::vector<ClaimResult>& claims,
                     const FigureStatus& figures, const ReportOptions& options,
                     const std::filesystem::path& out_dir, const std::filesystem::path& path) {
  std::ostringstream md;
  md << "# Stride report\n\n";
  md << "Produced by `stride report` (Stride " << STRIDE_VERSION << ") from "
     << (options.scenarios_dir ? "the scenario files in `" + options.scenarios_dir->string() + "`"
                               : std::string("the shipped scenario files (`scenarios/`)"))
     << (options.backend ? ", with every backend forced to `" + *options.backend + "`" : std::string())
     << ". "
     << "Every scenario is simulated from t = 0 with the full hybrid model; each claim compares a quantity "
        "computed "
        "from those runs (\"Stride\") with a reference value (here analytic), under a relative tolerance "
        "fixed in "
        "the code before the comparison (`apps/claims.cpp`). A claim is *reproduced* when "
        "|Stride − reference| ≤ tolerance·|reference| unless its note states a different (one-sided) rule. "
        "Wall-clock times are left out so that the report is deterministic.\n\n";

  int counts[3] = {0, 0, 0};
  for (const auto& c : claims) ++counts[static_cast<int>(c.verdict)];

  md << "## Summary\n\n";
  md << "| scenario | model | solver | status | events | final time [s] |\n|---|---|---|---|---|---|\n";
  for (const Entry& e : entries) {
    if (!e.run) {
      md << "| `" << md_cell(e.file.filename().string()) << "` | — | — | invalid scenario file | — | — |\n";
      continue;
    }
    const RunRecord& run = *e.run;
    md << "| " << md_cell(run.scenario.name) << " | `" << run.scenario.model << "` | "
       << md_cell(describe_solver(run.scenario.options)) << " | ";
    if (run.completed) {
      md << "`" << hybrid::to_string(run.result.status.reason) << "` | "
         << run.result.trajectory.events.size() << " | " << format_rounded(run.result.final_time, 10)
         << " |\n";
    } else {
      md << "exception | — | — |\n";
    }
  }
  md << "\n**Claims: " << counts[0] << " reproduced, " << counts[1] << " differs, " << counts[2]
     << " not-computed.**\n\n";

  md << "## Claims\n\n";
  if (claims.empty()) {
    md << "No scenario lists a claim.\n\n";
  } else {
    md << "| id | quantity | reference | Stride | rel. diff | tolerance | verdict | note |\n"
          "|---|---|---|---|---|---|---|---|\n";
    for (const ClaimResult& c : claims) {
      const auto rel = c.relative_difference();
      md << "| `" << c.id << "` | " << md_cell(c.description) << " [" << c.unit << "] | "
         << optional_number(c.paper, 12) << " | " << optional_number(c.stride, 12) << " | "
         << (rel ? format_rounded(*rel, 3) : "—") << " | " << format_rounded(c.tolerance, 3) << " | **"
         << to_string(c.verdict) << "** | " << md_cell(c.note) << " |\n";
    }
    md << "\n";
  }

  md << "## Scenarios\n\n";
  for (const Entry& e : entries) {
    if (!e.run) {
      md << "### `" << md_cell(e.file.filename().string()) << "` (not run)\n\n";
      md << "The file could not be loaded: `" << e.load_error << "`\n\n";
      continue;
    }
    const RunRecord& run = *e.run;
    const Scenario& s = run.scenario;
    md << "### " << s.name << "\n\n";
    if (!s.description.empty()) md << s.description << "\n\n";
    md << "- file: `" << s.path.filename().string() << "`\n";
    md << "- model: `" << s.model << "` — " << models::find_model(s.model).description << "\n";
    md << "- solver: " << describe_solver(s.options) << "\n";
    md << "- time span: 0 to " << format_number(s.t_end) << " s, sampled every " << format_number(s.sample_dt)
       << " s\n";
    if (run.completed) {
      const auto& r = run.result;
      md << "- status: `" << hybrid::to_string(r.status.reason)
         << "` at t = " << format_rounded(r.status.time, 12) << " s — " << one_line(r.status.message) << "\n";
      md << "- events: " << r.trajectory.events.size();
      if (!r.trajectory.events.empty()) md << " (" << guard_counts(run) << ")";
      md << "\n";
      md << "- integrator work: " << r.counters.steps << " steps, " << r.counters.rhs_evaluations
         << " right-hand-side evaluations, " << r.counters.jacobian_evaluations << " Jacobian evaluations, "
         << r.counters.segments << " segments\n";
    } else {
      md << "- status: the simulator threw: `" << run.error << "`\n";
    }
    if (!s.claims.empty()) {
      md << "- claims:";
      for (const auto& id : s.claims) md << " `" << id << "`";
      md << "\n";
    }
    md << "\n| parameter | value (bold: set in the file) | default |\n|---|---|---|\n";
    const auto& defaults = models::find_model(s.model).defaults;
    for (const auto& [name, value] : s.parameters) {
      const bool overridden = s.overrides.contains(name);
      md << "| " << name << " | " << (overridden ? "**" : "") << format_number(value)
         << (overridden ? "**" : "") << " | " << format_number(defaults.at(name)) << " |\n";
    }
    md << "\n";
    const std::string figure = s.name + ".png";
    if (figures.rendered && std::filesystem::is_regular_file(out_dir / figure)) {
      md << "![" << figure_caption(run) << "](" << figure << ")\n\n";
    }
    const OutputFiles files = output_files("", s.name);
    md << "Data: ";
    if (run.completed) {
      md << "[" << files.trajectory_csv.string() << "](" << files.trajectory_csv.string() << "), ["
         << files.events_csv.string() << "](" << files.events_csv.string() << "), ";
    }
    md << "[" << files.events_json.string() << "](" << files.events_json.string() << ")\n\n";
    if (run.stability) write_stability_md(md, s, *run.stability);
    if (e.study) md << e.study->markdown;
  }

  md << "## Figures\n\n";
  if (figures.rendered) {
    md << "Rendered by `scripts/render_report.py` (matplotlib, Agg backend) from the CSV files in this "
          "directory; the basin figures of the Stability subsections by `scripts/plot_basin.py`.\n";
  } else {
    md << "The figures were skipped: " << figures.note
       << ". The report and its data are complete without them; install python3-matplotlib "
          "(scripts/bootstrap) "
          "and re-run `stride report` to get them.\n";
  }

  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw RuntimeFailure("cannot write " + path.string());
  out << md.str();
  out.close();
  if (!out) throw RuntimeFailure("error while writing " + path.string());
}

}  // namespace

std::filesystem::path data_dir() {
  const std::filesystem::path source = STRIDE_SOURCE_DIR;
  std::error_code ec;
  if (std::filesystem::is_directory(source / "scenarios", ec)) return source;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto installed = exe.parent_path().parent_path() / STRIDE_INSTALL_DATADIR;
    if (std::filesystem::is_directory(installed / "scenarios", ec)) return installed;
  }
  return source;
}

int run_report(const ReportOptions& options) {
  if (options.backend) parse_backend(*options.backend);  // fail before running anything
  const std::filesystem::path data = data_dir();
  const auto files = list_scenarios(options.scenarios_dir.value_or(data / "scenarios"));
  make_output_dir(options.out_dir);

  const std::filesystem::path python = options.python ? *options.python : python_interpreter();

  std::vector<Entry> entries;
  std::map<std::string, std::filesystem::path> names;
  bool load_failed = false;
  bool run_failed = false;
  for (const auto& file : files) {
    Entry entry;
    entry.file = file;
    std::cerr << "report: running " << file.stem().string() << " ... " << std::flush;
    try {
      Scenario scenario = load_scenario(file);
      if (options.backend) override_backend(scenario, *options.backend);
      if (const auto it = names.find(scenario.name); it != names.end()) {
        throw InputError(file.string() + ": scenario name '" + scenario.name + "' is also used by " +
                         it->second.string());
      }
      names[scenario.name] = file;
      entry.run = run_scenario(scenario);
    } catch (const InputError& e) {
      entry.load_error = one_line(e.what());
      load_failed = true;
      std::cerr << "invalid\nstride: error: " << entry.load_error << "\n";
      entries.push_back(std::move(entry));
      continue;
    }
    RunRecord& run = *entry.run;
    write_run_outputs(run, options.out_dir);
    if (!run.completed) {
      std::cerr << "failed\nstride: error: " << run.scenario.name << ": " << run.error << "\n";
      run_failed = true;
    } else {
      std::cerr << run.result.trajectory.events.size() << " events, "
                << hybrid::to_string(run.result.status.reason) << ", " << format_rounded(run.wall_seconds, 2)
                << " s\n";
      if (is_failure(run.result.status.reason)) {
        std::cerr << "stride: error: " << run.scenario.name << ": "
                  << hybrid::to_string(run.result.status.reason)
                  << " at t = " << format_rounded(run.result.status.time, 10) << ": "
                  << one_line(run.result.status.message) << "\n";
        run_failed = true;
      }
    }
    if (run.scenario.analysis) {
      std::cerr << "report: stability analysis of " << run.scenario.name << " ... " << std::flush;
      const auto start = std::chrono::steady_clock::now();
      run.stability = analyse_stability(run.scenario, options.out_dir, python);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const StabilityRecord& st = *run.stability;
      if (!st.ok()) {
        std::cerr << "failed\nstride: error: " << run.scenario.name << ": " << st.error << "\n";
        run_failed = true;
      } else {
        std::cerr << orbit_verdict(st.orbit) << " orbit, spectral radius "
                  << format_rounded(st.orbit.floquet.spectral_radius, 8);
        if (st.basin) std::cerr << ", basin fraction " << format_rounded(st.basin->basin_fraction, 6);
        std::cerr << ", " << format_rounded(seconds, 2) << " s\n";
        if (!st.basin_error.empty()) {
          std::cerr << "stride: error: " << run.scenario.name << ": basin: " << st.basin_error << "\n";
          run_failed = true;
        }
        if (!st.basin_figure_note.empty())
          std::cerr << "report: basin figure skipped: " << st.basin_figure_note << "\n";
      }
    }
    if (run.scenario.study) {
      std::cerr << "report: study '" << run.scenario.study->name << "' of " << run.scenario.name << " ... "
                << std::flush;
      entry.study = run_study(StudyContext{run, options.out_dir, python, data / "scripts"});
      if (!entry.study->error.empty()) {
        std::cerr << "failed\nstride: error: " << run.scenario.name << ": " << one_line(entry.study->error)
                  << "\n";
        run_failed = true;
      } else {
        std::cerr << entry.study->summary << "\n";
      }
    }
    entries.push_back(std::move(entry));
  }

  std::vector<ClaimResult> claims;
  for (const Entry& e : entries) {
    if (!e.run) continue;
    for (const std::string& id : e.run->scenario.claims)
      claims.push_back(evaluate_claim(*find_claim(id), *e.run));
    if (e.study) claims.insert(claims.end(), e.study->claims.begin(), e.study->claims.end());
  }
  write_claims_json(claims, options.out_dir / "claims.json");
  write_manifest(entries, options.out_dir / "runs.json");

  // Figures: remove those of an earlier report first, so that a failed rendering never leaves
  // stale pictures next to new numbers.
  for (const Entry& e : entries) {
    if (!e.run) continue;
    std::error_code ec;
    std::filesystem::remove(options.out_dir / (e.run->scenario.name + ".png"), ec);
  }
  std::cerr << "report: rendering figures with " << python.string() << "\n";
  const FigureStatus figures = render_figures(python, data / "scripts" / "render_report.py", options.out_dir);
  if (!figures.rendered) std::cerr << "report: figures skipped: " << figures.note << "\n";

  const auto report_path = options.out_dir / "report.md";
  write_report_md(entries, claims, figures, options, options.out_dir, report_path);

  int counts[3] = {0, 0, 0};
  for (const auto& c : claims) ++counts[static_cast<int>(c.verdict)];
  std::cout << "report: " << claims.size() << " claims: " << counts[0] << " reproduced, " << counts[1]
            << " differs, " << counts[2] << " not-computed; wrote " << report_path.string() << "\n";
  if (load_failed) return kExitInput;
  if (run_failed) return kExitRuntime;
  return kExitOk;
}

}  // namespace stride::cli
