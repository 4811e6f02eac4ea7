#include "scenario_toml.hpp"

#include <cmath>

#include "error.hpp"
#include "json.hpp"

namespace stride::cli {

std::string_view toml_type_name(toml::node_type type) {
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

void Diagnostics::fail(const toml::source_region& where, const std::string& message) const {
  fail(static_cast<long>(where.begin.line), message);
}

void Diagnostics::fail(long line, const std::string& message) const {
  std::string text = file_ + ": ";
  if (line > 0) text += "line " + std::to_string(line) + ": ";
  throw InputError(one_line(text + message));
}

void TomlTable::check_keys(std::initializer_list<std::string_view> allowed) const {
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

long TomlTable::line_of(std::string_view key) const {
  const toml::node* node = find(key);
  return node ? static_cast<long>(node->source().begin.line) : line();
}

void TomlTable::wrong_type(std::string_view key, const toml::node& node, std::string_view expected) const {
  diag_.fail(node.source(), "[" + name_ + "] " + std::string(key) + " must be " + std::string(expected) +
                                ", got " + std::string(toml_type_name(node.type())));
}

void TomlTable::bad_value(std::string_view key, const toml::node& node, const std::string& why) const {
  diag_.fail(node.source(), "[" + name_ + "] " + std::string(key) + " " + why);
}

void TomlTable::fail_table(const std::string& why) const { diag_.fail(line(), "[" + name_ + "]: " + why); }

std::optional<std::string> TomlTable::string(std::string_view key) const {
  const toml::node* node = find(key);
  if (!node) return std::nullopt;
  if (!node->is_string()) wrong_type(key, *node, "a string");
  return node->as_string()->get();
}

std::optional<double> TomlTable::number(std::string_view key) const {
  const toml::node* node = find(key);
  if (!node) return std::nullopt;
  return number_value(key, *node);
}

double TomlTable::number_value(std::string_view key, const toml::node& node) const {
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

std::optional<long> TomlTable::integer(std::string_view key, long lo, long hi) const {
  const toml::node* node = find(key);
  if (!node) return std::nullopt;
  return integer_value(key, *node, lo, hi);
}

long TomlTable::integer_value(std::string_view key, const toml::node& node, long lo, long hi) const {
  const std::string range = "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got ";
  if (node.is_integer()) {
    const auto i = node.as_integer()->get();
    if (i < lo || i > hi) bad_value(key, node, range + std::to_string(i));
    return static_cast<long>(i);
  }
  if (!node.is_floating_point()) wrong_type(key, node, "an integer");
  const double v = node.as_floating_point()->get();
  if (!std::isfinite(v) || v != std::floor(v))
    bad_value(key, node, "must be an integer, got " + format_number(v));
  if (v < static_cast<double>(lo) || v > static_cast<double>(hi))
    bad_value(key, node, range + format_number(v));
  return static_cast<long>(v);
}

std::optional<bool> TomlTable::boolean(std::string_view key) const {
  const toml::node* node = find(key);
  if (!node) return std::nullopt;
  if (!node->is_boolean()) wrong_type(key, *node, "a boolean (true or false)");
  return node->as_boolean()->get();
}

std::optional<std::vector<std::string>> TomlTable::string_array(std::string_view key) const {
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

std::optional<std::vector<double>> TomlTable::number_array(std::string_view key) const {
  const toml::node* node = find(key);
  if (!node) return std::nullopt;
  if (!node->is_array()) wrong_type(key, *node, "an array of numbers");
  std::vector<double> out;
  for (const toml::node& item : *node->as_array()) out.push_back(number_value(key, item));
  return out;
}

std::optional<std::vector<long>> TomlTable::integer_array(std::string_view key, long lo, long hi) const {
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

std::optional<size_t> TomlTable::choice(std::string_view key,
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

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& i : items) out += (out.empty() ? "" : ", ") + i;
  return out;
}

}  // namespace stride::cli
