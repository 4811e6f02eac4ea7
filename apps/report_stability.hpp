#pragma once
/// \file report_stability.hpp
/// The "Stability" subsection of report.md for a scenario with [analysis]: orbit, multipliers by
/// both monodromy methods, their agreement, and the basin (rendering only).

#include <sstream>

#include "scenario.hpp"
#include "stability.hpp"

namespace stride::cli {

/// `text` with '|' escaped for a Markdown table cell.
std::string md_cell(std::string_view text);

/// Appends the subsection for `s` with the pipeline's record `st`.
void write_stability_md(std::ostringstream& md, const Scenario& s, const StabilityRecord& st);

}  // namespace stride::cli
