#include "scenario.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "claims.hpp"
#include "error.hpp"
#include "json.hpp"
#include "study.hpp"

namespace stride::cli {
namespace {

/// Rows a scenario may ask for (t_end / sample_dt): keeps a typo from filling the disk.
constexpr double kMaxSamples = 1e7;

std::string_view type_name(toml::node_type type) {
  switch (type) {
    case toml::node_type::table:
      return "table";
    case toml::node_type::array:
      return "array";
    case toml::node_type::string:
      return "string";
    case toml::node_type::integer:
      return "integer";
    case toml::node_type::floating_point:
      return "float";
    case toml::node_type::boolean:
      return "boolean";
    case toml::node_type::date:
      return "date";
    case toml::node_type::time:
      return "time";
    case toml::node_type::date_time:
      return "date-time";
    default:
      return "nothing";
  }
}

/// Builds the one-line diagnostics "<file>: line N: <message>".
class Diagnostics {
 public:
  explicit Diagnostics(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const toml::source_region& where, const std::string& message) const {
    fail(static_cast<long>(where.begin.line), message);
  }
  [[noreturn]] void fail(long line, const std::string& message) const {
    std::string text = file_ + ": ";
    if (line > 0) text += "line " + std::to_string(line) + ": ";
    throw InputError(one_line(text + message));
  }
  [[noreturn]] void fail(const std::string& message) const { fail(0L, message); }

 private:
  std::string file_;
};

/// A TOML table of the scenario together with its name, for typed and checked look-ups.
class Section {
 public:
  Section(const Diagnostics& diag, std::string name, const toml::table* table)
      : diag_(diag), name_(std::move(name)), table_(table) {}

  [[nodiscard]] bool present() const { return table_ != nullptr; }
  [[nodiscard]] long line() const { return table_ ? static_cast<long>(table_->source().begin.line) : 0; }
  [[nodiscard]] const toml::table* table() const { return table_; }
  [[nodiscard]] const std::string& name() const { return name_; }

  /// Fails on any key not in `allowed`, listing the allowed ones.
  void check_keys(std::initializer_list<std::string_view> allowed) const {
    if (!table_) return;
    for (auto&& [key, node] : *table_) {
      bool ok = false;
      for (const std::string_view a : allowed) ok = ok || key.str() == a;
      if (!ok) {
        std::string list;
        for (const std::string_view a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        diag_.fail(key.source(),
                   "unknown key '" + std::string(key.str()) + "' in [" + name_ + "] (allowed: " + list + ")");
      }
    }
  }

  [[nodiscard]] const toml::node* find(std::string_view key) const {
    return table_ ? table_->get(key) : nullptr;
  }

  [[noreturn]] void wrong_type(std::string_view key, const toml::node& node,
                               std::string_view expected) const {
    diag_.fail(node.source(), "[" + name_ + "] " + std::string(key) + " must be " + std::string(expected) +
                                  ", got " + std::string(type_name(node.type())));
  }

  [[noreturn]] void bad_value(std::string_view key, const toml::node& node, const std::string& why) const {
    diag_.fail(node.source(), "[" + name_ + "] " + std::string(key) + " " + why);
  }

  [[nodiscard]] std::optional<std::string> string(std::string_view key) const {
    const toml::node* node = find(key);
    if (!node) return std::nullopt;
    if (!node->is_string()) wrong_type(key, *node, "a string");
    return node->as_string()->get();
  }

  /// A finite number (TOML integer or float).
  [[nodiscard]] std::optional<double> number(std::string_view key) const {
    const toml::node* node = find(key);
    if (!node) return std::nullopt;
    return number_value(key, *node);
  }

  [[nodiscard]] double number_value(std::string_view key, const toml::node& node) const {
    double v = 0.0;
    if (node.is_integer()) {
      v = static_cast<double>(node.as_integer()->get());
    } else if (node.is_floating_point()) {
      v = node.as_floating_point()->get();
    } else {
      wrong_type(key, node, "a number");
    }
    if (!std::isfinite(v)) bad_value(key, node, "must be finite, got " + format_number(v));
    return v;
  }

  /// An integer in [lo, hi]; a float with an integral value (1e5) is accepted.
  [[nodiscard]] std::optional<long> integer(std::string_view key, long lo, long hi) const {
    const toml::node* node = find(key);
    if (!node) return std::nullopt;
    double v = 0.0;
    if (node->is_integer()) {
      const auto i = node->as_integer()->get();
      if (i < lo || i > hi) {
        bad_value(
            key, *node,
            "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(i));
      }
      return static_cast<long>(i);
    }
    if (!node->is_floating_point()) wrong_type(key, *node, "an integer");
    v = node->as_floating_point()->get();
    if (!std::isfinite(v) || v != std::floor(v)) {
      bad_value(key, *node, "must be an integer, got " + format_number(v));
    }
    if (v < static_cast<double>(lo) || v > static_cast<double>(hi)) {
      bad_value(
          key, *node,
          "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + format_number(v));
    }
    return static_cast<long>(v);
  }

  [[nodiscard]] std::optional<std::vector<std::string>> string_array(std::string_view key) const {
    const toml::node* node = find(key);
    if (!node) return std::nullopt;
    if (!node->is_array()) wrong_type(key, *node, "an array of strings");
    std::vector<std::string> out;
    for (const toml::node& item : *node->as_array()) {
      if (!item.is_string()) wrong_type(key, item, "an array of strings");
      out.push_back(item.as_string()->get());
    }
    return out;
  }

  /// Fails at the table's line: "[name]: why".
  [[noreturn]] void fail_table(const std::string& why) const {
    diag_.fail(line(), "[" + name_ + "]: " + why);
  }

  [[nodiscard]] std::optional<bool> boolean(std::string_view key) const {
    const toml::node* node = find(key);
    if (!node) return std::nullopt;
    if (!node->is_boolean()) wrong_type(key, *node, "a boolean (true or false)");
    return node->as_boolean()->get();
  }

  /// An array of finite numbers.
  [[nodiscard]] std::optional<std::vector<double>> number_array(std::string_view key) const {
    const toml::node* node = find(key);
    if (!node) return std::nullopt;
    if (!node->is_array()) wrong_type(key, *node, "an array of numbers");
    std::vector<double> out;
    for (const toml::node& item : *node->as_array()) out.push_back(number_value(key, item));
    return out;
  }

  /// An integer in [lo, hi] from a TOML node (a float with an integral value is accepted).
  [[nodiscard]] long integer_value(std::string_view key, const toml::node& node, long lo, long hi) const {
    double v = 0.0;
    if (node.is_integer()) {
      const auto i = node.as_integer()->get();
      if (i < lo || i > hi) {
        bad_value(
            key, node,
            "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(i));
      }
      return static_cast<long>(i);
    }
    if (!node.is_floating_point()) wrong_type(key, node, "an integer");
    v = node.as_floating_point()->get();
    if (!std::isfinite(v) || v != std::floor(v))
      bad_value(key, node, "must be an integer, got " + format_number(v));
    if (v < static_cast<double>(lo) || v > static_cast<double>(hi)) {
      bad_value(
          key, node,
          "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + format_number(v));
    }
    return static_cast<long>(v);
  }

  /// An integer, or an array of integers, each in [lo, hi].
  [[nodiscard]] std::optional<std::vector<long>> integer_array(std::string_view key, long lo, long hi) const {
    const toml::node* node = find(key);
    if (!node) return std::nullopt;
    std::vector<long> out;
    if (!node->is_array()) {
      out.push_back(integer_value(key, *node, lo, hi));
      return out;
    }
    for (const toml::node& item : *node->as_array()) out.push_back(integer_value(key, item, lo, hi));
    return out;
  }

  /// One of `choices`; returns its index.
  [[nodiscard]] std::optional<size_t> choice(std::string_view key,
                                             std::initializer_list<std::string_view> choices) const {
    const auto text = string(key);
    if (!text) return std::nullopt;
    size_t index = 0;
    std::string list;
    for (const std::string_view c : choices) {
      if (*text == c) return index;
      ++index;
      list += (list.empty() ? "'" : " | '") + std::string(c) + "'";
    }
    bad_value(key, *find(key), "must be " + list + ", got '" + *text + "'");
  }

 private:
  const Diagnostics& diag_;
  std::string name_;
  const toml::table* table_;
};

bool valid_file_name(std::string_view name) {
  if (name.empty() || name.size() > 100 || name.front() == '.') return false;
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
                    c == '-' || c == '.';
    if (!ok) return false;
  }
  return true;
}

std::string read_file(const std::filesystem::path& path, const Diagnostics& diag) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) diag.fail("cannot open scenario file: no such file");
  if (std::filesystem::is_directory(status)) diag.fail("cannot open scenario file: it is a directory");
  if (!std::filesystem::is_regular_file(status)) diag.fail("cannot open scenario file: not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) diag.fail("cannot open scenario file for reading");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) diag.fail("error while reading the scenario file");
  return text.str();
}

void parse_solver(const Section& solver, hybrid::SimulatorOptions& o) {
  solver.check_keys({"backend", "method", "linear_solver", "band_upper", "band_lower", "stepper", "rtol",
                     "atol", "max_step", "initial_step", "max_steps_per_segment", "max_events",
                     "zeno_min_interval", "zeno_event_count", "simultaneity_tolerance", "rearm_tolerance"});
  if (const auto i = solver.choice("backend", {"cvode", "odeint"})) {
    o.backend = *i == 0 ? hybrid::Backend::kCvode : hybrid::Backend::kOdeint;
  }
  if (const auto i = solver.choice("method", {"bdf", "adams"})) {
    o.cvode_method = *i == 0 ? hybrid::CvodeMethod::kBdf : hybrid::CvodeMethod::kAdams;
  }
  if (const auto i = solver.choice("linear_solver", {"dense", "banded", "klu"})) {
    o.linear_solver = *i == 0   ? hybrid::LinearSolver::kDense
                      : *i == 1 ? hybrid::LinearSolver::kBanded
                                : hybrid::LinearSolver::kKlu;
  }
  if (const auto i = solver.choice("stepper", {"dopri5", "rosenbrock4"})) {
    o.odeint_stepper = *i == 0 ? hybrid::OdeintStepper::kDormandPrince5 : hybrid::OdeintStepper::kRosenbrock4;
  }
  constexpr long kIntMax = std::numeric_limits<int>::max();
  if (const auto v = solver.integer("band_upper", 0, kIntMax)) o.band_upper = static_cast<int>(*v);
  if (const auto v = solver.integer("band_lower", 0, kIntMax)) o.band_lower = static_cast<int>(*v);
  if (const auto v = solver.number("rtol")) o.rtol = *v;
  if (const auto v = solver.number("atol")) o.atol = *v;
  if (const auto v = solver.number("max_step")) o.max_step = *v;
  if (const auto v = solver.number("initial_step")) o.initial_step = *v;
  if (const auto v = solver.integer("max_steps_per_segment", 1, std::numeric_limits<long>::max())) {
    o.max_steps_per_segment = *v;
  }
  if (const auto v = solver.integer("max_events", 1, kIntMax)) o.max_events = static_cast<int>(*v);
  if (const auto v = solver.number("zeno_min_interval")) o.zeno_min_interval = *v;
  if (const auto v = solver.integer("zeno_event_count", 1, kIntMax))
    o.zeno_event_count = static_cast<int>(*v);
  if (const auto v = solver.number("simultaneity_tolerance")) o.simultaneity_tolerance = *v;
  if (const auto v = solver.number("rearm_tolerance")) o.rearm_tolerance = *v;
}

void validate_options(const Scenario& s, const Diagnostics& diag, long solver_line) {
  try {
    s.options.validate();
  } catch (const std::invalid_argument& e) {
    diag.fail(solver_line, std::string("[solver]: ") + e.what());
  }
  if (s.options.linear_solver == hybrid::LinearSolver::kKlu && s.options.backend == hybrid::Backend::kCvode &&
      s.options.cvode_method == hybrid::CvodeMethod::kBdf) {
    const hybrid::HybridSystem& sys = *s.instance.system;
    for (const hybrid::Mode& mode : sys.modes()) {
      if (!mode.flow.has_sparsity()) {
        diag.fail(solver_line, "[solver] linear_solver = \"klu\" needs a sparsity pattern, but mode '" +
                                   mode.name + "' of model '" + s.model +
                                   "' has none; use \"dense\" or \"banded\"");
      }
    }
  }
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& i : items) out += (out.empty() ? "" : ", ") + i;
  return out;
}

long line_of(const Section& table, std::string_view key) {
  const toml::node* node = table.find(key);
  return node ? static_cast<long>(node->source().begin.line) : table.line();
}

AnalysisConfig parse_analysis(const Section& t, const Scenario& s, const Diagnostics& diag) {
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
    diag.fail(line_of(t, "section_mode"), "[analysis] section_mode: model '" + s.model + "' has no mode '" +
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
    diag.fail(line_of(t, "section_guard"), "[analysis] section_guard: mode '" + m.name + "' has no guard '" +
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
    diag.fail(line_of(t, "guess"), "[analysis] guess needs " + std::to_string(m.dimension) +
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
        diag.fail(line_of(t, "failure_guards"),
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

BasinConfig parse_basin(const Section& t, const Scenario& s) {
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

ContinuationConfig parse_continuation(const Section& t, const Scenario& s, const models::ModelInfo& info) {
  t.check_keys({"parameter", "start", "stop", "steps"});
  ContinuationConfig c;
  c.line = t.line();
  const auto param = t.string("parameter");
  std::string known;
  for (const auto& [k, v] : info.defaults) known += (known.empty() ? "" : ", ") + k;
  if (!param)
    t.bad_value("parameter", *t.table(), "is required (parameters of '" + s.model + "': " + known + ")");
  if (!info.defaults.contains(*param)) {
    t.bad_value("parameter", *t.find("parameter"),
                "'" + *param + "' is not a parameter of model '" + s.model + "' (parameters: " + known + ")");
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

}  // namespace

Scenario load_scenario(const std::filesystem::path& path) {
  const Diagnostics diag(path.string());
  const std::string text = read_file(path, diag);

  toml::table doc;
  try {
    doc = toml::parse(text, path.string());
  } catch (const toml::parse_error& e) {
    diag.fail(e.source(), "TOML syntax error: " + std::string(e.description()));
  }

  Scenario s;
  s.path = path;
  for (auto&& [key, node] : doc) {
    const std::string_view k = key.str();
    if (k != "scenario" && k != "parameters" && k != "solver" && k != "output" && k != "report" &&
        k != "analysis" && k != "basin" && k != "continuation" && k != "study") {
      diag.fail(key.source(), "unknown " + std::string(node.is_table() ? "table [" : "top-level key '") +
                                  std::string(k) + (node.is_table() ? "]" : "'") +
                                  " (expected tables [scenario], [parameters], [solver], [output], [report], "
                                  "[analysis], [basin], [continuation], [study])");
    }
    if (!node.is_table()) {
      diag.fail(key.source(), "'" + std::string(k) + "' must be a table [" + std::string(k) + "], got " +
                                  std::string(type_name(node.type())));
    }
  }
  const Section scenario(diag, "scenario", doc.get_as<toml::table>("scenario"));
  const Section parameters(diag, "parameters", doc.get_as<toml::table>("parameters"));
  const Section solver(diag, "solver", doc.get_as<toml::table>("solver"));
  const Section output(diag, "output", doc.get_as<toml::table>("output"));
  const Section report(diag, "report", doc.get_as<toml::table>("report"));

  // [scenario]
  if (!scenario.present()) diag.fail("missing table [scenario] (with at least model and t_end)");
  scenario.check_keys({"name", "model", "t_end", "description"});
  s.name = scenario.string("name").value_or(path.stem().string());
  if (!valid_file_name(s.name)) {
    const toml::node* node = scenario.find("name");
    diag.fail(node ? static_cast<long>(node->source().begin.line) : scenario.line(),
              "[scenario] name '" + s.name +
                  "' is not usable in file names (letters, digits, '_', '-', '.'; not starting with '.')");
  }
  const auto model = scenario.string("model");
  if (!model) diag.fail(scenario.line(), "[scenario] is missing the required key 'model'");
  s.model = *model;
  const models::ModelInfo* info = nullptr;
  try {
    info = &models::find_model(s.model);
  } catch (const std::invalid_argument& e) {
    diag.fail(scenario.find("model")->source(), std::string("[scenario] ") + e.what());
  }
  const auto t_end = scenario.number("t_end");
  if (!t_end) diag.fail(scenario.line(), "[scenario] is missing the required key 't_end' (end time in s)");
  if (!(*t_end > 0.0)) {
    scenario.bad_value("t_end", *scenario.find("t_end"),
                       "must be > 0 (the run starts at t = 0), got " + format_number(*t_end));
  }
  s.t_end = *t_end;
  s.description = scenario.string("description").value_or("");

  // [parameters]
  if (parameters.present()) {
    for (auto&& [key, node] : *parameters.table()) {
      const std::string name(key.str());
      if (!info->defaults.contains(name)) {
        std::string known;
        for (const auto& [k, v] : info->defaults) known += (known.empty() ? "" : ", ") + k;
        diag.fail(key.source(),
                  "unknown parameter '" + name + "' of model '" + s.model + "' (parameters: " + known + ")");
      }
      s.overrides[name] = parameters.number_value(name, node);
    }
  }

  // [solver]
  parse_solver(solver, s.options);

  // [output]
  output.check_keys({"sample_dt"});
  s.sample_dt = output.number("sample_dt").value_or(s.t_end / 1000.0);
  if (!(s.sample_dt > 0.0)) {
    output.bad_value("sample_dt", *output.find("sample_dt"),
                     "must be > 0, got " + format_number(s.sample_dt));
  }
  if (s.t_end / s.sample_dt > kMaxSamples) {
    diag.fail(output.present() ? output.line() : scenario.line(),
              "[output] sample_dt = " + format_number(s.sample_dt) + " with t_end = " +
                  format_number(s.t_end) + " would write more than 1e7 rows; choose a larger sample_dt");
  }

  // [report]
  report.check_keys({"claims"});
  s.claims = report.string_array("claims").value_or(std::vector<std::string>{});
  if (const toml::node* claims_node = report.find("claims")) {
    const toml::array& items = *claims_node->as_array();
    for (size_t i = 0; i < s.claims.size(); ++i) {
      const ClaimDefinition* claim = find_claim(s.claims[i]);
      const long line = static_cast<long>(items[i].source().begin.line);
      if (!claim) {
        diag.fail(line, "[report] unknown claim '" + s.claims[i] + "' (known: " + known_claim_ids() + ")");
      }
      if (claim->model != s.model) {
        diag.fail(line, "[report] claim '" + s.claims[i] + "' is about model '" + claim->model + "', not '" +
                            s.model + "'");
      }
      for (size_t j = 0; j < i; ++j) {
        if (s.claims[j] == s.claims[i])
          diag.fail(line, "[report] claim '" + s.claims[i] + "' is listed twice");
      }
    }
  }

  // Build the model: the model's own checks (e.g. restitution in [0, 1]) become input errors.
  try {
    s.parameters = models::merge_parameters(*info, s.overrides);
    s.instance = info->make(s.parameters);
  } catch (const std::exception& e) {
    diag.fail(parameters.present() ? parameters.line() : scenario.line(),
              "[parameters]: model '" + s.model + "' rejected the parameters: " + e.what());
  }
  validate_options(s, diag, solver.present() ? solver.line() : 0);

  // [analysis], [basin], [continuation]
  const Section analysis_table(diag, "analysis", doc.get_as<toml::table>("analysis"));
  const Section basin_table(diag, "basin", doc.get_as<toml::table>("basin"));
  const Section continuation_table(diag, "continuation", doc.get_as<toml::table>("continuation"));
  if (analysis_table.present()) s.analysis = parse_analysis(analysis_table, s, diag);
  if (basin_table.present()) {
    if (!s.analysis)
      diag.fail(basin_table.line(), "[basin] needs an [analysis] table (the section and the orbit)");
    s.basin = parse_basin(basin_table, s);
  }
  if (continuation_table.present()) {
    if (!s.analysis) {
      diag.fail(continuation_table.line(),
                "[continuation] needs an [analysis] table (the section and the orbit)");
    }
    s.continuation = parse_continuation(continuation_table, s, *info);
  }

  // [study]
  const Section study_table(diag, "study", doc.get_as<toml::table>("study"));
  if (study_table.present()) {
    StudyConfig study;
    study.line = study_table.line();
    const auto name = study_table.string("name");
    if (!name)
      diag.fail(study.line, "[study] is missing the required key 'name' (known: " + known_studies() + ")");
    const StudyInfo* info_study = find_study(*name);
    if (!info_study)
      diag.fail(study_table.find("name")->source(),
                "[study] unknown study '" + one_line(*name) + "' (known: " + known_studies() + ")");
    if (!info_study->accepts(s.model))
      diag.fail(study_table.find("name")->source(), "[study] '" + *name + "' does not apply to model '" +
                                                        s.model + "' (" + info_study->models + ")");
    study.name = *name;
    study.options = info_study->defaults;
    for (auto&& [key, node] : *study_table.table()) {
      const std::string k(key.str());
      if (k == "name") continue;
      if (!study.options.contains(k)) {
        std::string allowed = "name";
        for (const auto& [option, value] : info_study->defaults) allowed += ", " + option;
        diag.fail(key.source(), "unknown key '" + k + "' in [study] (allowed: " + allowed + ")");
      }
      study.options[k] = *study_table.number(k);
    }
    if (info_study->validate) {
      try {
        info_study->validate(study.options);
      } catch (const std::invalid_argument& e) {
        diag.fail(study.line, std::string("[study] ") + e.what());
      }
    }
    s.study = std::move(study);
  }
  return s;
}

analysis::PoincareOptions poincare_options(const Scenario& scenario) {
  analysis::PoincareOptions o = scenario.analysis ? scenario.analysis->poincare : analysis::PoincareOptions{};
  o.simulator = scenario.options;
  return o;
}

hybrid::Backend parse_backend(std::string_view name) {
  if (name == "cvode") return hybrid::Backend::kCvode;
  if (name == "odeint") return hybrid::Backend::kOdeint;
  throw InputError("unknown backend '" + one_line(name) + "' (expected 'cvode' or 'odeint')");
}

void override_backend(Scenario& scenario, std::string_view backend) {
  scenario.options.backend = parse_backend(backend);
  validate_options(scenario, Diagnostics(scenario.path.string()), 0);
}

std::string_view backend_name(hybrid::Backend backend) {
  return backend == hybrid::Backend::kCvode ? "cvode" : "odeint";
}

std::string_view method_name(hybrid::CvodeMethod method) {
  return method == hybrid::CvodeMethod::kBdf ? "bdf" : "adams";
}

std::string_view linear_solver_name(hybrid::LinearSolver solver) {
  switch (solver) {
    case hybrid::LinearSolver::kDense:
      return "dense";
    case hybrid::LinearSolver::kBanded:
      return "banded";
    case hybrid::LinearSolver::kKlu:
      return "klu";
  }
  return "?";
}

std::string_view stepper_name(hybrid::OdeintStepper stepper) {
  return stepper == hybrid::OdeintStepper::kDormandPrince5 ? "dopri5" : "rosenbrock4";
}

std::string describe_solver(const hybrid::SimulatorOptions& o) {
  std::string text(backend_name(o.backend));
  if (o.backend == hybrid::Backend::kCvode) {
    text += " " + std::string(method_name(o.cvode_method));
    if (o.cvode_method == hybrid::CvodeMethod::kBdf)
      text += "/" + std::string(linear_solver_name(o.linear_solver));
  } else {
    text += " " + std::string(stepper_name(o.odeint_stepper));
  }
  text += ", rtol " + format_number(o.rtol) + ", atol " + format_number(o.atol);
  if (o.max_step > 0.0) text += ", max_step " + format_number(o.max_step);
  text += ", max_events " + std::to_string(o.max_events);
  return text;
}

std::string_view scenario_format_help() {
  return R"(Scenario files are TOML:
  [scenario]
  name = "bouncing_ball"           # output file prefix (default: the file name's stem)
  model = "classic.bouncing_ball"  # registry name (see `stride models`), required
  t_end = 5.0                      # end time [s], > 0, required; the run starts at t = 0
  description = "..."
  [parameters]                     # overrides of the model's defaults (numbers only)
  restitution = 0.8
  [solver]                         # all optional
  backend = "cvode"                # "cvode" | "odeint"
  method = "bdf"                   # cvode: "bdf" | "adams"
  linear_solver = "dense"          # cvode bdf: "dense" | "banded" | "klu"
  band_upper = 3                   # with "banded"
  band_lower = 3
  stepper = "dopri5"               # odeint: "dopri5" | "rosenbrock4"
  rtol = 1e-10
  atol = 1e-12
  max_step = 0.0                   # 0: unlimited
  initial_step = 0.0               # 0: chosen by the integrator
  max_steps_per_segment = 500000
  max_events = 100000
  zeno_min_interval = 1e-9         # Zeno: zeno_event_count events closer than this [s]
  zeno_event_count = 8
  simultaneity_tolerance = 1e-10
  rearm_tolerance = 1e-9
  [output]
  sample_dt = 0.01                 # trajectory sampling step [s] (default t_end/1000)
  [report]                         # optional: claims this scenario feeds in `stride report`
  claims = ["classic.bouncing_ball.impact_time_1"]
  [analysis] [basin] [continuation] # the Poincaré section, orbit, basin and continuation
                                   # settings of stride orbit|floquet|basin|continue
                                   # (see `stride orbit --help`)
Unknown tables, keys and parameters are errors.
)";
}

}  // namespace stride::cli
