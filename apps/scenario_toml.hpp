#pragma once
/// \file scenario_toml.hpp
/// Typed, checked look-ups in the TOML tables of a scenario file, with one-line diagnostics
/// "<file>: line N: <message>" (InputError). Shared by the parsers of scenario.cpp,
/// scenario_solver.cpp and scenario_analysis.cpp; not part of the scenario API.

#include <toml++/toml.h>

#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "scenario.hpp"

namespace stride::cli {

/// TOML's name of a node type ("table", "string", "float", ...), for messages.
std::string_view toml_type_name(toml::node_type type);

/// Builds the one-line diagnostics "<file>: line N: <message>" and throws them as InputError.
class Diagnostics {
 public:
  explicit Diagnostics(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const toml::source_region& where, const std::string& message) const;
  /// `line` 0: no line is known.
  [[noreturn]] void fail(long line, const std::string& message) const;
  [[noreturn]] void fail(const std::string& message) const { fail(0L, message); }

 private:
  std::string file_;
};

/// A TOML table of the scenario together with its name, for typed and checked look-ups. Every
/// look-up returns nullopt for a missing key and fails (InputError) for a present key of the
/// wrong type or value.
class TomlTable {
 public:
  TomlTable(const Diagnostics& diag, std::string name, const toml::table* table)
      : diag_(diag), name_(std::move(name)), table_(table) {}

  [[nodiscard]] bool present() const { return table_ != nullptr; }
  [[nodiscard]] long line() const { return table_ ? static_cast<long>(table_->source().begin.line) : 0; }
  [[nodiscard]] const toml::table* table() const { return table_; }
  [[nodiscard]] const std::string& name() const { return name_; }
  [[nodiscard]] const Diagnostics& diagnostics() const { return diag_; }

  /// Fails on any key not in `allowed`, listing the allowed ones.
  void check_keys(std::initializer_list<std::string_view> allowed) const;

  [[nodiscard]] const toml::node* find(std::string_view key) const {
    return table_ ? table_->get(key) : nullptr;
  }
  /// The line of `key`, or of the table when the key is missing.
  [[nodiscard]] long line_of(std::string_view key) const;

  [[noreturn]] void wrong_type(std::string_view key, const toml::node& node, std::string_view expected) const;
  [[noreturn]] void bad_value(std::string_view key, const toml::node& node, const std::string& why) const;
  /// Fails at the table's line: "[name]: why".
  [[noreturn]] void fail_table(const std::string& why) const;

  [[nodiscard]] std::optional<std::string> string(std::string_view key) const;
  /// A finite number (TOML integer or float).
  [[nodiscard]] std::optional<double> number(std::string_view key) const;
  [[nodiscard]] double number_value(std::string_view key, const toml::node& node) const;
  /// An integer in [lo, hi]; a float with an integral value (1e5) is accepted.
  [[nodiscard]] std::optional<long> integer(std::string_view key, long lo, long hi) const;
  [[nodiscard]] long integer_value(std::string_view key, const toml::node& node, long lo, long hi) const;
  [[nodiscard]] std::optional<bool> boolean(std::string_view key) const;
  [[nodiscard]] std::optional<std::vector<std::string>> string_array(std::string_view key) const;
  /// An array of finite numbers.
  [[nodiscard]] std::optional<std::vector<double>> number_array(std::string_view key) const;
  /// An integer, or an array of integers, each in [lo, hi].
  [[nodiscard]] std::optional<std::vector<long>> integer_array(std::string_view key, long lo, long hi) const;
  /// One of `choices`; returns its index.
  [[nodiscard]] std::optional<size_t> choice(std::string_view key,
                                             std::initializer_list<std::string_view> choices) const;

 private:
  const Diagnostics& diag_;
  std::string name_;
  const toml::table* table_;
};

/// "a, b, c".
std::string join(const std::vector<std::string>& items);

/// [solver] into `options` (scenario_solver.cpp).
void parse_solver(const TomlTable& solver, hybrid::SimulatorOptions& options);

/// SimulatorOptions::validate and the solver's fit to the model (klu needs a sparsity pattern),
/// reported at `solver_line` (scenario_solver.cpp).
void validate_options(const Scenario& scenario, const Diagnostics& diag, long solver_line);

/// [analysis], [basin], [continuation] of a scenario whose model is built (scenario_analysis.cpp).
AnalysisConfig parse_analysis(const TomlTable& table, const Scenario& scenario);
BasinConfig parse_basin(const TomlTable& table, const Scenario& scenario);
ContinuationConfig parse_continuation(const TomlTable& table, const Scenario& scenario,
                                      const models::ModelInfo& info);

}  // namespace stride::cli
