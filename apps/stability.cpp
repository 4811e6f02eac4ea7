#include "stability.hpp"

#include <exception>
#include <filesystem>
#include <system_error>

#include "analysis_commands.hpp"
#include "error.hpp"

namespace stride::cli {

StabilityRecord analyse_stability(const Scenario& s, const std::filesystem::path& out_dir,
                                  const std::filesystem::path& python) {
  StabilityRecord rec;
  if (!s.analysis) {
    rec.error = "the scenario has no [analysis] table";
    return rec;
  }
  std::optional<BasinJob> job;
  studies::StabilityOptions options;
  options.poincare = poincare_options(s);
  options.orbit = s.analysis->orbit;
  if (s.basin) {
    try {
      job = make_basin_job(s, out_dir);
      options.basin = job->options;
    } catch (const std::exception& e) {
      rec.basin_error = one_line(e.what());
    }
  }
  const std::filesystem::path png = out_dir / (s.name + "_basin.png");
  std::error_code ec;
  std::filesystem::remove(png, ec);  // never a stale figure next to new numbers
  try {
    static_cast<studies::StabilityResult&>(rec) =
        studies::analyse_stability(s.instance.system, s.analysis->section, s.analysis->guess, options);
  } catch (const std::invalid_argument& e) {
    rec.error = "periodic-orbit search failed: " + one_line(e.what());
    return rec;
  }
  if (!rec.ok() || !rec.basin) return rec;
  try {
    rec.basin_figure_note = write_basin_files(*job, rec.orbit, *rec.basin, 1, /*timings=*/false, python);
    if (rec.basin_figure_note.empty() && std::filesystem::is_regular_file(png, ec))
      rec.basin_figure = png.filename().string();
  } catch (const std::exception& e) {
    rec.basin_figure_note = one_line(e.what());
  }
  return rec;
}

}  // namespace stride::cli
