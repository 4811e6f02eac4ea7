#include "report_stability.hpp"

#include <cmath>
#include <string>

#include "analysis_commands.hpp"
#include "json.hpp"
#include "stride/studies/text.hpp"

namespace stride::cli {
namespace {

/// "name = value" for each coordinate of `x` (names from `names`, else x<i>).
std::string named_vector(const hybrid::Vector& x, const std::vector<std::string>& names, int digits) {
  std::string out;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const auto k = static_cast<size_t>(i);
    out += (i > 0 ? ", " : "") + (k < names.size() ? names[k] : "x" + std::to_string(i)) + " = " +
           format_rounded(x[i], digits);
  }
  return out;
}

std::string complex_list(const Eigen::VectorXcd& v, int digits) {
  if (v.size() == 0) return "—";
  std::string out;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    out += (i > 0 ? ", " : "") + format_rounded(v[i].real(), digits);
    if (v[i].imag() != 0.0)
      out += (v[i].imag() > 0 ? " + " : " − ") + format_rounded(std::abs(v[i].imag()), digits) + "i";
  }
  return out;
}

std::string matrix_text(const hybrid::Matrix& m, int digits) {
  if (m.size() == 0) return "—";
  std::string out = "[";
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    out += (i > 0 ? "; " : "");
    for (Eigen::Index j = 0; j < m.cols(); ++j) out += (j > 0 ? ", " : "") + format_rounded(m(i, j), digits);
  }
  return out + "]";
}

/// The "Stability" subsection of a scenario with [analysis].
}  // namespace

std::string md_cell(std::string_view text) {
  std::string out;
  for (const char c : text) {
    if (c == '|')
      out += "\\|";
    else
      out.push_back(c);
  }
  return out;
}

void write_stability_md(std::ostringstream& md, const Scenario& s, const StabilityRecord& st) {
  const AnalysisConfig& a = *s.analysis;
  md << "#### Stability\n\n";
  md << "Periodic orbit on the Poincaré section of guard `" << a.section.guard << "` in mode `"
     << a.section.mode << "` (pre-event states, " << a.poincare.crossings
     << (a.poincare.crossings == 1 ? " crossing" : " crossings")
     << " per return), as `stride floquet` computes it: damped Newton on P(z) − z in the section's chart (";
  for (size_t i = 0; i < a.chart_names.size(); ++i)
    md << (i > 0 ? ", " : "") << "`" << a.chart_names[i] << "`";
  md << "), from the guess (" << named_vector(a.guess, s.instance.state_names, 8)
     << "), every return a full simulation with the scenario's solver.\n\n";
  if (!st.ok()) {
    md << "The analysis failed: " << md_cell(st.error) << "\n\n";
    return;
  }
  const analysis::PeriodicOrbit& o = st.orbit;
  md << "- orbit state: " << named_vector(o.state, s.instance.state_names, 12) << "\n";
  md << "- period: " << format_rounded(o.period, 12) << " s\n";
  md << "- Newton: converged in " << o.iterations << " iterations, " << o.map_evaluations
     << " Poincaré-map evaluations; residual ‖P(z) − z‖∞ per iteration: ";
  for (size_t i = 0; i < o.residual_history.size(); ++i)
    md << (i > 0 ? ", " : "") << format_rounded(o.residual_history[i], 3);
  md << "\n\n";
  md << "| monodromy method | ∂P/∂z | Floquet multipliers | spectral radius |\n|---|---|---|---|\n";
  md << "| variational equations + saltation matrices | " << matrix_text(st.monodromy_variational, 12)
     << " | " << complex_list(st.floquet_variational.multipliers, 12) << " | "
     << format_rounded(st.floquet_variational.spectral_radius, 12) << " |\n";
  md << "| central finite differences of P | " << matrix_text(st.monodromy_finite_differences, 12) << " | "
     << complex_list(st.floquet_finite_differences.multipliers, 12) << " | "
     << format_rounded(st.floquet_finite_differences.spectral_radius, 12) << " |\n\n";
  if (st.monodromy_variational.size() > 0 && st.monodromy_finite_differences.size() > 0) {
    const double scale = std::max(st.monodromy_variational.lpNorm<Eigen::Infinity>(), 1e-300);
    md << "The two monodromy matrices differ by "
       << format_rounded(
              (st.monodromy_finite_differences - st.monodromy_variational).lpNorm<Eigen::Infinity>() / scale,
              2)
       << " relative (max-norm). ";
  }
  md << "Spectral radius " << format_rounded(o.floquet.spectral_radius, 12) << " ("
     << (a.orbit.jacobian == analysis::JacobianMethod::kVariational ? "variational" : "finite differences")
     << "): the orbit is **" << orbit_verdict(o) << "**";
  if (o.floquet.spectral_radius > 0 && o.floquet.stable)
    md << ", a perturbation shrinks by " << format_rounded(o.floquet.digits_per_step, 4)
       << " digits per step";
  md << ".\n\n";

  if (!s.basin) return;
  md << "**Basin of attraction** ([basin], as `stride basin`): ";
  if (!st.basin) {
    md << "not computed: " << md_cell(st.basin_error) << "\n\n";
    return;
  }
  const analysis::BasinResult& b = *st.basin;
  const analysis::BasinOptions& bo = s.basin->options;
  const std::vector<std::string>& names = s.basin->axis_names;
  md << b.samples.size() << " samples (" << to_string(bo.sampling) << ") over ";
  for (size_t i = 0; i < names.size() && i < bo.lower.size(); ++i) {
    md << (i > 0 ? " × " : "") << "`" << names[i] << "` ∈ [" << format_number(bo.lower[i]) << ", "
       << format_number(bo.upper[i]) << "]";
    if (bo.sampling == analysis::BasinSampling::kGrid && i < bo.resolution.size())
      md << " (" << bo.resolution[i] << " points)";
  }
  md << ", the other chart coordinates at the orbit's; a sample converges when it is within "
     << format_number(bo.tolerance) << " of the orbit within " << bo.max_steps << " Poincaré-map steps.\n\n";
  md << "- classes:";
  bool first = true;
  for (int c = 0; c < analysis::kSampleClassCount; ++c) {
    const long n = b.counts[static_cast<size_t>(c)];
    if (n == 0) continue;
    md << (first ? " " : ", ") << to_string(static_cast<analysis::SampleClass>(c)) << " " << n;
    first = false;
  }
  md << "\n- basin fraction: " << format_rounded(b.basin_fraction, 6) << "\n";
  const analysis::BasinExtent& e = b.extent;
  if (e.valid) {
    const std::string& axis = names[static_cast<size_t>(bo.line_axis)];
    md << "- extent along `" << axis << "` through the orbit (" << axis
       << "* = " << format_rounded(e.orbit, 10) << "): [" << format_rounded(e.lo, 8) << ", "
       << format_rounded(e.hi, 8) << "]; first non-converged point "
       << (std::isnan(e.lo_outer) ? std::string("below: none (the range's end)")
                                  : "below: " + format_rounded(e.lo_outer, 8))
       << ", "
       << (std::isnan(e.hi_outer) ? std::string("above: none (the range's end)")
                                  : "above: " + format_rounded(e.hi_outer, 8))
       << "\n";
    md << "- relative basin size s_B = (hi − lo)/|" << axis << "*| (Bauer et al. 2016, eq. (62)) "
       << (std::isnan(e.lo_outer) || std::isnan(e.hi_outer) ? "≥ " : "= ")
       << format_rounded(e.relative_size, 6) << "\n";
  } else if (bo.sampling == analysis::BasinSampling::kGrid) {
    md << "- extent: the grid point nearest the orbit did not converge\n";
  }
  md << "\n";
  if (!st.basin_figure.empty()) {
    md << "![" << s.name
       << ": basin of attraction, class of every sample and Poincaré-map steps to converge]("
       << st.basin_figure << ")\n\n";
  } else if (!st.basin_figure_note.empty()) {
    md << "(basin figure skipped: " << md_cell(st.basin_figure_note) << ")\n\n";
  }
  md << "Data: [" << s.name << "_basin.csv](" << s.name << "_basin.csv), [" << s.name << "_basin.json]("
     << s.name << "_basin.json)\n\n";
}

}  // namespace stride::cli
