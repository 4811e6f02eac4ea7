#include "scenario.hpp"

#include <toml++/toml.h>

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "claims.hpp"
#include "error.hpp"
#include "json.hpp"
#include "scenario_toml.hpp"
#include "study.hpp"

namespace stride::cli {
namespace {

/// Rows a scenario may ask for (t_end / sample_dt): keeps a typo from filling the disk.
constexpr double kMaxSamples = 1e7;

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
                                  std::string(toml_type_name(node.type())));
    }
  }
  const TomlTable scenario(diag, "scenario", doc.get_as<toml::table>("scenario"));
  const TomlTable parameters(diag, "parameters", doc.get_as<toml::table>("parameters"));
  const TomlTable solver(diag, "solver", doc.get_as<toml::table>("solver"));
  const TomlTable output(diag, "output", doc.get_as<toml::table>("output"));
  const TomlTable report(diag, "report", doc.get_as<toml::table>("report"));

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

  // [parameters]: numbers, each a field of the model's schema.
  if (parameters.present()) {
    for (auto&& [key, node] : *parameters.table()) {
      const std::string name(key.str());
      if (models::find_field(info->fields, name) == nullptr) {
        diag.fail(key.source(), "unknown parameter '" + name + "' of model '" + s.model +
                                    "' (parameters: " + models::field_names(info->fields) + ")");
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

  // The values against the schema's bounds (e.g. restitution in [0, 1]), then the model's own
  // checks while it is built: both become input errors at the [parameters] table.
  const long parameters_line = parameters.present() ? parameters.line() : scenario.line();
  try {
    s.parameters = models::merge_parameters(*info, s.overrides);
  } catch (const std::invalid_argument& e) {
    diag.fail(parameters_line, std::string("[parameters] ") + e.what());
  }
  try {
    s.instance = info->make(s.parameters);
  } catch (const std::exception& e) {
    diag.fail(parameters_line, "[parameters]: model '" + s.model + "' rejected the parameters: " + e.what());
  }
  validate_options(s, diag, solver.present() ? solver.line() : 0);

  // [analysis], [basin], [continuation]
  const TomlTable analysis_table(diag, "analysis", doc.get_as<toml::table>("analysis"));
  const TomlTable basin_table(diag, "basin", doc.get_as<toml::table>("basin"));
  const TomlTable continuation_table(diag, "continuation", doc.get_as<toml::table>("continuation"));
  if (analysis_table.present()) s.analysis = parse_analysis(analysis_table, s);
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
  const TomlTable study_table(diag, "study", doc.get_as<toml::table>("study"));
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
