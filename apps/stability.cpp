#include "stability.hpp"

#include <exception>
#include <filesystem>
#include <system_error>

#include "analysis_commands.hpp"
#include "error.hpp"
#include "json.hpp"

namespace stride::cli {

StabilityRecord analyse_stability(const Scenario& s, const std::filesystem::path& out_dir,
                                  const std::filesystem::path& python) {
  StabilityRecord rec;
  if (!s.analysis) {
    rec.error = "the scenario has no [analysis] table";
    return rec;
  }
  try {
    analysis::OrbitOptions options = s.analysis->orbit;
    options.both_methods = true;  // as `stride floquet`
    rec.orbit = solve_orbit(s, options);
  } catch (const std::exception& e) {
    rec.error = "periodic-orbit search failed: " + one_line(e.what());
    return rec;
  }
  if (!rec.orbit.converged) {
    rec.error = "no periodic orbit: " + one_line(rec.orbit.reason);
    return rec;
  }
  rec.monodromy_variational = monodromy_by(s, rec.orbit, analysis::JacobianMethod::kVariational);
  rec.monodromy_finite_differences = monodromy_by(s, rec.orbit, analysis::JacobianMethod::kFiniteDifferences);
  if (rec.monodromy_variational.size() > 0)
    rec.floquet_variational = analysis::floquet_analysis(rec.monodromy_variational);
  if (rec.monodromy_finite_differences.size() > 0)
    rec.floquet_finite_differences = analysis::floquet_analysis(rec.monodromy_finite_differences);

  if (!s.basin) return rec;
  const std::filesystem::path png = out_dir / (s.name + "_basin.png");
  std::error_code ec;
  std::filesystem::remove(png, ec);  // never a stale figure next to new numbers
  try {
    const BasinJob job = make_basin_job(s, out_dir);
    rec.basin = compute_basin(job, rec.orbit);
    rec.basin_figure_note = write_basin_files(job, rec.orbit, *rec.basin, 1, /*timings=*/false, python);
    if (rec.basin_figure_note.empty() && std::filesystem::is_regular_file(png, ec))
      rec.basin_figure = png.filename().string();
  } catch (const RuntimeFailure& e) {
    if (!rec.basin)
      rec.basin_error = one_line(e.what());
    else
      rec.basin_figure_note = one_line(e.what());
  } catch (const std::exception& e) {
    rec.basin.reset();
    rec.basin_error = one_line(e.what());
  }
  return rec;
}

}  // namespace stride::cli
