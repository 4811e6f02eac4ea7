#pragma once
/// \file text.hpp
/// Number formatting shared by the studies' claim notes and the report renderers, so that a
/// number reads the same in claims.json and in report.md.

#include <optional>
#include <string>
#include <string_view>

#include "stride/hybrid/types.hpp"

namespace stride::studies {

/// Shortest round-trip decimal form of `value` ("nan", "inf", "-inf" for non-finite values).
std::string format_number(double value);

/// `value` with `digits` significant digits (printf "%.*g"); non-finite as format_number.
std::string format_rounded(double value, int digits);

/// format_rounded of an optional value, "—" when empty.
std::string format_optional(std::optional<double> value, int digits);

/// "a, b±ci, ..." of complex numbers with 4 significant digits, from index `first`; an imaginary
/// part is shown when its modulus exceeds `imaginary_floor`. "—" when nothing is listed.
std::string complex_list(const Eigen::VectorXcd& values, Eigen::Index first = 0,
                         double imaginary_floor = 0.0);

/// `text` with every line break (and other control character) replaced by a space.
std::string one_line(std::string_view text);

}  // namespace stride::studies
