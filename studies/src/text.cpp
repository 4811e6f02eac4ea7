#include "stride/studies/text.hpp"

#include <array>
#include <cmath>
#include <complex>
#include <cstdio>

#include "stride/models/parameters.hpp"

namespace stride::studies {

std::string format_number(double value) { return models::format_parameter_value(value); }

std::string format_rounded(double value, int digits) {
  if (!std::isfinite(value)) return format_number(value);
  std::array<char, 64> buffer{};
  std::snprintf(buffer.data(), buffer.size(), "%.*g", digits, value);
  return std::string(buffer.data());
}

std::string format_optional(std::optional<double> value, int digits) {
  return value ? format_rounded(*value, digits) : std::string("—");
}

std::string complex_list(const Eigen::VectorXcd& values, Eigen::Index first, double imaginary_floor) {
  std::string out;
  for (Eigen::Index i = first; i < values.size(); ++i) {
    out += (out.empty() ? "" : ", ") + format_rounded(values(i).real(), 4);
    if (std::abs(values(i).imag()) > imaginary_floor)
      out += (values(i).imag() > 0 ? "+" : "−") + format_rounded(std::abs(values(i).imag()), 4) + "i";
  }
  return out.empty() ? "—" : out;
}

std::string one_line(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) out.push_back((static_cast<unsigned char>(c) < 0x20 || c == 0x7f) ? ' ' : c);
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

}  // namespace stride::studies
