#pragma once
/// \file json.hpp
/// Number formatting shared by the CSV, JSON and Markdown writers (studies/text.hpp), and a
/// streaming front end to nlohmann::json (pretty-printed, deterministic: keys come out in the
/// order they are written).

#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "stride/hybrid/types.hpp"

namespace stride::cli {

/// Shortest decimal text that reads back to exactly `value` ("3", "0.45152364098573", "1e-12");
/// "nan", "inf" or "-inf" for non-finite values.
std::string format_number(double value);

/// `value` with `digits` significant digits (printf "%.*g"), for tables meant for people.
std::string format_rounded(double value, int digits);

/// `text` as a JSON string literal, with quotes and escapes.
std::string json_quote(std::string_view text);

/// Builds a JSON document (nlohmann::ordered_json) with begin/end calls and writes it to the
/// stream when the top-level value is complete. Non-finite numbers and empty optionals are
/// written as null. Misuse (a value where a key is expected, unbalanced ends) throws
/// std::logic_error.
class JsonWriter {
 public:
  explicit JsonWriter(std::ostream& out) : out_(out) {}
  ~JsonWriter();
  JsonWriter(const JsonWriter&) = delete;
  JsonWriter& operator=(const JsonWriter&) = delete;

  JsonWriter& begin_object();
  JsonWriter& end_object();
  JsonWriter& begin_array();
  JsonWriter& end_array();
  /// The key of the next value in the current object.
  JsonWriter& key(std::string_view name);

  JsonWriter& value(std::string_view text);
  JsonWriter& value(const char* text) { return value(std::string_view(text)); }
  JsonWriter& value(double number);
  JsonWriter& value(std::optional<double> number);
  JsonWriter& value(long number);
  JsonWriter& value(int number) { return value(static_cast<long>(number)); }
  JsonWriter& value(bool flag);
  JsonWriter& null();
  /// A vector of numbers as an array on one line.
  JsonWriter& value(const hybrid::Vector& numbers);
  /// A list of strings as an array on one line.
  JsonWriter& value(const std::vector<std::string>& texts);

  /// Shorthand for key(name).value(v).
  template <typename T>
  JsonWriter& field(std::string_view name, const T& v) {
    key(name);
    return value(v);
  }

 private:
  nlohmann::ordered_json& slot();  ///< where the next value goes
  JsonWriter& put(nlohmann::ordered_json v);
  void finish();
  std::ostream& out_;
  nlohmann::ordered_json root_;
  std::vector<nlohmann::ordered_json*> stack_;
  std::optional<std::string> pending_key_;
  bool done_ = false;
};

}  // namespace stride::cli
