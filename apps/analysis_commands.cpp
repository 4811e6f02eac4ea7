#include "analysis_commands.hpp"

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

/// Loads the scenario of an analysis command and checks that it has [analysis].
Scenario load_analysis_scenario(const ScenarioArguments& a, std::string_view command) {
  if (a.backend) parse_backend(*a.backend);  // before reading the file
  Scenario s = load_scenario(a.scenario);
  if (a.backend) override_backend(s, *a.backend);
  if (!s.analysis) {
    throw InputError(s.path.string() +
                     ": missing table [analysis] (section_mode, section_guard, guess), needed by stride " +
                     std::string(command));
  }
  return s;
}

std::ofstream open_output(const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw RuntimeFailure("cannot write " + path.string());
  return out;
}

void close_output(std::ofstream& out, const std::filesystem::path& path) {
  out << "\n";
  out.close();
  if (!out) throw RuntimeFailure("error while writing " + path.string());
}

void write_matrix(JsonWriter& json, const hybrid::Matrix& m) {
  json.begin_array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) json.value(hybrid::Vector(m.row(i).transpose()));
  json.end_array();
}

void write_complex(JsonWriter& json, const Eigen::VectorXcd& v) {
  json.begin_array();
  for (Eigen::Index i = 0; i < v.size(); ++i) json.value(hybrid::Vector{{v[i].real(), v[i].imag()}});
  json.end_array();
}

std::string_view method_name(analysis::JacobianMethod m) {
  return m == analysis::JacobianMethod::kVariational ? "variational" : "finite_differences";
}

std::string_view verdict(const analysis::PeriodicOrbit& orbit) { return orbit_verdict(orbit); }

std::string multipliers_text(const Eigen::VectorXcd& v) {
  std::string out;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (i > 0) out += ", ";
    out += format_rounded(v[i].real(), 8);
    if (v[i].imag() != 0.0)
      out += (v[i].imag() > 0 ? "+" : "-") + format_rounded(std::abs(v[i].imag()), 8) + "i";
  }
  return out;
}

double relative_difference(const hybrid::Matrix& a, const hybrid::Matrix& b) {
  if (a.size() == 0 || b.size() == 0 || a.rows() != b.rows() || a.cols() != b.cols()) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  const double scale = std::max(b.lpNorm<Eigen::Infinity>(), 1e-300);
  return (a - b).lpNorm<Eigen::Infinity>() / scale;
}

void write_header(JsonWriter& json, const Scenario& s) {
  json.field("scenario", s.name).field("model", s.model);
  json.key("parameters").begin_object();
  for (const auto& [k, v] : s.parameters) json.field(k, v);
  json.end_object();
  json.field("solver", describe_solver(s.options));
  json.key("section").begin_object();
  json.field("mode", s.analysis->section.mode).field("guard", s.analysis->section.guard);
  json.field("crossings", s.analysis->poincare.crossings).field("max_time", s.analysis->poincare.max_time);
  json.field("failure_guards", s.analysis->poincare.failure_guards);
  json.end_object();
}

/// The orbit's fields (inside an open object).
void write_orbit_fields(JsonWriter& json, const Scenario& s, const analysis::PeriodicOrbit& o, bool floquet) {
  const AnalysisConfig& a = *s.analysis;
  json.field("converged", o.converged).field("reason", o.reason);
  json.field("iterations", o.iterations).field("map_evaluations", o.map_evaluations);
  json.field("chart_names", a.chart_names);
  json.field("guess", a.guess);
  json.field("state", o.state).field("chart_state", o.chart_state).field("period", o.period);
  json.field("jacobian", method_name(a.orbit.jacobian));
  json.key("monodromy");
  write_matrix(json, o.monodromy);
  if (o.full_monodromy.size() > 0) {
    json.key("full_monodromy");
    write_matrix(json, o.full_monodromy);
  }
  json.key("multipliers");
  write_complex(json, o.floquet.multipliers);
  json.field("spectral_radius", o.floquet.spectral_radius);
  json.field("verdict", verdict(o));
  if (o.monodromy_other.size() > 0) {
    const analysis::JacobianMethod other = a.orbit.jacobian == analysis::JacobianMethod::kVariational
                                               ? analysis::JacobianMethod::kFiniteDifferences
                                               : analysis::JacobianMethod::kVariational;
    json.key("monodromy_other").begin_object();
    json.field("method", method_name(other));
    json.key("matrix");
    write_matrix(json, o.monodromy_other);
    json.key("multipliers");
    write_complex(json, analysis::floquet_analysis(o.monodromy_other).multipliers);
    json.field("relative_difference", relative_difference(o.monodromy, o.monodromy_other));
    json.end_object();
  }
  if (floquet) {
    json.key("full_multipliers");
    write_complex(json, o.floquet.full_multipliers);
    json.field("trivial_index", o.floquet.trivial_index);
    json.field("digits_per_step", o.floquet.digits_per_step);
  }
  json.key("residual_history").begin_array();
  for (const double r : o.residual_history) json.value(r);
  json.end_array();
}

int orbit_command(const ScenarioArguments& a, bool floquet) {
  const std::string_view command = floquet ? "floquet" : "orbit";
  const Scenario s = load_analysis_scenario(a, command);
  const std::filesystem::path& out_dir = a.out_dir;
  make_output_dir(out_dir);
  analysis::OrbitOptions options = s.analysis->orbit;
  if (floquet) options.both_methods = true;
  const analysis::PeriodicOrbit o = solve_orbit(s, options);

  const auto path = out_dir / (s.name + (floquet ? "_floquet.json" : "_orbit.json"));
  std::ofstream out = open_output(path);
  JsonWriter json(out);
  json.begin_object();
  write_header(json, s);
  write_orbit_fields(json, s, o, floquet);
  json.end_object();
  close_output(out, path);

  if (!o.converged) {
    std::cerr << "stride: error: " << s.name << ": no periodic orbit: " << one_line(o.reason)
              << " (results written to " << path.string() << ")\n";
    return kExitRuntime;
  }
  std::ostringstream line;
  line << s.name << ": periodic orbit converged in " << o.iterations << " iterations (residual "
       << format_rounded(o.residual_history.empty() ? 0.0 : o.residual_history.back(), 3) << "), period "
       << format_rounded(o.period, 10) << " s, multipliers " << multipliers_text(o.floquet.multipliers)
       << " (" << method_name(s.analysis->orbit.jacobian) << ")";
  if (o.monodromy_other.size() > 0) {
    line << ", other method agrees to "
         << format_rounded(relative_difference(o.monodromy, o.monodromy_other), 2) << " relative";
  }
  line << ", spectral radius " << format_rounded(o.floquet.spectral_radius, 8) << ": " << verdict(o);
  std::cout << line.str() << "\n";
  return kExitOk;
}

std::string checkpoint_tag(const Scenario& s) {
  std::ostringstream tag;
  tag << "model=" << s.model;
  for (const auto& [k, v] : s.parameters) tag << ";" << k << "=" << format_number(v);
  tag << ";section=" << s.analysis->section.mode << "/" << s.analysis->section.guard;
  return tag.str();
}

}  // namespace

std::string_view orbit_verdict(const analysis::PeriodicOrbit& orbit) {
  if (!orbit.converged || orbit.floquet.multipliers.size() == 0) return "unknown";
  return orbit.floquet.stable ? "stable" : "unstable";
}

analysis::PeriodicOrbit solve_orbit(const Scenario& s, const analysis::OrbitOptions& options) {
  try {
    analysis::PoincareMap map(s.instance.system, s.analysis->section, poincare_options(s));
    return analysis::find_periodic_orbit(map, s.analysis->guess, options);
  } catch (const std::invalid_argument& e) {
    throw InputError(s.path.string() + ": [analysis]: " + e.what());
  }
}

const hybrid::Matrix& monodromy_by(const Scenario& s, const analysis::PeriodicOrbit& orbit,
                                   analysis::JacobianMethod method) {
  return s.analysis->orbit.jacobian == method ? orbit.monodromy : orbit.monodromy_other;
}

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

int command_orbit(const ScenarioArguments& args) { return orbit_command(args, false); }
int command_floquet(const ScenarioArguments& args) { return orbit_command(args, true); }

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
    json.field("spectral_radius", orbit.floquet.spectral_radius).field("verdict", verdict(orbit));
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

int command_continue(const ScenarioArguments& a) {
  const Scenario s = load_analysis_scenario(a, "continue");
  if (!s.continuation) {
    throw InputError(
        s.path.string() +
        ": missing table [continuation] (parameter, start, stop, steps), needed by stride continue");
  }
  const ContinuationConfig& c = *s.continuation;
  const std::filesystem::path& out_dir = a.out_dir;
  make_output_dir(out_dir);
  const models::ModelInfo& info = models::find_model(s.model);
  const analysis::SystemFamily family = [&](double p) {
    models::ParameterSet set = s.overrides;
    set[c.parameter] = p;
    return info.make(models::merge_parameters(info, set)).system;
  };
  analysis::ContinuationResult result;
  try {
    result = analysis::continue_orbit(family, s.analysis->section, poincare_options(s), s.analysis->guess,
                                      c.options);
  } catch (const std::invalid_argument& e) {
    throw InputError(s.path.string() + ": [continuation]: " + e.what());
  }

  const auto json_path = out_dir / (s.name + "_continuation.json");
  {
    std::ofstream out = open_output(json_path);
    JsonWriter json(out);
    json.begin_object();
    write_header(json, s);
    json.field("parameter", c.parameter).field("start", c.options.start).field("stop", c.options.stop);
    json.field("steps", c.options.steps).field("completed", result.completed).field("reason", result.reason);
    json.field("chart_names", s.analysis->chart_names);
    json.key("points").begin_array();
    for (const analysis::ContinuationPoint& p : result.points) {
      json.begin_object();
      json.field("parameter", p.parameter)
          .field("converged", p.orbit.converged)
          .field("reason", p.orbit.reason);
      json.field("state", p.orbit.state)
          .field("chart_state", p.orbit.chart_state)
          .field("period", p.orbit.period);
      json.key("multipliers");
      write_complex(json, p.orbit.floquet.multipliers);
      json.field("spectral_radius", p.orbit.floquet.spectral_radius).field("stable", p.orbit.floquet.stable);
      json.field("bifurcation", to_string(p.bifurcation));
      json.field("iterations", p.orbit.iterations);
      json.end_object();
    }
    json.end_array();
    json.end_object();
    close_output(out, json_path);
  }
  const auto csv_path = out_dir / (s.name + "_continuation.csv");
  {
    std::ofstream out = open_output(csv_path);
    const int dim =
        s.instance.system->mode(s.instance.system->mode_index(s.analysis->section.mode)).dimension;
    std::vector<std::string> names = s.instance.state_names;
    if (static_cast<int>(names.size()) != dim || s.analysis->section.mode != s.instance.initial_mode) {
      names.clear();
      for (int i = 0; i < dim; ++i) names.push_back("x" + std::to_string(i));
    }
    out << c.parameter;
    for (const std::string& nm : names) out << "," << nm;
    out << ",period,spectral_radius,stable,bifurcation,converged";
    for (const analysis::ContinuationPoint& p : result.points) {
      out << "\n" << format_number(p.parameter);
      for (int i = 0; i < dim; ++i)
        out << "," << (i < p.orbit.state.size() ? format_number(p.orbit.state[i]) : "");
      out << "," << format_number(p.orbit.period) << "," << format_number(p.orbit.floquet.spectral_radius)
          << "," << (p.orbit.floquet.stable ? 1 : 0) << "," << to_string(p.bifurcation) << ","
          << (p.orbit.converged ? 1 : 0);
    }
    close_output(out, csv_path);
  }

  int bifurcations = 0;
  std::string where;
  for (const analysis::ContinuationPoint& p : result.points) {
    if (p.bifurcation == analysis::Bifurcation::kNone) continue;
    ++bifurcations;
    where += (where.empty() ? "" : ", ") + std::string(to_string(p.bifurcation)) + " at " + c.parameter +
             " = " + format_rounded(p.parameter, 8);
  }
  if (!result.completed) {
    std::cerr << "stride: error: " << s.name << ": continuation stopped after " << result.points.size()
              << " of " << c.options.steps + 1 << " points: " << one_line(result.reason)
              << " (results written to " << json_path.string() << ")\n";
    return kExitRuntime;
  }
  double rmin = std::numeric_limits<double>::infinity(), rmax = 0.0;
  for (const auto& p : result.points) {
    rmin = std::min(rmin, p.orbit.floquet.spectral_radius);
    rmax = std::max(rmax, p.orbit.floquet.spectral_radius);
  }
  std::cout << s.name << ": continuation in " << c.parameter << " from " << format_number(c.options.start)
            << " to " << format_number(c.options.stop) << ": " << result.points.size()
            << " orbits, spectral radius " << format_rounded(rmin, 6) << " .. " << format_rounded(rmax, 6)
            << "; "
            << (bifurcations == 0 ? std::string("no bifurcation")
                                  : std::to_string(bifurcations) + " bifurcation(s): " + where)
            << "\n";
  return kExitOk;
}

}  // namespace stride::cli
