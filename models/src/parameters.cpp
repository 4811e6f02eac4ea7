#include "stride/models/parameters.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <sstream>

namespace stride::models {
namespace {

std::string prefix(std::string_view owner, const FieldInfo& field) {
  return std::string(owner) + ": '" + field.name + "' ";
}

/// Display width of UTF-8 text (code points; the docs use Greek letters and primes).
std::size_t display_width(std::string_view text) {
  return static_cast<std::size_t>(std::count_if(
      text.begin(), text.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; }));
}

void pad(std::ostringstream& out, std::string_view text, std::size_t width) {
  out << text;
  for (std::size_t w = display_width(text); w < width; ++w) out << ' ';
}

}  // namespace

void check_field(const FieldInfo& field, double value, std::string_view owner) {
  if (std::isnan(value)) throw std::invalid_argument(prefix(owner, field) + "is NaN");
  if (field.integer && std::isfinite(value) && value != std::floor(value)) {
    throw std::invalid_argument(prefix(owner, field) + "must be an integer, got " +
                                format_parameter_value(value));
  }
  if (!std::isfinite(value) || value < field.lower || value > field.upper) {
    throw std::invalid_argument(prefix(owner, field) + "must be in " + format_bounds(field) +
                                (field.unit.empty() ? "" : " " + field.unit) + ", got " +
                                format_parameter_value(value));
  }
}

const FieldInfo* find_field(const std::vector<FieldInfo>& fields, std::string_view name) {
  for (const FieldInfo& f : fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

std::string field_names(const std::vector<FieldInfo>& fields) {
  std::string out;
  for (const FieldInfo& f : fields) out += (out.empty() ? "" : ", ") + f.name;
  return out;
}

void throw_unknown_parameter(std::string_view owner, std::string_view name,
                             const std::vector<FieldInfo>& fields) {
  throw std::invalid_argument(std::string(owner) + " has no parameter '" + std::string(name) +
                              "' (parameters: " + field_names(fields) + ")");
}

std::string format_bounds(const FieldInfo& field) {
  // A count's bounds are integers: 1000000, not 1e+06.
  const auto bound = [&field](double v) {
    if (!field.integer) return format_parameter_value(v);
    std::array<char, 64> buffer{};
    const auto [end, ec] =
        std::to_chars(buffer.data(), buffer.data() + buffer.size(), v, std::chars_format::fixed);
    return ec == std::errc() ? std::string(buffer.data(), end) : format_parameter_value(v);
  };
  std::string lower;
  if (field.lower == -kInfinity) {
    lower = "(-inf";
  } else if (field.lower == kPositive) {
    lower = "(0";
  } else {
    lower = "[" + bound(field.lower);
  }
  const std::string upper = field.upper == kInfinity ? "inf)" : bound(field.upper) + "]";
  return lower + ", " + upper;
}

std::string format_parameter_value(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  std::array<char, 64> buffer{};
  const auto [end, ec] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  if (ec != std::errc()) return "nan";  // cannot happen with 64 characters
  return std::string(buffer.data(), end);
}

std::string parameter_listing(const std::vector<FieldInfo>& fields) {
  std::size_t name_w = 0, value_w = 0, unit_w = 0, bounds_w = 0;
  for (const FieldInfo& f : fields) {
    name_w = std::max(name_w, display_width(f.name));
    value_w = std::max(value_w, display_width(format_parameter_value(f.default_value)));
    unit_w = std::max(unit_w, display_width(f.unit.empty() ? "-" : f.unit));
    bounds_w = std::max(bounds_w, display_width(format_bounds(f)));
  }
  std::ostringstream out;
  for (const FieldInfo& f : fields) {
    out << "  ";
    pad(out, f.name, name_w);
    out << " = ";
    pad(out, format_parameter_value(f.default_value), value_w);
    out << "  ";
    pad(out, f.unit.empty() ? "-" : f.unit, unit_w);
    out << "  ";
    if (f.doc.empty()) {
      out << format_bounds(f);
    } else {
      pad(out, format_bounds(f), bounds_w);
      out << "  " << f.doc;
    }
    out << "\n";
  }
  return out.str();
}

}  // namespace stride::models
