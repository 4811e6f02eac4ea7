// [analysis], [basin] and [continuation] of a scenario file: the Poincaré section, the orbit
// search, the basin sampling and the continuation parameter, checked against the built model.

#include <algorithm>
#include <limits>
#include <stdexcept>

#include "error.hpp"
#include "json.hpp"
#include "scenario.hpp"
#include "scenario_toml.hpp"

namespace stride::cli {

AnalysisConfig parse_analysis(const TomlTable& t, const Scenario& s) {
  const Diagnostics& diag = t.diagnostics();
  t.check_keys({"section_mode", "section_guard", "guess", "crossings", "max_time", "failure_guards",
                "chart_drop", "jacobian", "both_methods", "solver", "tolerance", "max_iterations",
                "line_search", "max_halvings"});
  AnalysisConfig a;
  a.line = t.line();
  const hybrid::HybridSystem& sys = *s.instance.system;
  std::vector<std::string> mode_names;
  for (const hybrid::Mode& m : sys.modes()) mode_names.push_back("'" + m.name + "'");
  const auto mode = t.string("section_mode");
  if (!mode) {
    diag.fail(t.line(), "[analysis] is missing the required key 'section_mode' (modes of '" + s.model +
                            "': " + join(mode_names) + ")");
  }
  int mode_index = -1;
  for (int i = 0; i < sys.num_modes(); ++i) {
    if (sys.mode(i).name == *mode) mode_index = i;
  }
  if (mode_index < 0) {
    diag.fail(t.line_of("section_mode"), "[analysis] section_mode: model '" + s.model + "' has no mode '" +
                                             *mode + "' (modes: " + join(mode_names) + ")");
  }
  const hybrid::Mode& m = sys.mode(mode_index);
  std::vector<std::string> guard_names;
  for (const hybrid::Guard& g : m.guards) guard_names.push_back("'" + g.name + "'");
  const auto guard = t.string("section_guard");
  if (!guard) {
    diag.fail(t.line(), "[analysis] is missing the required key 'section_guard' (guards of mode '" + m.name +
                            "': " + join(guard_names) + ")");
  }
  if (sys.guard_index(mode_index, *guard) < 0) {
    diag.fail(t.line_of("section_guard"), "[analysis] section_guard: mode '" + m.name + "' has no guard '" +
                                              *guard + "' (guards: " + join(guard_names) + ")");
  }
  a.section = analysis::Section::event(*mode, *guard);
  std::vector<std::string> names = s.instance.state_names;
  if (*mode != s.instance.initial_mode || static_cast<int>(names.size()) != m.dimension) {
    names.clear();
    for (int i = 0; i < m.dimension; ++i) names.push_back("x" + std::to_string(i));
  }
  const auto guess = t.number_array("guess");
  if (!guess) {
    diag.fail(t.line(), "[analysis] is missing the required key 'guess' (a state of mode '" + m.name +
                            "': " + join(names) + ")");
  }
  if (static_cast<int>(guess->size()) != m.dimension) {
    diag.fail(t.line_of("guess"), "[analysis] guess needs " + std::to_string(m.dimension) +
                                      " numbers (a state of mode '" + m.name + "': " + join(names) +
                                      "), got " + std::to_string(guess->size()));
  }
  a.guess = Eigen::Map<const hybrid::Vector>(guess->data(), static_cast<Eigen::Index>(guess->size()));

  constexpr long kIntMax = std::numeric_limits<int>::max();
  if (const auto v = t.integer("crossings", 1, 1000000)) a.poincare.crossings = static_cast<int>(*v);
  if (const auto v = t.number("max_time")) {
    if (!(*v > 0.0))
      t.bad_value("max_time", *t.find("max_time"), "must be > 0 [s], got " + format_number(*v));
    a.poincare.max_time = *v;
  }
  if (const auto list = t.string_array("failure_guards")) {
    for (const std::string& g : *list) {
      bool found = false;
      for (const hybrid::Mode& mm : sys.modes()) {
        for (const hybrid::Guard& gg : mm.guards) found = found || gg.name == g;
      }
      if (!found) {
        diag.fail(t.line_of("failure_guards"),
                  "[analysis] failure_guards: model '" + s.model + "' has no guard '" + g + "'");
      }
    }
    a.poincare.failure_guards = *list;
  }
  if (const auto v = t.integer("chart_drop", -1, m.dimension - 1))
    a.section.chart_drop = static_cast<int>(*v);
  if (const auto i = t.choice("jacobian", {"variational", "finite_differences"})) {
    a.orbit.jacobian =
        *i == 0 ? analysis::JacobianMethod::kVariational : analysis::JacobianMethod::kFiniteDifferences;
  }
  if (const auto i = t.choice("solver", {"stride", "kinsol"})) {
    a.orbit.solver = *i == 0 ? analysis::NewtonSolver::kStride : analysis::NewtonSolver::kKinsol;
  }
  if (const auto v = t.boolean("both_methods")) a.orbit.both_methods = *v;
  if (const auto v = t.boolean("line_search")) a.orbit.line_search = *v;
  if (const auto v = t.number("tolerance")) a.orbit.tolerance = *v;
  if (const auto v = t.integer("max_iterations", 1, kIntMax)) a.orbit.max_iterations = static_cast<int>(*v);
  if (const auto v = t.integer("max_halvings", 0, kIntMax)) a.orbit.max_halvings = static_cast<int>(*v);
  try {
    a.orbit.validate();
    analysis::PoincareOptions check = a.poincare;
    check.simulator = s.options;
    check.validate();
    // The chart's coordinate names: the state names without the one the chart drops at the guess.
    analysis::PoincareMap map(s.instance.system, a.section, check);
    const int drop = map.dropped_coordinate(a.guess);
    for (int i = 0; i < m.dimension; ++i) {
      if (i != drop) a.chart_names.push_back(names[static_cast<size_t>(i)]);
    }
  } catch (const std::invalid_argument& e) {
    diag.fail(t.line(), std::string("[analysis]: ") + e.what());
  }
  return a;
}

BasinConfig parse_basin(const TomlTable& t, const Scenario& s) {
  t.check_keys({"sampling", "axes", "ranges", "resolution", "samples", "seed", "steps", "tolerance",
                "divergence_bound", "line_axis", "threads"});
  BasinConfig b;
  b.line = t.line();
  analysis::BasinOptions& o = b.options;
  const std::vector<std::string>& chart = s.analysis->chart_names;
  const auto chart_dim = static_cast<long>(chart.size());
  if (const auto i = t.choice("sampling", {"grid", "random", "halton"})) {
    o.sampling = *i == 0   ? analysis::BasinSampling::kGrid
                 : *i == 1 ? analysis::BasinSampling::kRandom
                           : analysis::BasinSampling::kHalton;
  }
  // axes: chart coordinate indices or names.
  o.axes = {0};
  if (const toml::node* node = t.find("axes")) {
    if (!node->is_array() || node->as_array()->empty()) t.wrong_type("axes", *node, "a non-empty array");
    o.axes.clear();
    for (const toml::node& item : *node->as_array()) {
      if (item.is_string()) {
        const std::string name = item.as_string()->get();
        const auto it = std::find(chart.begin(), chart.end(), name);
        if (it == chart.end()) {
          t.bad_value("axes", item,
                      "names '" + name + "', which is not a chart coordinate (chart: " + join(chart) + ")");
        }
        o.axes.push_back(static_cast<int>(it - chart.begin()));
      } else {
        const long a = t.integer_value("axes", item, 0, std::numeric_limits<int>::max());
        if (a >= chart_dim) {
          t.bad_value("axes", item,
                      "lists chart coordinate " + std::to_string(a) +
                          ", which does not exist: the section has " + std::to_string(chart_dim) +
                          " chart coordinate(s) (" + join(chart) + ")");
        }
        o.axes.push_back(static_cast<int>(a));
      }
    }
  }
  for (const int a : o.axes) b.axis_names.push_back(chart[static_cast<size_t>(a)]);
  const toml::node* ranges = t.find("ranges");
  if (!ranges) t.bad_value("ranges", *t.table(), "is required: one [lower, upper] per axis");
  if (!ranges->is_array()) t.wrong_type("ranges", *ranges, "an array of [lower, upper] pairs");
  o.lower.clear();
  o.upper.clear();
  for (const toml::node& pair : *ranges->as_array()) {
    if (!pair.is_array() || pair.as_array()->size() != 2)
      t.wrong_type("ranges", pair, "an array of [lower, upper] pairs");
    o.lower.push_back(t.number_value("ranges", *pair.as_array()->get(0)));
    o.upper.push_back(t.number_value("ranges", *pair.as_array()->get(1)));
    if (!(o.lower.back() < o.upper.back())) {
      t.bad_value("ranges", pair,
                  "[" + format_number(o.lower.back()) + ", " + format_number(o.upper.back()) +
                      "] must have lower < upper");
    }
  }
  if (o.lower.size() != o.axes.size()) {
    t.bad_value("ranges", *ranges,
                "needs one [lower, upper] pair per axis: expected " + std::to_string(o.axes.size()) +
                    ", got " + std::to_string(o.lower.size()));
  }
  if (const auto r = t.integer_array("resolution", 2, 100000000)) {
    o.resolution.assign(r->begin(), r->end());
  } else {
    o.resolution.assign(o.axes.size(), 11);
  }
  if (o.sampling == analysis::BasinSampling::kGrid && o.resolution.size() != o.axes.size()) {
    t.bad_value("resolution", *t.find("resolution"),
                "needs one value per axis: expected " + std::to_string(o.axes.size()) + ", got " +
                    std::to_string(o.resolution.size()));
  }
  if (const auto v = t.integer("samples", 1, 100000000)) o.samples = *v;
  if (const auto v = t.integer("seed", 0, std::numeric_limits<long>::max()))
    o.seed = static_cast<std::uint64_t>(*v);
  if (const auto v = t.integer("steps", 1, 1000000)) o.max_steps = static_cast<int>(*v);
  if (const auto v = t.number("tolerance")) o.tolerance = *v;
  if (const auto v = t.number("divergence_bound")) o.divergence_bound = *v;
  if (const auto v = t.integer("line_axis", 0, static_cast<long>(o.axes.size()) - 1))
    o.line_axis = static_cast<int>(*v);
  if (const auto v = t.integer("threads", 0, 1024)) o.threads = static_cast<int>(*v);
  try {
    o.validate();
  } catch (const std::invalid_argument& e) {
    t.fail_table(e.what());
  }
  return b;
}

ContinuationConfig parse_continuation(const TomlTable& t, const Scenario& s, const models::ModelInfo& info) {
  t.check_keys({"parameter", "start", "stop", "steps"});
  ContinuationConfig c;
  c.line = t.line();
  const auto param = t.string("parameter");
  const std::string known = models::field_names(info.fields);
  if (!param)
    t.bad_value("parameter", *t.table(), "is required (parameters of '" + s.model + "': " + known + ")");
  const models::FieldInfo* field = models::find_field(info.fields, *param);
  if (field == nullptr) {
    t.bad_value("parameter", *t.find("parameter"),
                "'" + *param + "' is not a parameter of model '" + s.model + "' (parameters: " + known + ")");
  }
  if (field->integer) {
    t.bad_value(
        "parameter", *t.find("parameter"),
        "'" + *param + "' of model '" + s.model + "' is an integer; continuation needs a real parameter");
  }
  c.parameter = *param;
  const auto start = t.number("start");
  const auto stop = t.number("stop");
  if (!start || !stop) t.bad_value("start", *t.table(), "and stop are required (the parameter range)");
  c.options.start = *start;
  c.options.stop = *stop;
  if (const auto v = t.integer("steps", 1, 100000)) c.options.steps = static_cast<int>(*v);
  c.options.orbit = s.analysis->orbit;
  try {
    c.options.validate();
  } catch (const std::invalid_argument& e) {
    t.fail_table(e.what());
  }
  for (const double p : {c.options.start, c.options.stop}) {
    models::ParameterSet set = s.overrides;
    set[c.parameter] = p;
    try {
      info.make(models::merge_parameters(info, set));
    } catch (const std::exception& e) {
      t.bad_value(p == c.options.start ? "start" : "stop", *t.find(p == c.options.start ? "start" : "stop"),
                  "= " + format_number(p) + " is rejected by model '" + s.model + "': " + e.what());
    }
  }
  return c;
}

analysis::PoincareOptions poincare_options(const Scenario& scenario) {
  analysis::PoincareOptions o = scenario.analysis ? scenario.analysis->poincare : analysis::PoincareOptions{};
  o.simulator = scenario.options;
  return o;
}

}  // namespace stride::cli
