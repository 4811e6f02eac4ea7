#include "analysis_output.hpp"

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
#include "error.hpp"
#include "json.hpp"
#include "mpi_basin.hpp"
#include "output.hpp"
#include "python_script.hpp"
#include "report.hpp"
#include "stride/analysis/continuation.hpp"
#include "stride/analysis/parallel.hpp"

namespace stride::cli {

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

}  // namespace stride::cli
