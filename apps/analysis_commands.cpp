#include "analysis_commands.hpp"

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

int command_orbit(const ScenarioArguments& args) { return orbit_command(args, false); }
int command_floquet(const ScenarioArguments& args) { return orbit_command(args, true); }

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
