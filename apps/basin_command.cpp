#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>

#include "analysis_commands.hpp"
#include "analysis_output.hpp"
#include "error.hpp"
#include "json.hpp"
#include "mpi_basin.hpp"
#include "output.hpp"
#include "python_script.hpp"
#include "report.hpp"
#include "stride/analysis/continuation.hpp"
#include "stride/analysis/parallel.hpp"

namespace stride::cli {
namespace {

/// m:ss or h:mm:ss; "--:--" for an unknown (negative or infinite) duration.
std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  const long t = std::lround(seconds);
  char buf[32];
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%ld:%02ld", t / 60, t % 60);
  return buf;
}

/// The `stride basin` progress bar (samples done/total, rate, ETA), redrawn in place on stderr
/// from the library's progress reports; none when stderr is not a terminal.
analysis::BasinProgressCallback stderr_progress_bar() {
  if (::isatty(STDERR_FILENO) != 1) return {};
  return [](const analysis::BasinProgress& p) {
    constexpr int kWidth = 30;
    const double frac = p.total > 0 ? static_cast<double>(p.done) / static_cast<double>(p.total) : 1.0;
    const int filled = static_cast<int>(frac * kWidth);
    const double eta = p.rate > 0 ? static_cast<double>(p.total - p.done) / p.rate : -1.0;
    std::string bar(static_cast<size_t>(filled), '#');
    bar.append(static_cast<size_t>(kWidth - filled), '.');
    std::fprintf(stderr, "\rbasin [%s] %ld/%ld samples  %.1f/s  %s %s\033[K%s", bar.c_str(), p.done, p.total,
                 p.rate, p.finished ? "elapsed" : "ETA",
                 format_duration(p.finished ? p.elapsed_seconds : eta).c_str(), p.finished ? "\n" : "");
    std::fflush(stderr);
  };
}

std::string checkpoint_tag(const Scenario& s) {
  std::ostringstream tag;
  tag << "model=" << s.model;
  for (const auto& [k, v] : s.parameters) tag << ";" << k << "=" << format_number(v);
  tag << ";section=" << s.analysis->section.mode << "/" << s.analysis->section.guard;
  return tag.str();
}

}  // namespace

BasinJob make_basin_job(const Scenario& s, const std::filesystem::path& out_dir) {
  if (!s.analysis || !s.basin) {
    throw InputError(s.path.string() + ": missing table " + (s.analysis ? "[basin]" : "[analysis]") +
                     ", needed for the basin of attraction");
  }
  BasinJob job;
  job.scenario = s;
  job.out_dir = out_dir;
  job.options = s.basin->options;
  job.options.checkpoint_tag = checkpoint_tag(s);
  job.options.on_progress = nullptr;
  try {
    job.factory = analysis::make_map_factory(s.instance.system, s.analysis->section, poincare_options(s));
  } catch (const std::invalid_argument& e) {
    throw InputError(s.path.string() + ": [analysis]: " + e.what());
  }
  return job;
}

analysis::BasinResult compute_basin(const BasinJob& job, const analysis::PeriodicOrbit& orbit) {
  try {
    return analysis::basin_of_attraction(job.factory, orbit, job.options);
  } catch (const std::invalid_argument& e) {
    throw InputError(job.scenario.path.string() + ": [basin]: " + e.what());
  } catch (const std::runtime_error& e) {  // checkpoint problems
    throw RuntimeFailure(e.what());
  }
}

void load_basin_job(const BasinArguments& a, BasinJob& job) {
  const Scenario s = load_analysis_scenario(a, "basin");
  if (!s.basin)
    throw InputError(s.path.string() + ": missing table [basin] (axes, ranges, ...), needed by stride basin");
  job = make_basin_job(s, a.out_dir);
  if (a.threads) job.options.threads = *a.threads;
  if (a.checkpoint) job.options.checkpoint = a.checkpoint->string();
  job.options.on_progress = stderr_progress_bar();
}

analysis::PeriodicOrbit find_job_orbit(const BasinJob& job) {
  analysis::PeriodicOrbit o = solve_orbit(job.scenario, job.scenario.analysis->orbit);
  if (!o.converged) {
    throw RuntimeFailure(job.scenario.name + ": no periodic orbit to take the basin of: " + o.reason);
  }
  return o;
}

std::string write_basin_files(const BasinJob& job, const analysis::PeriodicOrbit& orbit,
                              const analysis::BasinResult& r, int ranks, bool timings,
                              const std::filesystem::path& python) {
  const Scenario& s = job.scenario;
  const analysis::BasinOptions& o = job.options;
  const std::vector<std::string>& names = s.basin->axis_names;
  make_output_dir(job.out_dir);
  const auto csv = job.out_dir / (s.name + "_basin.csv");
  const auto json_path = job.out_dir / (s.name + "_basin.json");
  const auto png = job.out_dir / (s.name + "_basin.png");
  try {
    analysis::write_basin_csv(r, csv, names);
  } catch (const std::runtime_error& e) {
    throw RuntimeFailure(e.what());
  }
  const long n = static_cast<long>(r.samples.size());
  const int threads = analysis::resolve_threads(o.threads);
  const double rate = r.wall_seconds > 0 ? static_cast<double>(r.computed) / r.wall_seconds : 0.0;
  {
    std::ofstream out = open_output(json_path);
    JsonWriter json(out);
    json.begin_object();
    write_header(json, s);
    json.key("orbit").begin_object();
    json.field("state", orbit.state)
        .field("chart_state", r.orbit_chart)
        .field("chart_names", s.analysis->chart_names);
    json.field("period", orbit.period);
    json.key("multipliers");
    write_complex(json, orbit.floquet.multipliers);
    json.field("spectral_radius", orbit.floquet.spectral_radius).field("verdict", orbit_verdict(orbit));
    json.end_object();
    json.key("options").begin_object();
    json.field("sampling", to_string(o.sampling));
    json.key("axes").begin_array();
    for (const int ax : o.axes) json.value(ax);
    json.end_array();
    json.field("axis_names", names);
    json.key("ranges").begin_array();
    for (size_t i = 0; i < o.lower.size(); ++i) json.value(hybrid::Vector{{o.lower[i], o.upper[i]}});
    json.end_array();
    if (o.sampling == analysis::BasinSampling::kGrid) {
      json.key("resolution").begin_array();
      for (const int x : o.resolution) json.value(x);
      json.end_array();
    } else {
      json.field("samples", o.samples);
      if (o.sampling == analysis::BasinSampling::kRandom) json.field("seed", static_cast<long>(o.seed));
    }
    json.field("steps", o.max_steps)
        .field("tolerance", o.tolerance)
        .field("divergence_bound", o.divergence_bound);
    json.end_object();
    json.field("samples", n).field("computed", r.computed).field("resumed", r.resumed);
    json.key("counts").begin_object();
    for (int c = 0; c < analysis::kSampleClassCount; ++c)
      json.field(to_string(static_cast<analysis::SampleClass>(c)), r.counts[static_cast<size_t>(c)]);
    json.end_object();
    json.field("basin_fraction", r.basin_fraction);
    json.key("extent").begin_object();
    json.field("valid", r.extent.valid);
    if (o.sampling == analysis::BasinSampling::kGrid) {
      json.field("axis", r.extent.axis).field("axis_name", names[static_cast<size_t>(o.line_axis)]);
      json.field("orbit", r.extent.orbit).field("offset", r.extent.offset);
      json.field("lo", r.extent.lo).field("hi", r.extent.hi);
      json.field("lo_outer", r.extent.lo_outer).field("hi_outer", r.extent.hi_outer);
      json.field("lo_bounded", !std::isnan(r.extent.lo_outer))
          .field("hi_bounded", !std::isnan(r.extent.hi_outer));
      json.field("relative_size", r.extent.relative_size);
      json.field("line_samples", r.extent.line_samples);
    }
    json.end_object();
    json.field("threads", threads).field("mpi_ranks", ranks);
    if (timings) json.field("wall_seconds", r.wall_seconds).field("samples_per_second", rate);
    json.field("csv", csv.filename().string()).field("figure", png.filename().string());
    json.end_object();
    close_output(out, json_path);
  }
  std::error_code ec;
  std::filesystem::remove(png, ec);
  return run_python_script(python.empty() ? python_interpreter() : python,
                           data_dir() / "scripts" / "plot_basin.py",
                           {csv.string(), json_path.string(), png.string()});
}

int finish_basin_job(const BasinJob& job, const analysis::PeriodicOrbit& orbit,
                     const analysis::BasinResult& r, int ranks) {
  const Scenario& s = job.scenario;
  const analysis::BasinOptions& o = job.options;
  const std::vector<std::string>& names = s.basin->axis_names;
  const std::string figure = write_basin_files(job, orbit, r, ranks, true);
  const long n = static_cast<long>(r.samples.size());
  const int threads = analysis::resolve_threads(o.threads);
  const double rate = r.wall_seconds > 0 ? static_cast<double>(r.computed) / r.wall_seconds : 0.0;

  std::ostringstream line;
  line << s.name << ": basin of " << n << " samples (" << r.computed << " computed, " << r.resumed
       << " from the checkpoint) in " << format_rounded(r.wall_seconds, 3) << " s ("
       << format_rounded(rate, 4) << " samples/s, ";
  if (ranks > 1) line << ranks << " MPI ranks x ";
  line << threads << (threads == 1 ? " thread" : " threads") << "):";
  bool first = true;
  for (int c = 0; c < analysis::kSampleClassCount; ++c) {
    if (r.counts[static_cast<size_t>(c)] == 0) continue;
    line << (first ? " " : ", ") << to_string(static_cast<analysis::SampleClass>(c)) << " "
         << r.counts[static_cast<size_t>(c)];
    first = false;
  }
  line << "; basin fraction " << format_rounded(r.basin_fraction, 6);
  if (r.extent.valid) {
    line << "; along " << names[static_cast<size_t>(o.line_axis)] << ": [" << format_rounded(r.extent.lo, 8)
         << ", " << format_rounded(r.extent.hi, 8) << "], s_B "
         << (std::isnan(r.extent.hi_outer) || std::isnan(r.extent.lo_outer) ? ">= " : "= ")
         << format_rounded(r.extent.relative_size, 6);
  } else if (o.sampling == analysis::BasinSampling::kGrid) {
    line << "; the grid point nearest the orbit did not converge";
  }
  if (!figure.empty()) line << " (figure skipped: " << figure << ")";
  std::cout << line.str() << "\n";
  return kExitOk;
}

int command_basin(const BasinArguments& args) {
  if (launched_by_mpirun()) return command_basin_mpi(args);
  return command_basin_serial(args);
}

int command_basin_serial(const BasinArguments& args) {
  BasinJob job;
  load_basin_job(args, job);
  make_output_dir(job.out_dir);
  const analysis::PeriodicOrbit orbit = find_job_orbit(job);
  const analysis::BasinResult result = compute_basin(job, orbit);
  return finish_basin_job(job, orbit, result, 1);
}

}  // namespace stride::cli
