#include "json.hpp"

#include <cmath>
#include <stdexcept>

#include "stride/studies/text.hpp"

namespace stride::cli {

std::string format_number(double value) { return studies::format_number(value); }

std::string format_rounded(double value, int digits) { return studies::format_rounded(value, digits); }

std::string json_quote(std::string_view text) { return nlohmann::json(std::string(text)).dump(); }

JsonWriter::~JsonWriter() = default;

nlohmann::ordered_json& JsonWriter::slot() {
  if (stack_.empty()) {
    if (!root_.is_null() || done_) throw std::logic_error("JsonWriter: a second top-level value");
    return root_;
  }
  nlohmann::ordered_json& top = *stack_.back();
  if (top.is_object()) {
    if (!pending_key_) throw std::logic_error("JsonWriter: a value in an object needs a key first");
    nlohmann::ordered_json& v = top[*pending_key_];
    pending_key_.reset();
    return v;
  }
  top.push_back(nullptr);
  return top.back();
}

JsonWriter& JsonWriter::put(nlohmann::ordered_json v) {
  slot() = std::move(v);
  if (stack_.empty()) finish();
  return *this;
}

void JsonWriter::finish() {
  out_ << root_.dump(2);
  done_ = true;
}

JsonWriter& JsonWriter::key(std::string_view name) {
  if (stack_.empty() || !stack_.back()->is_object() || pending_key_)
    throw std::logic_error("JsonWriter: key outside an object or after another key");
  pending_key_ = std::string(name);
  return *this;
}

JsonWriter& JsonWriter::begin_object() {
  nlohmann::ordered_json& v = slot();
  v = nlohmann::ordered_json::object();
  stack_.push_back(&v);
  return *this;
}

JsonWriter& JsonWriter::begin_array() {
  nlohmann::ordered_json& v = slot();
  v = nlohmann::ordered_json::array();
  stack_.push_back(&v);
  return *this;
}

JsonWriter& JsonWriter::end_object() {
  if (stack_.empty() || !stack_.back()->is_object() || pending_key_)
    throw std::logic_error("JsonWriter: end_object without a matching begin_object");
  stack_.pop_back();
  if (stack_.empty()) finish();
  return *this;
}

JsonWriter& JsonWriter::end_array() {
  if (stack_.empty() || !stack_.back()->is_array())
    throw std::logic_error("JsonWriter: end_array without a matching begin_array");
  stack_.pop_back();
  if (stack_.empty()) finish();
  return *this;
}

JsonWriter& JsonWriter::value(std::string_view text) { return put(std::string(text)); }
JsonWriter& JsonWriter::value(double number) { return std::isfinite(number) ? put(number) : null(); }
JsonWriter& JsonWriter::value(std::optional<double> number) { return number ? value(*number) : null(); }
JsonWriter& JsonWriter::value(long number) { return put(number); }
JsonWriter& JsonWriter::value(bool flag) { return put(flag); }
JsonWriter& JsonWriter::null() { return put(nullptr); }

JsonWriter& JsonWriter::value(const hybrid::Vector& numbers) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (Eigen::Index i = 0; i < numbers.size(); ++i)
    a.push_back(std::isfinite(numbers[i]) ? nlohmann::ordered_json(numbers[i]) : nlohmann::ordered_json());
  return put(std::move(a));
}

JsonWriter& JsonWriter::value(const std::vector<std::string>& texts) { return put(texts); }

}  // namespace stride::cli
